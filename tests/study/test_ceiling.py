import itertools

from onedemo.study.arrangement import arrangement_from
from onedemo.study.ceiling import all_arrangements, best_case, ceiling, reachable

CUBES = ["yellow", "red", "green"]
SPOTS = ["spot_1", "spot_2", "spot_3"]
ALL = frozenset({"pick", "place", "stack", "unstack"})
NO_UNSTACK = frozenset({"pick", "place", "stack"})


def test_three_cubes_on_three_spots_have_sixty_arrangements() -> None:
    arrangements = all_arrangements(CUBES, SPOTS)
    assert len(arrangements) == 60
    assert len(set(arrangements)) == 60
    towers = [a for a in arrangements if any(len(stack) == 3 for _, stack in a.stacks)]
    assert len(towers) == 3 * 6


def test_with_all_four_actions_every_arrangement_reaches_every_other() -> None:
    arrangements = all_arrangements(CUBES, SPOTS)
    for arrangement in arrangements:
        assert reachable(arrangement, ALL) == frozenset(arrangements)


def test_without_unstacking_a_tower_can_never_be_taken_apart() -> None:
    tower = arrangement_from({"spot_2": ["red", "green", "yellow"]}, SPOTS)
    assert reachable(tower, NO_UNSTACK) == {tower}
    flat = arrangement_from({"spot_1": ["yellow"], "spot_2": ["red"], "spot_3": ["green"]}, SPOTS)
    swapped = arrangement_from({"spot_1": ["red"], "spot_2": ["yellow"], "spot_3": ["green"]}, SPOTS)
    stacked = arrangement_from({"spot_2": ["red", "yellow"], "spot_3": ["green"]}, SPOTS)
    assert stacked in reachable(flat, NO_UNSTACK)
    assert swapped not in reachable(flat, NO_UNSTACK)  # no free spot to swap through, no way back from a stack
    assert ceiling([flat, stacked], NO_UNSTACK) == 0.5
    assert ceiling([flat, stacked], ALL) == 1.0


def test_the_best_case_program_agrees_with_exhaustive_enumeration() -> None:
    arrangements = all_arrangements(CUBES, SPOTS)
    for n in (2, 3):
        exhaustive = max(
            round(ceiling(chosen, NO_UNSTACK) * (n * n - n)) for chosen in itertools.combinations(arrangements, n)
        )
        assert best_case(n, NO_UNSTACK, CUBES, SPOTS) == exhaustive


def test_eight_volunteers_without_unstacking_solve_at_most_twenty_of_fifty_six_problems() -> None:
    # the bound behind the paper's Table 4: a domain without unstack cannot reach 48 % of 56 problems over
    # eight distinct arrangements of this cell
    assert best_case(8, NO_UNSTACK, CUBES, SPOTS) == 20
    assert best_case(8, ALL, CUBES, SPOTS) == 56
