"""The pattern of a skill's effects: what the gripper takes and lets go of, and where objects leave and arrive.

A skill that adds ``is_holding(g, o)`` grasps o, one that deletes it releases o; an object that gains or loses an
``is_stacked_on`` or ``is_occupying_spot`` fact moves, from the supports it loses onto the supports it gains. The
skill's name (:mod:`onedemo.skill.naming`) and the study's reference classification
(:mod:`onedemo.study.reference`) both read the skill through this one pattern.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from onedemo.scene.predicates import HOLDING, OCCUPYING_SPOT, STACKED_ON
from onedemo.skill.model import Literal

PLACES = (STACKED_ON, OCCUPYING_SPOT)
"""The relations that say where an object rests."""

Support = tuple[str, str]
"""Where an object rests: the relation and the parameter of its support."""


@dataclass(frozen=True)
class EffectPattern:
    """What a skill's effects do, over its parameter variables.

    Attributes:
        grasped: The objects the gripper ends up holding, in effect order.
        released: The objects the gripper lets go of, in effect order.
        moved: The objects that gain or lose a support, in effect order.
        effects: The effects the pattern was read from.
    """

    grasped: tuple[str, ...]
    released: tuple[str, ...]
    moved: tuple[str, ...]
    effects: tuple[Literal, ...]

    def left(self, obj: str) -> list[Support]:
        """The supports ``obj`` leaves, sorted."""
        return self._supports(obj, negated=True)

    def onto(self, obj: str) -> list[Support]:
        """The supports ``obj`` arrives on, sorted."""
        return self._supports(obj, negated=False)

    def _supports(self, obj: str, negated: bool) -> list[Support]:
        return sorted(
            (e.label, e.args[1])
            for e in self.effects
            if e.label in PLACES and e.negated == negated and e.args[0] == obj
        )


def effect_pattern(effects: Sequence[Literal]) -> EffectPattern:
    """The pattern of a skill's effects."""
    return EffectPattern(
        tuple(e.args[1] for e in effects if e.label == HOLDING and not e.negated),
        tuple(e.args[1] for e in effects if e.label == HOLDING and e.negated),
        tuple(dict.fromkeys(e.args[0] for e in effects if e.label in PLACES)),
        tuple(effects),
    )
