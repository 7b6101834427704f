import numpy as np

from onedemo.study.volunteers import STYLES, make_volunteers, plan_script


def test_volunteers_are_reproducible_for_a_seed() -> None:
    assert make_volunteers(8, np.random.default_rng(3)) == make_volunteers(8, np.random.default_rng(3))


def test_every_volunteer_leaves_a_distinct_arrangement() -> None:
    volunteers = make_volunteers(8, np.random.default_rng(0))
    assert len({v.left for v in volunteers}) == 8


def test_the_first_volunteer_never_unstacks_and_the_styles_cycle() -> None:
    volunteers = make_volunteers(8, np.random.default_rng(1))
    assert [v.style for v in volunteers] == list(STYLES)
    assert all(a.kind != "unstack" for a in volunteers[0].script)
    assert all(a.verb == "pick_and_place" for a in volunteers[1].script)


def test_scripts_are_feasible_and_never_put_a_cube_back_where_it_was() -> None:
    rng = np.random.default_rng(5)
    for v in make_volunteers(8, rng):
        stacks = {s: list(c) for s, c in v.start.stacks}
        held = None
        for action in v.script:
            if action.verb in ("pick", "pick_and_place"):
                assert held is None
                (spot,) = [s for s, c in stacks.items() if c and c[-1] == action.obj]
                stacks[spot].pop()
                held = action.obj
            if action.verb in ("place", "pick_and_place"):
                assert held == action.obj and action.target != action.obj
                below = [
                    s for s, c in stacks.items() if (s == action.target and not c) or (c and c[-1] == action.target)
                ]
                assert below, (v.index, action)
                stacks[below[0]].append(action.obj)
                held = None
        assert held is None
        assert sorted(c for cubes in stacks.values() for c in cubes) == sorted(c for _, s in v.start.stacks for c in s)


def test_the_repeating_volunteer_unstacks_several_times() -> None:
    rng = np.random.default_rng(0)
    volunteer = make_volunteers(3, rng)[2]
    script = plan_script("repeats", volunteer.start, np.random.default_rng(9))
    assert sum(a.kind == "unstack" for a in script) >= 2


def test_repeating_volunteers_unstack_from_a_stack_of_three_and_of_two() -> None:
    for v in make_volunteers(8, np.random.default_rng(2)):
        if v.style != "repeats":
            continue
        stacks = {s: list(c) for s, c in v.start.stacks}
        heights = set()
        for action in v.script:
            tops = [s for s, c in stacks.items() if c and c[-1] == action.obj]
            spot = tops[0] if tops else ""
            if action.verb == "pick" and spot:
                if action.kind == "unstack":
                    heights.add(len(stacks[spot]))
                stacks[spot].pop()
            elif action.verb == "place":
                below = [
                    s for s, c in stacks.items() if (s == action.target and not c) or (c and c[-1] == action.target)
                ]
                stacks[below[0]].append(action.obj)
        assert {2, 3} <= heights, (v.index, heights)
