from pathlib import Path

from onedemo.demo.log import read_log
from onedemo.demo.segment import segments
from onedemo.skill.extract import extract
from onedemo.study.arrangement import arrangement_from, scene_of
from onedemo.study.reference import check_plan, classify, reference_problem

SPOTS = ["spot_1", "spot_2", "spot_3"]


def test_the_paper_skills_are_classified_by_their_effects(paper_log: Path) -> None:
    skills = [extract(s) for s in segments(read_log(paper_log))]
    kinds = [classify(s).kind for s in skills]
    assert kinds == ["unstack", "place", "pick", "stack"]
    assert classify(skills[0]).actions == (("unstack", ("cube1", "cube2")),)


def test_a_whole_pick_and_place_is_a_move(tmp_path: Path) -> None:
    from onedemo.demo.log import write_log
    from onedemo.demo.synthetic import KinematicTeacher
    from onedemo.scene.cells import paper_cell

    header, poses = paper_cell()
    teacher = KinematicTeacher(header, poses)
    teacher.pick_and_place("red", "spot_3")
    write_log(tmp_path / "pp.jsonl", header, teacher.records)
    (skill,) = [extract(s) for s in segments(read_log(tmp_path / "pp.jsonl"))]
    kind = classify(skill)
    assert kind.kind == "move"
    assert [verb for verb, _ in kind.actions] == ["pick", "place"]


def test_an_arrangement_becomes_a_scene_whose_network_has_its_stacks() -> None:
    from onedemo.scene.files import scene_network

    arrangement = arrangement_from({"spot_1": ["yellow", "green"], "spot_3": ["red"]}, SPOTS)
    network = scene_network(scene_of(arrangement))
    assert network.holds("is_occupying_spot", "yellow", "spot_1") and network.holds("is_stacked_on", "green", "yellow")
    assert network.holds("is_occupying_spot", "red", "spot_3") and network.holds("is_spot_empty", "spot_2")
    assert arrangement.describe() == "spot_1: yellow<green | spot_2: - | spot_3: red"


def test_the_reference_model_accepts_a_correct_plan_and_rejects_a_wrong_one(paper_log: Path) -> None:
    unstack, place, pick, _ = [extract(s) for s in segments(read_log(paper_log))]
    init = arrangement_from({"spot_1": ["yellow", "green"], "spot_2": ["red"]}, SPOTS)
    goal = arrangement_from({"spot_1": ["yellow"], "spot_2": ["red"], "spot_3": ["green"]}, SPOTS)
    good = check_plan([(unstack, ("gripper", "green", "yellow")), (place, ("gripper", "green", "spot_3"))], init, goal)
    assert good.valid, good.reason
    assert good.actions == ("(unstack green yellow)", "(place green spot_3)")
    bad = check_plan([(pick, ("gripper", "yellow", "spot_1")), (place, ("gripper", "yellow", "spot_3"))], init, goal)
    assert not bad.valid
    # yellow carries green: the reference model names the step and the fact
    assert bad.reason == (
        "the reference model rejects the plan: step 1 (pick_cube_from_spot gripper yellow spot_1) as reference "
        "pick(yellow, spot_1): clear(yellow) does not hold"
    )
    short = check_plan([(unstack, ("gripper", "green", "yellow"))], init, goal)
    assert short.reason == "the reference model rejects the plan: after the last step the reference goal " + (
        "at(green, spot_3) does not hold"
    )


def test_the_reference_problem_is_built_from_the_arrangements_alone() -> None:
    init = arrangement_from({"spot_1": ["yellow", "green"]}, SPOTS)
    goal = arrangement_from({"spot_2": ["green", "yellow"]}, SPOTS)
    text = reference_problem(init, goal)
    assert "(at yellow spot_1) (clear green)" in text.replace("(free spot_2) (free spot_3) (handempty) ", "")
    assert "(:goal (and (at green spot_2) (on yellow green)))" in text
