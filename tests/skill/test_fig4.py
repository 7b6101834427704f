"""The paper's worked example (Fig. 4): stacking a green cylinder on a yellow and a magenta cube."""

from onedemo.scene.network import Triplet
from onedemo.skill.conditions import conditions, nodes_of_interest
from onedemo.skill.diff import pi_sets

# n1 red pyramid, n2 blue cube, n3 gripper, n4 yellow cube, n5 green cylinder, n6 robot, n7 magenta cube
BEFORE = {
    Triplet("on_top", ("n1", "n2")),
    Triplet("close_to", ("n7", "n4")),
    Triplet("has", ("n6", "n3")),
    Triplet("holding", ("n3", "n5")),
}
AFTER = {
    Triplet("on_top", ("n1", "n2")),
    Triplet("close_to", ("n7", "n4")),
    Triplet("has", ("n6", "n3")),
    Triplet("on_top", ("n5", "n4")),
    Triplet("on_top", ("n5", "n7")),
}


def test_fig4_pi_sets_are_those_printed_in_the_paper() -> None:
    pi = pi_sets(BEFORE, AFTER)
    assert pi.plus == {Triplet("on_top", ("n5", "n4")), Triplet("on_top", ("n5", "n7"))}
    assert pi.minus == {Triplet("holding", ("n3", "n5"))}
    assert pi.same == {Triplet("on_top", ("n1", "n2")), Triplet("close_to", ("n7", "n4")), Triplet("has", ("n6", "n3"))}


def test_fig4_the_three_sets_partition_every_triplet() -> None:
    pi = pi_sets(BEFORE, AFTER)
    assert pi.plus | pi.minus | pi.same == BEFORE | AFTER
    assert not (pi.plus & pi.minus) and not (pi.plus & pi.same) and not (pi.minus & pi.same)


def test_fig4_nodes_of_interest() -> None:
    assert nodes_of_interest(pi_sets(BEFORE, AFTER)) == {"n3", "n4", "n5", "n7"}


def test_fig4_preconditions_keep_close_to_and_drop_has_and_the_pyramid() -> None:
    cond = conditions(pi_sets(BEFORE, AFTER))
    assert cond.preconditions == {Triplet("holding", ("n3", "n5")), Triplet("close_to", ("n7", "n4"))}
    assert cond.pre_from_minus == {Triplet("holding", ("n3", "n5"))}
    assert cond.pre_from_same == {Triplet("close_to", ("n7", "n4"))}


def test_fig4_effects_add_both_on_top_and_delete_holding() -> None:
    cond = conditions(pi_sets(BEFORE, AFTER))
    assert cond.add == {Triplet("on_top", ("n5", "n4")), Triplet("on_top", ("n5", "n7"))}
    assert cond.delete == {Triplet("holding", ("n3", "n5"))}


def test_fig4_lifted_action_matches_the_paper() -> None:
    from onedemo.scene.model import Node
    from onedemo.skill.lift import lift

    nodes = {
        "n1": Node("n1", "pyramid", (0.05, 0.05, 0.05)),
        "n2": Node("n2", "cube", (0.05, 0.05, 0.05)),
        "n3": Node("n3", "gripper"),
        "n4": Node("n4", "cube", (0.05, 0.05, 0.05)),
        "n5": Node("n5", "cylinder", (0.05, 0.05, 0.05)),
        "n6": Node("n6", "robot", (0.2, 0.2, 0.5)),
        "n7": Node("n7", "cube", (0.05, 0.05, 0.05)),
    }
    lifted = lift(conditions(pi_sets(BEFORE, AFTER)), nodes, focus="n5")
    g, x, y, z = (lifted.var_of[n] for n in ("n3", "n5", "n4", "n7"))
    assert [(p.var, p.cls) for p in lifted.parameters] == [(g, "gripper"), (x, "cylinder"), (y, "cube"), (z, "cube")]
    assert {lit.pddl() for lit in lifted.preconditions} == {f"(close_to ?{z} ?{y})", f"(holding ?{g} ?{x})"}
    assert {lit.pddl() for lit in lifted.effects} == {
        f"(on_top ?{x} ?{y})",
        f"(on_top ?{x} ?{z})",
        f"(not (holding ?{g} ?{x}))",
    }
    assert lifted.inequalities == ((y, z),)
