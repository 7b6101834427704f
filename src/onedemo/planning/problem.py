"""Planning problems from scenes: objects, init and goal grounded by the code that grounds demonstrations.

A scene becomes a semantic network through :func:`onedemo.scene.files.scene_network` — the very update
function h that grounds every demonstration — so a fact in a problem means exactly what it meant while the
skills were learned. The ``:objects`` are the nodes of the init network, each typed by its class and named
by :func:`onedemo.names.pddl_name` with the domain's type, predicate and action names reserved (so the
gripper called ``gripper`` is the object ``o-gripper``). The ``:init`` is every fact of the init network
whose label is a predicate of the domain (the static ``is_a_*`` facts are the types). The ``:goal`` is the
relational facts of the goal network: type facts are left out (they are the types, and a goal object must
have its init class) and so is the gripper's state, unless ``include_all`` asks for it. A goal may instead
or as well be given as PDDL facts (:mod:`onedemo.planning.goal`). :func:`format_problem` writes sorted,
byte-stable text.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

from onedemo.errors import GoalError
from onedemo.names import pddl_name, type_name
from onedemo.planning.pddl import Domain
from onedemo.scene.model import GRIPPER
from onedemo.scene.network import SemanticNetwork, Triplet
from onedemo.scene.predicates import is_static


@dataclass(frozen=True, order=True)
class Fact:
    """A ground literal ``label(args…)`` over PDDL object names, possibly negated (in a goal)."""

    label: str
    args: tuple[str, ...]
    negated: bool = False

    def pddl(self) -> str:
        """The literal in PDDL."""
        atom = "(" + " ".join((self.label, *self.args)) + ")"
        return f"(not {atom})" if self.negated else atom

    @property
    def atom(self) -> Fact:
        """The positive atom of this literal."""
        return Fact(self.label, self.args)


@dataclass(frozen=True)
class Problem:
    """A PDDL problem over PDDL names.

    Attributes:
        name: The problem name.
        domain: The domain name.
        objects: ``(object, type)`` pairs, sorted by object.
        init: The true atoms of the initial state, sorted.
        goal: The goal literals, sorted.
    """

    name: str
    domain: str
    objects: tuple[tuple[str, str], ...]
    init: tuple[Fact, ...]
    goal: tuple[Fact, ...]

    @property
    def object_types(self) -> dict[str, str]:
        """Object → PDDL type."""
        return dict(self.objects)


def object_names(network: SemanticNetwork, domain: Domain) -> dict[str, str]:
    """Original node name → PDDL object name for every node of the network."""
    reserved = domain.reserved
    return {name: pddl_name(name, reserved) for name in sorted(network.nodes)}


def network_facts(network: SemanticNetwork, names: Mapping[str, str], domain: Domain) -> list[Fact]:
    """Every fact of the network over a domain predicate, in PDDL names, sorted."""
    return sorted(
        Fact(t.label, tuple(names[n] for n in t.nodes))
        for t in network.facts
        if t.label in domain.predicates and all(n in names for n in t.nodes)
    )


def goal_from_network(
    goal: SemanticNetwork, init: SemanticNetwork, domain: Domain, include_all: bool = False, source: str = "goal"
) -> tuple[Fact, ...]:
    """The goal facts of a goal network, for a problem whose objects come from ``init``.

    Args:
        goal: The grounded goal scene.
        init: The grounded init scene (its nodes are the problem's objects).
        domain: The domain (its predicates are the ones a goal may use).
        include_all: Keep the gripper's state too.
        source: The goal's file, for errors.

    Raises:
        GoalError: A goal node is not in the init scene or has another class there.
    """
    for name, node in sorted(goal.nodes.items()):
        if name not in init.nodes:
            raise GoalError(source, 0, f"expected every goal object in the init scene, found {name!r} only in the goal")
        if init.nodes[name].cls != node.cls:
            raise GoalError(
                source,
                0,
                f"object {name!r}: expected class {init.nodes[name].cls!r} as in the init scene, found {node.cls!r}",
            )
    names = object_names(init, domain)
    kept = goal_triplets(goal, include_all)
    return tuple(sorted(Fact(t.label, tuple(names[n] for n in t.nodes)) for t in kept if t.label in domain.predicates))


def goal_triplets(goal: SemanticNetwork, include_all: bool = False) -> list[Triplet]:
    """The goal rule: the relational facts of a grounded goal scene, sorted.

    Type facts are left out (they are the types, and a goal object keeps its init class), and so is every
    fact about the gripper — its state is the robot's business, not the goal's — unless ``include_all``.
    """
    grippers = {n for n, node in goal.nodes.items() if node.kind == GRIPPER}
    return sorted(
        t for t in goal.facts if not is_static(t.label) and (include_all or not grippers.intersection(t.nodes))
    )


def build_problem(domain: Domain, init: SemanticNetwork, goal: Iterable[Fact], name: str = "task") -> Problem:
    """The problem of reaching ``goal`` from the init network."""
    names = object_names(init, domain)
    objects = tuple(sorted((names[n], type_name(node.cls)) for n, node in init.nodes.items()))
    return Problem(name, domain.name, objects, tuple(network_facts(init, names, domain)), tuple(sorted(set(goal))))


def format_problem(problem: Problem) -> str:
    """The PDDL text of a problem."""
    lines = [f"(define (problem {problem.name})", f"  (:domain {problem.domain})", "  (:objects"]
    by_type: dict[str, list[str]] = {}
    for obj, pddl_type in problem.objects:
        by_type.setdefault(pddl_type, []).append(obj)
    for pddl_type in sorted(by_type):
        lines.append(f"    {' '.join(sorted(by_type[pddl_type]))} - {pddl_type}")
    lines.append("  )")
    lines.append("  (:init")
    lines += [f"    {fact.pddl()}" for fact in problem.init]
    lines.append("  )")
    lines.append("  (:goal (and")
    lines += [f"    {fact.pddl()}" for fact in problem.goal]
    lines.append("  ))")
    lines.append(")")
    return "\n".join(lines) + "\n"
