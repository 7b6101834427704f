"""The PDDL text of a learned domain: deterministic, with each action's rules stated in a comment.

The header lists the types under their parents, the constants and the predicates with their argument types
(``?a ?b …``). Each action is preceded by ``;`` comment lines: how many transitions it was learned from, the
named rules that shaped it (:data:`onedemo.traces.learn.RULES`) and what they decided (parameters kept equal,
preconditions dropped by refinement). Parameters follow the label's order. Arguments that are variables get
``?``; constants stay as they are. The requirements follow the content: ``:negative-preconditions`` when a
precondition is negated, ``:equality`` when one says ``=``. The actions come in the signature's order, else
by name. An action with no effect (one no transition shows) restates a precondition as its effect, which
changes nothing: unified-planning writes an action without an effect in a form Fast Downward refuses.
"""

from __future__ import annotations

from onedemo.planning.pddl import conjunction
from onedemo.traces.learn import RULES, LearnedAction, LearnedDomain
from onedemo.traces.reader import OBJECT


def format_learned_domain(domain: LearnedDomain) -> str:
    """The PDDL text of ``domain``."""
    actions = domain.actions  # in the signature's order, else by name (learn_domain)
    negative = any(lit.negated for a in actions for lit in a.schema.preconditions)
    equality = any(a.schema.inequalities or a.schema.equalities for a in actions)
    requirements = [":strips", ":typing"] + [":negative-preconditions"] * negative + [":equality"] * equality
    lines = [
        f"; learned by onedemo learn-traces, method {domain.method}, from {domain.transitions} transition(s)"
        f" of {domain.trajectories} trajectory(ies); the rules:",
        *(f";   {rule}: {RULES[rule]}" for rule in sorted({r for a in actions for r in a.rules})),
        f"(define (domain {domain.name})",
        f"  (:requirements {' '.join(requirements)})",
        "  (:types",
    ]
    by_parent: dict[str, list[str]] = {}
    for child, parent in domain.types.items():
        by_parent.setdefault(parent, []).append(child)
    for parent in sorted(by_parent, key=lambda p: (p != OBJECT, p)):
        lines.append(f"    {' '.join(sorted(by_parent[parent]))} - {parent}")
    lines.append("  )")
    if domain.constants:
        by_type: dict[str, list[str]] = {}
        for name, pddl_type in domain.constants.items():
            by_type.setdefault(pddl_type, []).append(name)
        consts = " ".join(f"{' '.join(sorted(names))} - {t}" for t, names in sorted(by_type.items()))
        lines.append(f"  (:constants {consts})")
    lines.append("  (:predicates")
    for label, arg_types in sorted(domain.predicates.items()):
        args = "".join(f" ?{_arg_name(i)} - {t}" for i, t in enumerate(arg_types))
        lines.append(f"    ({label}{args})")
    lines.append("  )")
    for action in actions:
        lines.extend(_action_lines(action, frozenset(domain.constants)))
    lines.append(")")
    return "\n".join(lines) + "\n"


def _arg_name(i: int) -> str:
    return chr(ord("a") + i) if i < 26 else f"a{i}"


def _action_lines(action: LearnedAction, constants: frozenset[str]) -> list[str]:
    constants -= {v for v, _ in action.parameters}  # a variable named as a constant stays a variable
    schema = action.schema
    pre = [lit.pddl(constants) for lit in schema.preconditions]
    pre += [f"(= ?{a} ?{b})" for a, b in schema.equalities]
    pre += [f"(not (= ?{a} ?{b}))" for a, b in schema.inequalities]
    effects = [lit.pddl(constants) for lit in schema.effects]
    params = " ".join(f"?{v} - {t}" for v, t in action.parameters)
    out = [f"  ; {action.name}: {schema.transitions} transition(s); rules: {', '.join(action.rules)}"]
    out += [f"  ;   {note}" for note in action.notes]
    if not effects:
        again = next((lit for lit in schema.preconditions if not lit.negated), None)
        if again is None:
            return [*out, f"  ;   {action.name} has no effect and no precondition to restate: not written"]
        effects = [again.pddl(constants)]
        out.append(f"  ;   no effect learned: it restates its precondition {effects[0]}, which changes nothing")
    out += [
        f"  (:action {action.name}",
        f"    :parameters ({params})",
        f"    :precondition {conjunction(pre)}",
        f"    :effect {conjunction(effects)}",
        "  )",
    ]
    return out
