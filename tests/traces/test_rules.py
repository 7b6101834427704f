"""Each named rule of learn-traces, on small transitions written out here."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

from onedemo.scene.network import Triplet
from onedemo.skill.model import MethodName
from onedemo.traces.learn import LearnedAction, LearnedDomain, Transition, learn_domain, with_supertypes
from onedemo.traces.reader import Label, Signature, read_signature

DATA = Path(__file__).parents[1] / "data" / "traces"
MICONIC = read_signature(DATA / "miconic" / "domain.pddl")
TPP = read_signature(DATA / "tpp" / "domain.pddl")
FLOORS = {"f0": "floor", "f1": "floor", "f2": "floor", "p0": "passenger", "p1": "passenger"}


def facts(text: str) -> frozenset[Triplet]:
    out = []
    for part in text.split(")"):
        words = part.replace("(", " ").split()
        if words:
            out.append(Triplet(words[0], tuple(words[1:])))
    return frozenset(out)


def step(before: str, label: str, after: str, types: Mapping[str, str], index: int = 0) -> Transition:
    words = label.strip("()").split()
    return Transition(facts(before), Label(words[0], tuple(words[1:]), 1), facts(after), "t", index, types)


def learn(
    steps: Sequence[Transition],
    signature: Signature | None = MICONIC,
    method: MethodName = "default",
    inequalities: bool = True,
    absent_facts: bool = True,
) -> LearnedDomain:
    return learn_domain(steps, signature, method, inequalities, absent_facts)


def action(domain: LearnedDomain, name: str) -> LearnedAction:
    return next(a for a in domain.actions if a.name == name)


def pre(domain: LearnedDomain, name: str) -> set[str]:
    return {lit.pddl() for lit in action(domain, name).schema.preconditions}


def positive(domain: LearnedDomain, name: str) -> set[str]:
    return {lit.pddl() for lit in action(domain, name).schema.preconditions if not lit.negated}


def eff(domain: LearnedDomain, name: str) -> set[str]:
    return {lit.pddl() for lit in action(domain, name).schema.effects}


BOARD = step(
    "(lift_at f0) (origin p0 f0) (destin p0 f2) (above f0 f2)",
    "(board f0 p0)",
    "(lift_at f0) (origin p0 f0) (destin p0 f2) (above f0 f2) (boarded p0)",
    FLOORS,
)


def test_labelled_objects_are_parameters_in_label_order_and_nodes_of_interest() -> None:
    default = learn([BOARD])
    assert action(default, "board").parameters == (("f", "floor"), ("p", "passenger"))
    assert positive(default, "board") == {"(lift_at ?f)", "(origin ?p ?f)"}
    assert eff(default, "board") == {"(boarded ?p)"}
    assert "labelled-objects" in action(default, "board").rules
    paper = learn([BOARD], method="paper")
    assert pre(paper, "board") == set()  # ?f is in no changed triplet: the paper's rule cannot see lift_at
    assert action(paper, "board").rules == ("paper",)


UP = step("(lift_at f0) (above f0 f1) (above f0 f2)", "(up f0 f1)", "(lift_at f1) (above f0 f1) (above f0 f2)", FLOORS)


def test_static_facts_on_nodes_of_interest_are_preconditions() -> None:
    domain = learn([UP])
    assert positive(domain, "up") == {"(above ?f1 ?f2)", "(lift_at ?f1)"}  # (above f0 f2): f2 is not labelled
    assert "static-facts" in action(domain, "up").rules


def test_inequalities_only_for_same_typed_parameters_that_differed() -> None:
    assert action(learn([UP]), "up").schema.inequalities == (("f1", "f2"),)
    assert action(learn([BOARD]), "board").schema.inequalities == ()  # floor and passenger: no inequality
    assert action(learn([UP], inequalities=False), "up").schema.inequalities == ()
    same = step("(lift_at f0)", "(up f0 f0)", "(lift_at f0)", FLOORS, 1)
    assert action(learn([UP, same]), "up").schema.inequalities == ()


def test_absent_facts_are_negative_preconditions_until_a_transition_shows_them() -> None:
    depart = step(
        "(lift_at f2) (boarded p1) (destin p1 f2)", "(depart f2 p1)", "(lift_at f2) (served p1) (destin p1 f2)", FLOORS
    )
    domain = learn([BOARD, depart])
    assert "(not (served ?p))" in pre(domain, "board")  # false before and after: a delete board might have
    assert "(not (destin ?p ?f))" in pre(domain, "board")  # even a fact no transition changes
    assert "(not (boarded ?p))" not in pre(domain, "board")  # board adds it
    assert "(not (served ?p))" not in pre(learn([BOARD, depart], absent_facts=False), "board")
    served_before = step(
        "(lift_at f1) (origin p1 f1) (served p1)",
        "(board f1 p1)",
        "(lift_at f1) (origin p1 f1) (served p1) (boarded p1)",
        FLOORS,
        2,
    )
    assert "(not (served ?p))" not in pre(learn([BOARD, depart, served_before]), "board")


def test_more_transitions_refine_safely() -> None:
    other = step(
        "(lift_at f1) (origin p1 f1) (destin p1 f1)",
        "(board f1 p1)",
        "(lift_at f1) (origin p1 f1) (destin p1 f1) (boarded p1)",
        FLOORS,
        1,
    )
    one = learn([other])
    assert "(destin ?p ?f)" in pre(one, "board")  # incidental in this transition
    both = learn([BOARD, other])
    assert positive(both, "board") == {"(lift_at ?f)", "(origin ?p ?f)"}
    assert action(both, "board").schema.transitions == 2
    assert any("dropped" in note for note in action(learn([other, BOARD]), "board").notes)


def test_an_effect_already_true_in_one_transition_is_still_learned_from_another() -> None:
    again = step(
        "(lift_at f0) (origin p0 f0) (boarded p0)",
        "(board f0 p0)",
        "(lift_at f0) (origin p0 f0) (boarded p0)",
        FLOORS,
        1,
    )
    domain = learn([again, BOARD])
    assert eff(domain, "board") == {"(boarded ?p)"}
    assert "(boarded ?p)" not in pre(domain, "board")  # BOARD shows it false before


TPP_TYPES = {"g": "goods", "t": "truck", "m": "market", "d": "depot", **{f"l{i}": "level" for i in range(4)}}
LOAD_REPEATED = step(
    "(at t m) (loaded g t l0) (ready_to_load g m l1) (next l1 l0)",
    "(load g t m l0 l1 l0 l1)",
    "(at t m) (loaded g t l1) (ready_to_load g m l0) (next l1 l0)",
    TPP_TYPES,
)


def test_a_repeated_object_is_kept_only_where_its_reading_is_unambiguous() -> None:
    domain = learn([LOAD_REPEATED], TPP, absent_facts=False)
    load = action(domain, "load")
    assert load.schema.equalities == (("l1", "l3"), ("l2", "l4"))
    # every reading stays written: under (= ?l1 ?l3) and (= ?l2 ?l4) the two readings of each are one literal
    assert eff(domain, "load") == {
        "(loaded ?g ?t ?l2)",
        "(loaded ?g ?t ?l4)",
        "(not (loaded ?g ?t ?l1))",
        "(not (loaded ?g ?t ?l3))",
        "(ready_to_load ?g ?m ?l1)",
        "(ready_to_load ?g ?m ?l3)",
        "(not (ready_to_load ?g ?m ?l2))",
        "(not (ready_to_load ?g ?m ?l4))",
    }
    assert "repeated-objects" in load.rules
    assert any("kept only where equal" in note for note in load.notes)


def test_a_transition_with_distinct_objects_settles_the_reading() -> None:
    distinct = step(
        "(at t m) (loaded g t l2) (ready_to_load g m l1) (next l1 l0) (next l3 l2)",
        "(load g t m l0 l1 l2 l3)",
        "(at t m) (loaded g t l3) (ready_to_load g m l0) (next l1 l0) (next l3 l2)",
        TPP_TYPES,
        1,
    )
    domain = learn([LOAD_REPEATED, distinct], TPP, absent_facts=False)
    assert action(domain, "load").schema.equalities == ()
    assert eff(domain, "load") == {
        "(loaded ?g ?t ?l4)",
        "(not (loaded ?g ?t ?l3))",
        "(ready_to_load ?g ?m ?l1)",
        "(not (ready_to_load ?g ?m ?l2))",
    }
    assert {"(at ?t ?m)", "(loaded ?g ?t ?l3)", "(ready_to_load ?g ?m ?l2)", "(next ?l2 ?l1)"} <= pre(domain, "load")


def test_the_paper_binds_a_repeated_object_to_its_first_position() -> None:
    domain = learn([LOAD_REPEATED], TPP, method="paper")
    assert eff(domain, "load") == {
        "(loaded ?g ?t ?l2)",
        "(not (loaded ?g ?t ?l1))",
        "(ready_to_load ?g ?m ?l1)",
        "(not (ready_to_load ?g ?m ?l2))",
    }
    assert action(domain, "load").schema.equalities == ()


def test_types_are_the_signatures_else_the_most_specific_the_problems_give() -> None:
    to_market = step("(at t d) (connected d m)", "(drive t d m)", "(at t m) (connected d m)", TPP_TYPES)
    to_depot = step("(at t m) (connected m d)", "(drive t m d)", "(at t d) (connected m d)", TPP_TYPES, 1)
    assert action(learn([to_market], None), "drive").parameters == (
        ("truck", "truck"),
        ("depot", "depot"),
        ("market", "market"),
    )
    assert action(learn([to_market], TPP), "drive").parameters == (
        ("t", "truck"),
        ("from", "place"),
        ("to", "place"),
    )
    assert action(learn([to_market], TPP, method="paper"), "drive").parameters == (
        ("t", "truck"),
        ("from", "depot"),
        ("to", "market"),
    )
    flat = learn([to_market, to_depot], None)  # no signature: depots and markets share no type but object
    assert flat.types["depot"] == flat.types["market"] == "depot_or_market"
    assert flat.types["depot_or_market"] == "object"
    drive = action(flat, "drive")
    assert [t for _, t in drive.parameters] == ["truck", "depot_or_market", "depot_or_market"]
    assert [v for v, _ in drive.parameters] == ["truck", "depot_or_market1", "depot_or_market2"]


def test_a_constant_is_a_node_of_interest_and_stays_itself(tmp_path: Path) -> None:
    path = tmp_path / "d.pddl"
    path.write_text(
        "(define (domain d) (:types tray place) (:constants kitchen - place)"
        " (:predicates (at ?t - tray ?p - place) (ready ?t - tray))"
        " (:action fill :parameters (?t - tray) :precondition (and) :effect (ready ?t)))",
        encoding="utf-8",
    )
    fill = step("(at t1 kitchen)", "(fill t1)", "(at t1 kitchen) (ready t1)", {"t1": "tray", "kitchen": "place"})
    domain = learn([fill], read_signature(path))
    assert pre(domain, "fill") == {"(at ?t ?kitchen)"}  # Literal.pddl marks every argument; the writer does not
    text_args = [lit.args for lit in action(domain, "fill").schema.preconditions]
    assert text_args == [("t", "kitchen")]


def test_an_add_wins_over_a_delete_when_the_label_repeats_an_object() -> None:
    there = step("(lift_at f0) (above f0 f1)", "(up f0 f1)", "(lift_at f1) (above f0 f1)", FLOORS)
    stay = step("(lift_at f1)", "(up f1 f1)", "(lift_at f1)", FLOORS, 1)  # deleted and added back: no change
    assert eff(learn([there, stay]), "up") == {"(lift_at ?f2)", "(not (lift_at ?f1))"}


def test_a_change_another_transition_explains_alone_takes_that_reading() -> None:
    distinct = step(
        "(at t m) (loaded g t l2) (ready_to_load g m l1) (next l1 l0) (next l3 l2)",
        "(load g t m l0 l1 l2 l3)",
        "(at t m) (loaded g t l3) (ready_to_load g m l0) (next l1 l0) (next l3 l2)",
        TPP_TYPES,
        1,
    )
    # in the repeated transition (not (loaded g t l0)) reads ?l1 or ?l3: the distinct one shows ?l3 alone
    effects = eff(learn([LOAD_REPEATED, distinct], TPP, absent_facts=False), "load")
    assert "(not (loaded ?g ?t ?l1))" not in effects
    assert "(not (loaded ?g ?t ?l3))" in effects


def test_an_action_no_transition_shows_requires_everything_and_does_nothing() -> None:
    domain = learn([BOARD])
    depart = action(domain, "depart")
    assert depart.rules == ("unobserved-actions",)
    assert depart.schema.effects == ()
    assert pre(domain, "depart") == {
        "(boarded ?p)",
        "(served ?p)",
        "(lift_at ?f)",
        "(origin ?p ?f)",
        "(destin ?p ?f)",
    }
    assert [a.name for a in domain.actions] == ["board", "depart", "up", "down"]  # the signature's order
    assert [a.name for a in learn([BOARD], method="paper").actions] == ["board"]
    assert [a.name for a in learn([BOARD], None).actions] == ["board"]


def test_an_action_without_effect_restates_a_precondition_so_planners_accept_it() -> None:
    from onedemo.traces.domain_text import format_learned_domain

    text = format_learned_domain(learn([BOARD]))
    depart = text[text.index("(:action depart") :]
    depart = depart[: depart.index("\n  )")]
    assert ":effect (and (boarded ?p))" in depart  # its first precondition, true already: no change
    assert "restates its precondition (boarded ?p)" in text


def test_types_that_share_only_object_get_a_declared_supertype_and_stay_a_tree() -> None:
    flat = {"a": "object", "b": "object", "c": "object", "d": "object"}
    nested = with_supertypes(flat, [{"a", "b"}, {"a", "b", "c"}, {"d"}])
    assert nested == {
        **flat,
        "a": "a_or_b",
        "b": "a_or_b",
        "c": "a_or_b_or_c",
        "a_or_b": "a_or_b_or_c",
        "a_or_b_or_c": "object",
    }
    crossing = with_supertypes(flat, [{"a", "b"}, {"b", "c"}], taken={"a_or_b_or_c"})
    assert crossing == {**flat, "a": "a_or_b_or_c_", "b": "a_or_b_or_c_", "c": "a_or_b_or_c_", "a_or_b_or_c_": "object"}
    assert with_supertypes(flat, [{"a", "object"}]) == flat  # an untyped object: only object holds it
    deep = {"depot": "place", "market": "place", "place": "object", "truck": "object"}
    assert with_supertypes(deep, [{"depot", "market"}]) == deep  # place holds them already
    assert with_supertypes(deep, [{"depot", "truck"}])["place"] == "place_or_truck"
