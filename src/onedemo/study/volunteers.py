"""Simulated volunteers of the paper's campaign (section 4): seeded profiles and their demonstrations.

Each volunteer starts from a random arrangement of the paper's cell and, without knowing any goal,
demonstrates skills in the mix of behaviours the paper reports: atomic pick, place, stack and unstack;
non-atomic segments (a whole pick-and-place); repeats of a skill from different starting conditions (from
a stack of 2 and of 3); and one volunteer who never demonstrates unstacking. The script of a volunteer is
planned symbolically on the arrangement (a greedy random walk biased towards the kinds still missing), then
performed by the physics teacher of :mod:`onedemo.sim.demonstrator`. Afterwards the volunteer leaves an
arrangement of their own, distinct from the others', which serves as init and as goal.
Left arrangements are uniform: each cube goes onto a random spot's stack, in random order.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from onedemo.study.arrangement import Arrangement, arrangement_from, random_arrangement

CUBES = ("yellow", "red", "green")
SPOTS = ("spot_1", "spot_2", "spot_3")
Style = Literal["atomic", "non_atomic", "repeats", "no_unstack", "mixed"]
STYLES: tuple[Style, ...] = ("no_unstack", "non_atomic", "repeats", "atomic", "mixed", "repeats", "atomic", "mixed")
"""Profiles of volunteers #1..#8, cycling for larger N (#1 never unstacks, as in the paper's Table 4)."""


@dataclass(frozen=True)
class Action:
    """One demonstrated segment: ``pick`` an object, ``place`` the held one on a target, or both at once."""

    verb: Literal["pick", "place", "pick_and_place"]
    obj: str
    target: str = ""
    kind: str = ""


@dataclass(frozen=True)
class Volunteer:
    """A simulated volunteer: profile, start arrangement, demonstration script and left arrangement."""

    index: int
    style: Style
    start: Arrangement
    script: tuple[Action, ...]
    left: Arrangement


def make_volunteers(n: int, rng: np.random.Generator) -> list[Volunteer]:
    """Draws ``n`` volunteers with distinct left arrangements."""
    volunteers: list[Volunteer] = []
    left_seen: set[Arrangement] = set()
    for i in range(n):
        style = STYLES[i % len(STYLES)]
        if style == "no_unstack":  # never unstacking, they start from cubes standing alone
            start = arrangement_from({s: [str(c)] for s, c in zip(SPOTS, rng.permutation(CUBES), strict=True)}, SPOTS)
        elif style == "repeats":  # they take a tower apart: unstacking from a stack of 3, then of 2
            tower = [str(c) for c in rng.permutation(CUBES)]
            start = arrangement_from({str(rng.choice(SPOTS)): tower}, SPOTS)
        else:
            start = random_arrangement(rng, CUBES, SPOTS)
        script = plan_script(style, start, rng)
        left = random_arrangement(rng, CUBES, SPOTS)
        while left in left_seen:
            left = random_arrangement(rng, CUBES, SPOTS)
        left_seen.add(left)
        volunteers.append(Volunteer(i + 1, style, start, script, left))
    return volunteers


def _wanted(style: Style) -> list[str]:
    if style == "no_unstack":
        return ["pick", "place", "stack", "stack"]
    if style == "repeats":
        return ["unstack", "unstack", "unstack", "pick", "pick", "place", "place", "stack", "stack"]
    if style == "non_atomic":
        return ["move"] * 6
    if style == "mixed":
        return ["pick", "stack", "move", "unstack", "place", "move"]
    return ["pick", "place", "stack", "unstack", "pick", "stack"]


def plan_script(style: Style, start: Arrangement, rng: np.random.Generator) -> tuple[Action, ...]:
    """A demonstration script for a style, feasible from ``start`` (symbolic greedy walk).

    The walk takes the kinds the style wants in turn; each demonstrated kind crosses off its first
    occurrence. It never puts an object back where it was just taken from.
    """
    stacks = {s: list(c) for s, c in start.stacks}
    wanted = _wanted(style)
    held: str | None = None
    source = ""
    script: list[Action] = []
    for _ in range(40):
        if not wanted and held is None:
            break
        if held is None:
            tops = [(s, c[-1]) for s, c in stacks.items() if c]
            if style == "no_unstack":
                tops = [(s, t) for s, t in tops if len(stacks[s]) == 1]
            if not tops:
                break
            want_unstack = bool(wanted) and wanted[0] == "unstack"
            preferred = [(s, t) for s, t in tops if (len(stacks[s]) > 1) == want_unstack] or tops
            spot, obj = preferred[int(rng.integers(len(preferred)))]
            kind = "unstack" if len(stacks[spot]) > 1 else "pick"
            below = stacks[spot][-2] if len(stacks[spot]) > 1 else spot
            stacks[spot].pop()
            if wanted and wanted[0] == "move":
                target, _ = _target(stacks, obj, below, rng, prefer=None)
                _put(stacks, target, obj)
                script.append(Action("pick_and_place", str(obj), str(target), "move"))
                wanted.pop(0)
                continue
            held, source = obj, below
            script.append(Action("pick", str(obj), kind=kind))
            _cross_off(wanted, kind)
        else:
            prefer = wanted[0] if wanted and wanted[0] in ("place", "stack") else None
            if wanted and wanted[0] == "unstack":
                prefer = "stack"  # build a tower to take apart
            target, tkind = _target(stacks, held, source, rng, prefer)
            _put(stacks, target, held)
            script.append(Action("place", str(held), str(target), kind=tkind))
            _cross_off(wanted, tkind)
            held = None
    return tuple(script)


def _cross_off(wanted: list[str], kind: str) -> None:
    if kind in wanted:
        wanted.remove(kind)


def _target(
    stacks: dict[str, list[str]], obj: str, source: str, rng: np.random.Generator, prefer: str | None
) -> tuple[str, str]:
    free = [s for s, c in stacks.items() if not c and s != source]
    tops = [c[-1] for c in stacks.values() if c and c[-1] not in (obj, source)]
    options = [(s, "place") for s in free] + [(t, "stack") for t in tops]
    if not options:  # only the way back is left
        options = [(source, "place" if source in stacks else "stack")]
    if prefer is not None:
        options = [o for o in options if o[1] == prefer] or options
    return options[int(rng.integers(len(options)))]


def _put(stacks: dict[str, list[str]], target: str, obj: str) -> None:
    if target in stacks:
        stacks[target].append(obj)
        return
    for cubes in stacks.values():
        if cubes and cubes[-1] == target:
            cubes.append(obj)
            return
    raise ValueError(f"no stack ends with {target!r}")
