"""Readable skill names derived from what a skill does, not from what the teacher called it.

The verb comes from the gripper: it ends holding an object it did not hold (``pick``, or ``unstack`` when
the object was on another one), it lets go of one (``place`` onto a spot, ``stack`` onto an object), or
neither while an object moved (``move``, for a whole pick-and-place in one segment). The nouns are the
classes of the parameters involved: ``pick_cube_from_spot``, ``stack_cube_on_cube``,
``move_cube_from_spot_to_spot``. :func:`unique_name` appends ``_2``, ``_3``… to avoid names already taken.
"""

from __future__ import annotations

from collections.abc import Collection

from onedemo.names import code_identifier
from onedemo.scene.model import SPOT
from onedemo.scene.predicates import OCCUPYING_SPOT, STACKED_ON
from onedemo.skill.model import Literal, Parameter
from onedemo.skill.pattern import Support, effect_pattern


def skill_name(parameters: tuple[Parameter, ...], effects: tuple[Literal, ...]) -> str:
    """A name for a skill from its effects, e.g. ``stack_cube_on_cube``."""
    cls = {p.var: code_identifier(p.cls) for p in parameters}
    pattern = effect_pattern(effects)
    if pattern.grasped:
        obj = pattern.grasped[0]
        left = pattern.left(obj)
        if left and left[0][0] == STACKED_ON:
            return f"unstack_{cls[obj]}_from_{cls[left[0][1]]}"
        return f"pick_{cls[obj]}" + (f"_from_{_noun(left[0], cls)}" if left else "")
    if pattern.released:
        obj = pattern.released[0]
        onto = pattern.onto(obj)
        if onto and onto[0][0] == STACKED_ON:
            return f"stack_{cls[obj]}_on_" + "_and_".join(cls[n] for _, n in onto)
        return f"place_{cls[obj]}" + (f"_on_{_noun(onto[0], cls)}" if onto else "")
    if pattern.moved:
        obj = pattern.moved[0]
        left, onto = pattern.left(obj), pattern.onto(obj)
        name = f"move_{cls[obj]}"
        name += f"_from_{_noun(left[0], cls)}" if left else ""
        name += f"_to_{_noun(onto[0], cls)}" if onto else ""
        return name
    return "skill"


def _noun(support: Support, cls: dict[str, str]) -> str:
    label, var = support
    return SPOT if label == OCCUPYING_SPOT and cls[var] == SPOT else cls[var]


def unique_name(name: str, taken: Collection[str]) -> str:
    """``name``, or ``name_2``, ``name_3``… whichever is not taken."""
    if name not in taken:
        return name
    n = 2
    while f"{name}_{n}" in taken:
        n += 1
    return f"{name}_{n}"
