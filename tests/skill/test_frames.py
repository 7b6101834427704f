from pathlib import Path

import pytest

from onedemo.demo.log import read_log, write_log
from onedemo.demo.segment import segments
from onedemo.demo.synthetic import KinematicTeacher
from onedemo.frozen import FrozenMap
from onedemo.geometry import Pose
from onedemo.scene.cells import paper_cell
from onedemo.scene.model import Node, Observation
from onedemo.scene.network import SemanticNetwork, Triplet
from onedemo.skill.conditions import DEFAULT, PAPER, Method
from onedemo.skill.diff import pi_sets
from onedemo.skill.extract import extract
from onedemo.skill.frames import select_frame
from onedemo.skill.model import Skill


def learn(tmp_path: Path, script: str, method: Method = DEFAULT) -> list[Skill]:
    header, poses = paper_cell()
    teacher = KinematicTeacher(header, poses)
    for step in script.split(";"):
        verb, *args = step.split()
        getattr(teacher, verb)(*args)
    path = tmp_path / "demo.jsonl"
    write_log(path, header, teacher.records)
    return [extract(s, method=method) for s in segments(read_log(path))]


def test_a_pick_is_relative_to_the_grasped_object_at_the_start(tmp_path: Path) -> None:
    (pick,) = learn(tmp_path, "pick red")
    assert pick.frame.branch == "grasped"
    assert (pick.frame.node, pick.frame.instant) == ("red", "k")
    assert pick.frame.facts == ("(is_holding gripper red)",)
    grasp = pick.waypoints[1].gripper2frame  # the grasp pose, in red's frame: at its centre
    assert grasp.position == pytest.approx((0.0, 0.0, 0.0), abs=1e-6)


def test_a_place_on_a_spot_is_relative_to_the_spot_at_the_end(tmp_path: Path) -> None:
    _, place = learn(tmp_path, "pick red;place spot_3")
    assert place.frame.branch == "released"
    assert (place.frame.node, place.frame.instant) == ("spot_3", "k+lambda")
    assert place.frame.facts == ("(is_holding gripper red)", "(is_occupying_spot red spot_3)")
    assert place.name == "place_cube_on_spot"
    (moved,) = place.moved
    assert place.parameter(moved.var).node == "red"
    assert moved.object2frame.position == pytest.approx((0.0, 0.0, 0.026), abs=1e-3)


def test_a_release_on_a_cube_is_relative_to_that_cube(tmp_path: Path) -> None:
    _, stack = learn(tmp_path, "pick red;place green")
    assert stack.frame.branch == "released"
    assert stack.frame.node == "green"
    assert stack.name == "stack_cube_on_cube"


def test_under_the_paper_rules_a_whole_pick_and_place_in_one_segment_gets_the_world_frame(tmp_path: Path) -> None:
    (move,) = learn(tmp_path, "pick_and_place red spot_3", PAPER)
    assert move.frame.branch == "world"
    assert move.frame.node is None
    assert move.name == "move_cube_from_spot_to_spot"
    assert "no object was grasped or released" in move.frame.reason


def network(t: float, facts: set[Triplet], poses: dict[str, Pose]) -> SemanticNetwork:
    nodes = {n: Node(n, "gripper" if n == "g" else "cube", (0.05, 0.05, 0.05)) for n in poses}
    return SemanticNetwork(t, 0.0, FrozenMap(nodes), FrozenMap(poses), True, frozenset(facts))


def test_held_throughout_and_near_a_node_at_the_end_uses_that_node() -> None:
    poses = {"g": Pose((0.4, 0, 0.1)), "o": Pose((0.4, 0, 0.1)), "n": Pose((0.45, 0, 0.025))}
    before = network(0.0, {Triplet("is_holding", ("g", "o"))}, poses)
    after = network(1.0, {Triplet("is_holding", ("g", "o")), Triplet("is_close_to", ("o", "n"))}, poses)
    frame = select_frame(pi_sets(before.facts, after.facts), before, after, {"g": "g", "o": "o", "n": "n"})
    assert (frame.branch, frame.node, frame.instant) == ("held_near", "n", "k+lambda")


def test_held_throughout_and_near_nothing_uses_the_world() -> None:
    poses = {"g": Pose((0.4, 0, 0.1)), "o": Pose((0.4, 0, 0.1)), "n": Pose((0.45, 0, 0.025))}
    before = network(0.0, {Triplet("is_holding", ("g", "o")), Triplet("is_close_to", ("o", "n"))}, poses)
    after = network(1.0, {Triplet("is_holding", ("g", "o"))}, poses)
    frame = select_frame(pi_sets(before.facts, after.facts), before, after, {"g": "g", "o": "o", "n": "n"})
    assert frame.branch == "world"


def test_with_several_candidates_the_node_nearest_the_released_object_wins() -> None:
    poses = {
        "g": Pose((0.4, 0, 0.1)),
        "o": Pose((0.4, 0, 0.06)),
        "near": Pose((0.41, 0, 0.025)),
        "far": Pose((0.38, 0, 0.025)),
    }
    before = network(0.0, {Triplet("is_holding", ("g", "o"))}, poses)
    after = network(1.0, {Triplet("is_stacked_on", ("o", "near")), Triplet("is_stacked_on", ("o", "far"))}, poses)
    var_of = {n: n for n in poses}
    frame = select_frame(pi_sets(before.facts, after.facts), before, after, var_of)
    assert frame.node == "near"
    assert "nearest of 2 candidates" in frame.reason


def test_a_pick_and_place_split_at_the_gripper_gives_a_pick_and_a_place(tmp_path: Path) -> None:
    header, poses = paper_cell()
    teacher = KinematicTeacher(header, poses)
    teacher.pick_and_place("red", "spot_3")
    path = tmp_path / "pp.jsonl"
    write_log(path, header, teacher.records)
    pick, place = (extract(s) for s in segments(read_log(path), split=True))
    assert (pick.name, pick.frame.branch, pick.frame.node) == ("pick_cube_from_spot", "grasped", "red")
    assert (place.name, place.frame.branch, place.frame.node) == ("place_cube_on_spot", "released", "spot_3")
    assert place.closed_at_start and not pick.closed_at_start
    assert pick.waypoints[-1].t_s < place.waypoints[0].t_s


def test_an_atomic_segment_is_not_split(tmp_path: Path) -> None:
    header, poses = paper_cell()
    teacher = KinematicTeacher(header, poses)
    teacher.pick("red")
    teacher.place("spot_3")
    path = tmp_path / "atomic.jsonl"
    write_log(path, header, teacher.records)
    log = read_log(path)
    assert segments(log, split=True) == segments(log)


def test_the_nearest_object_rule_is_available_for_ablations(tmp_path: Path) -> None:
    from onedemo.skill.conditions import Method

    header, poses = paper_cell()
    teacher = KinematicTeacher(header, poses)
    teacher.pick("red")
    teacher.place("spot_3")
    path = tmp_path / "d.jsonl"
    write_log(path, header, teacher.records)
    pick, place = (extract(s, method=Method(frame="nearest")) for s in segments(read_log(path)))
    assert (pick.frame.branch, pick.frame.node, pick.frame.instant) == ("nearest", "red", "k")
    # above the target spot, the spot is the nearest node; its pose at the start is used (the rule knows no k+λ)
    assert (place.frame.branch, place.frame.node, place.frame.instant) == ("nearest", "spot_3", "k")


def test_an_object_first_seen_during_a_segment_is_not_an_effect(tmp_path: Path) -> None:
    header, poses = paper_cell()
    teacher = KinematicTeacher(header, poses)
    teacher.pick("red")
    first = teacher.records[0]
    assert isinstance(first, Observation)
    teacher.records[0] = Observation(
        first.t_s, FrozenMap({k: v for k, v in first.poses.items() if k != "yellow"}), first.gripper_closed
    )  # the camera missed yellow in the first frame
    path = tmp_path / "late.jsonl"
    write_log(path, header, teacher.records)
    (pick,) = [extract(s) for s in segments(read_log(path))]
    assert {p.node for p in pick.parameters} == {"gripper", "red", "spot_2"}
    assert not any(lit.label.startswith("is_a") for lit in pick.effects)


def test_by_default_a_whole_pick_and_place_moves_relative_to_the_cube_then_to_the_target(tmp_path: Path) -> None:
    (move,) = learn(tmp_path, "pick_and_place red green")
    grasp, release = move.frames
    assert (grasp.branch, grasp.node, grasp.instant) == ("grasped", "red", "k")
    assert (release.branch, release.node, release.instant) == ("released", "green", "k+lambda")
    assert move.frame == release
    assert [w.part for w in move.waypoints] == sorted(w.part for w in move.waypoints)
    closing = next(w for w in move.waypoints if w.closed)
    assert move.frame_of(closing) == grasp and closing.gripper2frame.position == pytest.approx((0, 0, 0), abs=1e-6)
    (split_grasp, split_release) = [s.frame for s in learn_split(tmp_path, "pick_and_place red green")]
    assert (split_grasp.node, split_release.node) == (grasp.node, release.node)


def learn_split(tmp_path: Path, script: str) -> list[Skill]:
    header, poses = paper_cell()
    teacher = KinematicTeacher(header, poses)
    verb, *args = script.split()
    getattr(teacher, verb)(*args)
    path = tmp_path / "split.jsonl"
    write_log(path, header, teacher.records)
    return [extract(s) for s in segments(read_log(path), split=True)]


def test_a_move_skill_takes_the_moved_cube_first_as_its_name_says(tmp_path: Path) -> None:
    (move,) = learn(tmp_path, "pick_and_place red green")
    assert move.name == "move_cube_from_spot_to_cube"
    assert [p.node for p in move.parameters] == ["gripper", "red", "green", "spot_2"]
