"""The alternatives of the paper's Table 2, used by the ablations, change exactly what they claim."""

from pathlib import Path

from onedemo.demo.log import read_log
from onedemo.demo.segment import segments
from onedemo.skill.conditions import Method
from onedemo.skill.extract import extract


def skill_at(paper_log: Path, index: int, method: Method) -> set[str]:
    skill = extract(segments(read_log(paper_log))[index], method=method)
    return {lit.pddl() for lit in skill.preconditions} | {"=> " + lit.pddl() for lit in skill.effects}


def test_effects_from_pi_plus_only_drop_the_delete_list(paper_log: Path) -> None:
    paper = skill_at(paper_log, 3, Method())
    plus_only = skill_at(paper_log, 3, Method(effects="plus_only"))
    assert "=> (not (is_holding ?gripper ?cube1))" in paper
    assert not any(s.startswith("=> (not") for s in plus_only)


def test_preconditions_from_pi_minus_only_drop_the_invariants(paper_log: Path) -> None:
    minus_only = extract(segments(read_log(paper_log))[3], method=Method(preconditions="minus_only"))
    assert {lit.origin for lit in minus_only.preconditions} == {"pi_minus"}


def test_preconditions_from_all_of_pi_k_take_every_node_as_a_parameter(paper_log: Path) -> None:
    everything = extract(segments(read_log(paper_log))[2], method=Method(preconditions="all"))
    assert {p.node for p in everything.parameters} == {
        "gripper",
        "yellow",
        "red",
        "green",
        "spot_1",
        "spot_2",
        "spot_3",
    }
