from __future__ import annotations

from pathlib import Path

import pytest

from onedemo.errors import InputError
from onedemo.scene.network import Triplet
from onedemo.traces.learn import transitions_of
from onedemo.traces.reader import read_problem, read_signature, read_trajectory, type_ancestors

DATA = Path(__file__).parents[1] / "data" / "traces"


def write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_a_trajectory_reads_as_alternating_states_and_labels() -> None:
    traj = read_trajectory(DATA / "miconic" / "0_miconic_traj")
    assert len(traj.states) == len(traj.actions) + 1 == 5
    assert str(traj.actions[0]) == "(board f0 p2)"
    assert traj.actions[0].line == 5
    assert Triplet("lift_at", ("f0",)) in traj.states[0]
    assert Triplet("boarded", ("p2",)) in traj.states[1]
    assert Triplet("boarded", ("p2",)) not in traj.states[0]


def test_a_problem_gives_each_object_its_type() -> None:
    problem = read_problem(DATA / "tpp" / "0_tpp_prob.pddl")
    assert problem.objects["market1"] == "market"
    assert problem.objects["level0"] == "level"
    assert problem.objects["truck1"] == "truck"


def test_a_signature_gives_the_hierarchy_predicates_and_parameters() -> None:
    sig = read_signature(DATA / "tpp" / "domain.pddl")
    assert sig.types["market"] == "place"
    assert type_ancestors("depot", sig.types) == ["depot", "place", "object"]
    assert sig.predicates["next"] == (("l1", "level"), ("l2", "level"))
    assert [v for v, _ in sig.actions["load"]] == ["g", "t", "m", "l1", "l2", "l3", "l4"]


def test_constants_and_untyped_names_are_read(tmp_path: Path) -> None:
    path = write(
        tmp_path,
        "d.pddl",
        "; a comment\n(define (domain d)\n (:types a b - object)\n (:constants home - b)\n"
        " (:predicates (p ?x - a ?y) (flag))\n"
        " (:action go :parameters (?x - a ?y) :precondition (and) :effect (flag)))\n",
    )
    sig = read_signature(path)
    assert sig.constants == {"home": "b"}
    assert sig.predicates["p"] == (("x", "a"), ("y", "object"))
    assert sig.predicates["flag"] == ()
    assert sig.actions["go"] == (("x", "a"), ("y", "object"))


@pytest.mark.parametrize(
    ("text", "line", "words"),
    [
        ("(:trajectory\n(:state (p a))\n(:action (go a))\n", 1, "closing"),
        ("(:trajectory\n(:state (p a))\n(:action (go a))\n(:action (go a))\n(:state))", 4, "alternate"),
        ("(:trajectory\n(:state (p ?x)))", 2, "over objects"),
        ("(:trajectory\n(:state (p a)))\n(extra)", 3, "end of the file"),
        ("(:trajectory\n(:state (p a))\n(:action (go a)))", 1, "after the last action"),
        ("(define (problem x))", 1, ":trajectory"),
        ("", 1, "found none"),
        ("(:trajectory\n(:state (p (a))))", 2, "names only"),
    ],
)
def test_a_bad_trajectory_names_its_line(tmp_path: Path, text: str, line: int, words: str) -> None:
    path = write(tmp_path, "t", text)
    with pytest.raises(InputError) as err:
        read_trajectory(path)
    assert err.value.line == line
    assert words in err.value.message
    assert err.value.file == str(path)


def test_a_bad_problem_names_its_line(tmp_path: Path) -> None:
    path = write(tmp_path, "p.pddl", "(define (problem x)\n (:domain d)\n (:objects a - )\n)")
    with pytest.raises(InputError) as err:
        read_problem(path)
    assert err.value.line == 3
    assert "'-'" in err.value.message


def test_a_label_over_an_unknown_object_is_refused(tmp_path: Path) -> None:
    traj = write(tmp_path, "t", "(:trajectory\n(:state (p a))\n(:action (go b))\n(:state (p a)))")
    problem = write(tmp_path, "p.pddl", "(define (problem x) (:domain d) (:objects a - thing))")
    with pytest.raises(InputError) as err:
        transitions_of([read_trajectory(traj)], [read_problem(problem)])
    assert (err.value.file, err.value.line) == (str(traj), 3)
    assert "'b'" in err.value.message


def test_a_label_the_signature_does_not_know_is_refused(tmp_path: Path) -> None:
    traj = write(tmp_path, "t", "(:trajectory\n(:state (lift_at f0))\n(:action (fly f0))\n(:state (lift_at f0)))")
    problem = write(tmp_path, "p.pddl", "(define (problem x) (:domain d) (:objects f0 - floor))")
    sig = read_signature(DATA / "miconic" / "domain.pddl")
    with pytest.raises(InputError) as err:
        transitions_of([read_trajectory(traj)], [read_problem(problem)], sig)
    assert err.value.line == 3
    assert "board" in err.value.message


def test_a_wrong_arity_is_refused(tmp_path: Path) -> None:
    traj = write(tmp_path, "t", "(:trajectory\n(:state (lift_at f0))\n(:action (up f0))\n(:state (lift_at f0)))")
    problem = write(tmp_path, "p.pddl", "(define (problem x) (:domain d) (:objects f0 - floor))")
    sig = read_signature(DATA / "miconic" / "domain.pddl")
    with pytest.raises(InputError) as err:
        transitions_of([read_trajectory(traj)], [read_problem(problem)], sig)
    assert "expected 2 objects" in err.value.message


def test_problems_must_match_the_trajectories_in_number() -> None:
    trajs = [read_trajectory(DATA / "miconic" / f"{i}_miconic_traj") for i in (0, 3)]
    problems = [read_problem(DATA / "tpp" / "0_tpp_prob.pddl")] * 3
    with pytest.raises(InputError) as err:
        transitions_of(trajs, problems)
    assert err.value.file == "--problems"


def test_nesting_deeper_than_the_limit_is_refused(tmp_path: Path) -> None:
    path = write(tmp_path, "t", "(:trajectory " + "(" * 100 + ")" * 101)
    with pytest.raises(InputError) as err:
        read_trajectory(path)
    assert "nested parentheses" in err.value.message


def test_binary_data_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "t"
    path.write_bytes(b"(:trajectory \x00)")
    with pytest.raises(InputError) as err:
        read_trajectory(path)
    assert "binary" in err.value.message
