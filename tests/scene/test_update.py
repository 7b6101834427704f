import numpy as np
import pytest

from onedemo.frozen import FrozenMap
from onedemo.geometry import TOOL_DOWN, Pose
from onedemo.scene.geometry_arrays import Layout, SceneArrays
from onedemo.scene.geometry_rows import SceneRows
from onedemo.scene.model import Header, Node, Observation
from onedemo.scene.network import SemanticNetwork, Triplet
from onedemo.scene.predicates import PredicateSet, custom_relation, default_predicates
from onedemo.scene.update import Evaluator, initial_network, update

CUBE = (0.05, 0.05, 0.05)


def cell(*objects: str) -> Header:
    nodes = [Node("g", "gripper"), Node("s1", "spot", (0.08, 0.08, 0.0)), Node("s2", "spot", (0.08, 0.08, 0.0))]
    nodes += [Node(name, "cube", CUBE) for name in objects]
    fixed = {"s1": Pose((0.4, 0.0, 0.0)), "s2": Pose((0.4, 0.2, 0.0))}
    return Header(0.0, tuple(nodes), FrozenMap(fixed))


def observe(
    header: Header, poses: dict[str, Pose], closed: bool = False, t: float = 0.0, network: SemanticNetwork | None = None
) -> SemanticNetwork:
    return update(network or initial_network(header), Observation(t, FrozenMap(poses), closed), header)


def at(x: float, y: float, z: float) -> Pose:
    return Pose((x, y, z))


def test_a_cube_on_a_spot_occupies_it_and_the_other_spot_is_empty() -> None:
    header = cell("a")
    net = observe(header, {"g": Pose((0.3, 0, 0.3), TOOL_DOWN), "a": at(0.4, 0.0, 0.025)})
    assert net.holds("is_occupying_spot", "a", "s1")
    assert net.holds("is_spot_empty", "s2")
    assert not net.holds("is_spot_empty", "s1")
    assert net.holds("is_clear_from_top", "a")
    assert net.holds("is_gripper_empty", "g")
    assert net.holds("is_a_cube", "a") and net.holds("is_an_object", "a") and net.holds("is_a_spot", "s1")


def test_only_the_bottom_of_a_stack_occupies_the_spot() -> None:
    header = cell("a", "b")
    net = observe(header, {"g": at(0.3, 0, 0.3), "a": at(0.4, 0.0, 0.025), "b": at(0.401, 0.0, 0.0755)})
    assert net.holds("is_stacked_on", "b", "a")
    assert not net.holds("is_occupying_spot", "b", "s1")
    assert not net.holds("is_clear_from_top", "a")
    assert net.holds("is_clear_from_top", "b")


def test_an_object_bridging_two_others_is_stacked_on_both() -> None:
    poses = {"g": at(0, 0, 0.4), "a": at(0.4, -0.03, 0.025), "b": at(0.4, 0.03, 0.025), "plank": at(0.4, 0.0, 0.06)}
    header = Header(
        0.0,
        (
            Node("g", "gripper"),
            Node("a", "cube", CUBE),
            Node("b", "cube", CUBE),
            Node("plank", "plank", (0.05, 0.12, 0.02)),
        ),
    )
    net = observe(header, poses)
    assert net.holds("is_stacked_on", "plank", "a") and net.holds("is_stacked_on", "plank", "b")


def test_holding_needs_a_closed_gripper_at_the_object() -> None:
    header = cell("a")
    open_net = observe(header, {"g": at(0.4, 0, 0.025), "a": at(0.4, 0.0, 0.025)}, closed=False)
    closed_net = observe(header, {"g": at(0.4, 0, 0.025), "a": at(0.4, 0.0, 0.025)}, closed=True)
    assert not open_net.holds("is_holding", "g", "a")
    assert closed_net.holds("is_holding", "g", "a")
    assert not closed_net.holds("is_gripper_empty", "g")
    assert not closed_net.holds("is_occupying_spot", "a", "s1")  # a held object occupies nothing


def test_hysteresis_keeps_a_relation_between_enter_and_exit_thresholds() -> None:
    header = cell("a")
    net = observe(header, {"g": at(0.4, 0, 0.025), "a": at(0.4, 0, 0.025)}, closed=True)
    assert net.holds("is_holding", "g", "a")
    net = observe(header, {"g": at(0.4, 0, 0.055)}, closed=True, network=net)  # 3 cm: within exit (4 cm)
    assert net.holds("is_holding", "g", "a")
    net = observe(header, {"g": at(0.4, 0, 0.075)}, closed=True, network=net)  # 5 cm: beyond exit
    assert not net.holds("is_holding", "g", "a")
    net = observe(header, {"g": at(0.4, 0, 0.055)}, closed=True, network=net)  # back to 3 cm: not within enter
    assert not net.holds("is_holding", "g", "a")


def test_a_measure_jittering_around_a_threshold_flips_the_relation_at_most_once() -> None:
    rng = np.random.default_rng(7)
    header = cell("a")
    for start_height in (0.010, 0.0115):  # the gap between a's bottom and the table, around enter = 0.01
        net = initial_network(header)
        flips, previous = 0, None
        for k in range(300):
            gap = start_height + rng.normal(0.0, 0.002)
            net = observe(header, {"g": at(0.3, 0, 0.3), "a": at(0.4, 0, 0.025 + gap)}, t=k / 30, network=net)
            now = net.holds("is_occupying_spot", "a", "s1")
            flips += previous is not None and now != previous
            previous = now
        assert flips <= 1


def test_a_node_missing_from_a_frame_keeps_its_state_and_an_unseen_node_is_absent() -> None:
    header = cell("a", "b")
    net = observe(header, {"g": at(0.3, 0, 0.3), "a": at(0.4, 0.0, 0.025)})
    assert "b" not in net.nodes
    net = observe(header, {"g": at(0.3, 0.1, 0.3)}, network=net)
    assert net.holds("is_occupying_spot", "a", "s1")
    assert net.poses["a"] == at(0.4, 0.0, 0.025)


def random_scene(rng: np.random.Generator, n: int) -> tuple[Header, dict[str, Pose]]:
    nodes = [Node("g", "gripper")] + [Node(f"s{i}", "spot", (0.08, 0.08, 0.0)) for i in range(n // 3)]
    sizes = rng.uniform(0.03, 0.07, (n, 3))
    nodes += [Node(f"o{i}", "cube", (float(s[0]), float(s[1]), float(s[2]))) for i, s in enumerate(sizes)]
    poses: dict[str, Pose] = {}
    for node in nodes:
        q = rng.normal(size=4) * [0.1, 0.1, 1, 1]
        z = 0.0 if node.kind == "spot" else float(rng.choice([0.02, 0.025, 0.05, 0.075, 0.1]))
        poses[node.name] = Pose.from_list([*rng.uniform(0.2, 0.45, 2), z, *(q / np.linalg.norm(q))])
    return Header(0.0, tuple(nodes)), poses


EVALUATORS: tuple[Evaluator, ...] = ("auto", "vector", "pairs", "naive")


def run_all(header: Header, frames: list[Observation], predicates: PredicateSet, trial: int) -> None:
    """Updates one network per evaluator through ``frames``; each must give the naive reference's facts."""
    networks = {evaluator: initial_network(header) for evaluator in EVALUATORS}
    for k, obs in enumerate(frames):
        for evaluator in EVALUATORS:
            networks[evaluator] = update(networks[evaluator], obs, header, predicates, evaluator)
        for evaluator in EVALUATORS:
            assert networks[evaluator].facts == networks["naive"].facts, f"{evaluator}, trial {trial}, frame {k}"
            assert networks[evaluator].t_s == obs.t_s


def test_every_evaluator_agrees_with_the_naive_one_on_random_scenes() -> None:
    rng = np.random.default_rng(11)
    predicates = default_predicates(close_to=True)
    for trial in range(40):
        header, poses = random_scene(rng, int(rng.integers(2, 12)))
        frames = []
        for k in range(4):  # a few frames, so that hysteresis is compared too
            jittered = {
                n: Pose.from_list([*np.add(p.position, rng.normal(0, 0.01, 3)), *p.quaternion])
                for n, p in poses.items()
            }
            frames.append(Observation(k / 30, FrozenMap(jittered), bool(rng.random() < 0.5)))
        run_all(header, frames, predicates, trial)


def test_users_register_their_own_predicates() -> None:
    def higher(a: Node, b: Node, arrays: SceneArrays, ia: int, ib: int) -> float:
        return float(arrays.position[ib, 2] - arrays.position[ia, 2])  # <= 0 when a is at least as high as b

    predicates = default_predicates().with_relation(
        custom_relation("is_higher_than", ("cube", "cube"), higher, -0.01, 0.0)
    )
    header = cell("a", "b")
    obs = Observation(0.0, FrozenMap({"g": at(0, 0, 0.4), "a": at(0.4, 0, 0.1), "b": at(0.4, 0.2, 0.025)}), False)
    net = update(initial_network(header), obs, header, predicates)
    assert Triplet("is_higher_than", ("a", "b")) in net.facts
    assert Triplet("is_higher_than", ("b", "a")) not in net.facts


def test_custom_predicates_refuse_an_exit_threshold_below_enter() -> None:
    with pytest.raises(ValueError, match="exit threshold"):
        custom_relation("bad", ("cube", "cube"), lambda a, b, s, i, j: 0.0, 0.1, 0.05)


def test_without_hysteresis_a_jittering_measure_chatters() -> None:
    rng = np.random.default_rng(5)
    header = cell("a")
    predicates = default_predicates().without_hysteresis()
    net, flips, previous = initial_network(header), 0, None
    for k in range(300):
        gap = 0.01 + rng.normal(0.0, 0.002)
        obs = Observation(k / 30, FrozenMap({"g": at(0.3, 0, 0.3), "a": at(0.4, 0, 0.025 + gap)}), False)
        net = update(net, obs, header, predicates)
        now = net.holds("is_occupying_spot", "a", "s1")
        flips += previous is not None and now != previous
        previous = now
    assert flips > 20


def test_thresholds_are_configurable() -> None:
    header = cell("a")
    far = {"g": at(0.4, 0, 0.055), "a": at(0.4, 0, 0.025)}  # TCP 3 cm from the centre: beyond enter (2 cm)
    default = update(initial_network(header), Observation(0.0, FrozenMap(far), True), header)
    assert not default.holds("is_holding", "g", "a")
    looser = default_predicates().with_thresholds("is_holding", 1, enter=0.035, exit=0.05)
    net = update(initial_network(header), Observation(0.0, FrozenMap(far), True), header, looser)
    assert net.holds("is_holding", "g", "a")


def crowded_scene(rng: np.random.Generator, n: int) -> tuple[Header, dict[str, Pose]]:
    """``n`` objects packed on a table about 0.6 m wide, so that many pairs are near and most are far."""
    header, poses = random_scene(rng, n)
    spread = {
        name: Pose.from_list([*rng.uniform(0.0, 0.6, 2), pose.position[2], *pose.quaternion])
        for name, pose in poses.items()
    }
    return header, spread


def test_every_evaluator_agrees_with_the_naive_one_on_random_scenes_of_100_objects() -> None:
    rng = np.random.default_rng(12)
    predicates = default_predicates(close_to=True)
    for trial in range(2):
        header, poses = crowded_scene(rng, 100)
        frames = []
        for k in range(3):
            moved = {
                n: Pose.from_list([*np.add(p.position, rng.normal(0, 0.01, 3)), *p.quaternion])
                for n, p in poses.items()
                if rng.random() < 0.7  # some nodes keep their pose object: their rows are reused
            }
            frames.append(Observation(k / 30, FrozenMap(moved), bool(rng.random() < 0.5)))
        run_all(header, frames, predicates, trial)


def test_a_still_scene_repeated_keeps_agreeing_with_the_naive_evaluator() -> None:
    rng = np.random.default_rng(13)
    predicates = default_predicates(close_to=True)
    for trial in range(20):
        header, poses = random_scene(rng, int(rng.integers(2, 12)))
        frames = []
        for k in range(6):
            if k % 3 == 0:  # a new pose now and then, then the same pose objects again (hysteresis settles)
                poses = {
                    n: Pose.from_list([*np.add(p.position, rng.normal(0, 0.01, 3)), *p.quaternion])
                    for n, p in poses.items()
                }
            frames.append(Observation(k / 30, FrozenMap(poses), k >= 3))
        run_all(header, frames, predicates, trial)


def test_only_one_object_moving_keeps_every_evaluator_with_the_naive_one() -> None:
    rng = np.random.default_rng(15)
    predicates = default_predicates(close_to=True)
    for trial in range(20):
        header, poses = random_scene(rng, int(rng.integers(2, 12)))
        frames = []
        for k in range(8):  # the others keep their pose objects: their relations are taken as they were
            name = sorted(poses)[int(rng.integers(len(poses)))]
            poses = dict(poses)
            poses[name] = poses[name].translated(*rng.normal(0, 0.01, 3))
            frames.append(Observation(k / 30, FrozenMap(poses), bool(k % 4 >= 2)))
        run_all(header, frames, predicates, trial)


def test_a_user_measure_in_a_small_cell_is_evaluated_pair_by_pair_as_with_numpy() -> None:
    def higher(a: Node, b: Node, arrays: SceneArrays, ia: int, ib: int) -> float:
        return float(arrays.position[ib, 2] - arrays.position[ia, 2])

    rng = np.random.default_rng(16)
    higher_than = custom_relation("is_higher_than", ("cube", "cube"), higher, 0, 0.01)
    predicates = default_predicates().with_relation(higher_than)
    for trial in range(5):
        header, poses = random_scene(rng, 5)
        frames = [Observation(k / 30, FrozenMap(poses), False) for k in range(2)]
        run_all(header, frames, predicates, trial)


def test_a_network_given_as_triplets_updates_as_the_one_update_made() -> None:
    from dataclasses import replace

    rng = np.random.default_rng(14)
    predicates = default_predicates(close_to=True)
    for _ in range(10):
        header, poses = random_scene(rng, 8)
        made = update(initial_network(header), Observation(0.0, FrozenMap(poses), True), header, predicates)
        given = replace(made, facts=frozenset(made.facts))  # no arrays: the update rebuilds them from the triplets
        nudged = {n: p.translated(*rng.normal(0, 0.01, 3)) for n, p in poses.items()}
        obs = Observation(0.1, FrozenMap(nudged), True)
        assert update(made, obs, header, predicates).facts == update(given, obs, header, predicates).facts


def test_new_nodes_keep_the_facts_of_the_others_through_the_update() -> None:
    header = cell("a", "b")
    net = observe(header, {"g": at(0.4, 0, 0.025), "a": at(0.4, 0.0, 0.025)}, closed=True)
    assert net.holds("is_holding", "g", "a")
    net = observe(header, {"g": at(0.4, 0, 0.055), "b": at(0.4, 0.2, 0.025)}, closed=True, network=net)
    assert net.holds("is_holding", "g", "a")  # within exit, held before: the matrix moved to the new layout
    assert net.holds("is_occupying_spot", "b", "s2")


def test_odd_thresholds_give_every_evaluator_the_naive_facts() -> None:
    rng = np.random.default_rng(17)
    odd = (
        default_predicates(close_to=True)
        .with_thresholds("is_holding", 1, enter=0.05, exit=0.01)  # exit below enter: entering alone decides
        .with_thresholds("is_stacked_on", 1, enter=0.0, exit=0.0)
        .with_thresholds("is_close_to", 0, enter=float("nan"), exit=float("nan"))  # never holds, never pruned
    )
    for trial in range(10):
        header, poses = random_scene(rng, int(rng.integers(2, 10)))
        frames = [
            Observation(
                k / 30,
                FrozenMap({n: p.translated(*rng.normal(0, 0.01, 3)) for n, p in poses.items()}),
                bool(k % 2),
            )
            for k in range(4)
        ]
        run_all(header, frames, odd, trial)


def test_both_geometries_hold_the_same_numbers_to_the_last_bit() -> None:
    """The vectorised and per-pair measures read the same geometry, so a fact at a threshold cannot differ."""
    rng = np.random.default_rng(18)
    for _ in range(50):
        header, poses = random_scene(rng, int(rng.integers(2, 30)))
        layout = Layout.of(header.nodes)
        pose_list = [poses[node.name] for node in header.nodes]
        arrays = SceneArrays.stack(layout, pose_list, 0.0, False)
        rows = SceneRows.stack(layout, pose_list, 0.0, False).rows
        assert [[r.x, r.y, r.z] for r in rows] == arrays.position.tolist()
        assert [list(r.rotation) for r in rows] == arrays.rotation.reshape(-1, 9).tolist()
        assert [[r.hx, r.hy, r.hz] for r in rows] == arrays.half.tolist()
