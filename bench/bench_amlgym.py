"""onedemo's one-shot action models against SAM on AMLGym's benchmarks, scored in the same run.

For every AMLGym domain with learning trajectories and every budget N — ``one`` (the first transition of each
operator, in trajectory order, each as a one-step trajectory), then the first 1, 3 and 10 trajectories — three
learners see exactly the same trajectory files: onedemo's default method, the paper's rule as written
(``--method paper``) and SAM (``n-sam``, called as AMLGym's own adapter calls it). Each model is scored with
AMLGym's ``syntactic_precision`` and ``syntactic_recall`` (the ``mean`` over operators), raw and with every
``=`` literal left out of the model (AMLGym counts ``(not (= …))`` as a false negative precondition), and with
``problem_solving`` on the domain's solving problems (solving ratio, false-plan ratio), the planner bounded
by ``--timeout`` seconds per problem. AMLGym ships empty learning problems for visitall's trajectories 3-9:
their objects are typed from the signature (:func:`_typed_objects`). Progress goes to stderr; the tables
(one per N, and the means) to stdout as Markdown, and every number to ``--json``.

Needs the ``bench`` extra (docs/benchmarks.md): ``python bench/bench_amlgym.py [--domains a,b] [--budgets
one,1,3,10] [--timeout S] [--no-solving] [--json FILE] [--keep DIR]``; ``--tables-from A.json B.json``
prints the tables of saved runs together.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import logging
import os
import re
import sys
import tempfile
import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from onedemo.skill.model import MethodName
from onedemo.traces.domain_text import format_learned_domain
from onedemo.traces.learn import learn_files
from onedemo.traces.reader import Trajectory, read_signature, read_trajectory

BUDGETS = ("one", "1", "3", "10")
LEARNERS = ("onedemo", "paper", "sam")


def benchmarks_root() -> Path:
    """AMLGym's benchmark folder (raises ImportError when amlgym is not installed)."""
    import amlgym.benchmarks

    return Path(amlgym.benchmarks.__file__).parent


def domains_with_trajectories(root: Path) -> list[str]:
    """The domains with learning trajectories, sorted."""
    return sorted(p.name for p in (root / "trajectories" / "learning").iterdir() if p.is_dir())


def _index(path: Path) -> int:
    return int(path.name.split("_")[0])


@dataclass(frozen=True)
class Inputs:
    """One domain at one budget: the trajectory files every learner gets, with their problems."""

    domain: str
    budget: str
    reference: Path
    trajectories: tuple[Path, ...]
    problems: tuple[Path, ...]
    solving: tuple[Path, ...]


def inputs_for(root: Path, domain: str, budget: str, scratch: Path) -> Inputs:
    """The files of ``domain`` at ``budget`` (``one`` writes one-step trajectories into ``scratch``)."""
    trajs = sorted((root / "trajectories" / "learning" / domain).iterdir(), key=_index)
    probs_dir = root / "problems" / "learning" / domain
    probs = [probs_dir / f"{_index(t)}_{domain}_prob.pddl" for t in trajs]
    solving = tuple(sorted((root / "problems" / "solving" / domain).glob("*.pddl"), key=_index))
    # AMLGym's domain reader writes REFERENCE_clean beside the file it reads: each run scores against its own copy
    reference = scratch / f"{domain}.pddl"
    reference.write_bytes((root / "domains" / f"{domain}.pddl").read_bytes())
    probs = [
        p if p.stat().st_size else _typed_objects(t, reference, scratch) for t, p in zip(trajs, probs, strict=True)
    ]
    if budget != "one":
        n = int(budget)
        return Inputs(domain, budget, reference, tuple(trajs[:n]), tuple(probs[:n]), solving)
    seen: set[str] = set()
    out_t: list[Path] = []
    out_p: list[Path] = []
    for traj_path, prob in zip(trajs, probs, strict=True):
        traj = read_trajectory(traj_path)
        for k, label in enumerate(traj.actions):
            if label.name in seen:
                continue
            seen.add(label.name)
            path = scratch / f"{len(out_t)}_{domain}_one_{label.name}"
            path.write_text(_one_step(traj, k), encoding="utf-8")
            out_t.append(path)
            out_p.append(prob)
    return Inputs(domain, budget, reference, tuple(out_t), tuple(out_p), solving)


def _typed_objects(trajectory: Path, reference: Path, scratch: Path) -> Path:
    """A problem typing the trajectory's objects, for AMLGym's empty problem files (visitall 3-9).

    Each object takes the type the signature gives the first argument place it fills (SAM types them the same
    way: from the signature, through the first state).
    """
    signature = read_signature(reference)
    traj = read_trajectory(trajectory)
    types: dict[str, str] = {}
    for label in traj.actions:
        for obj, (_, pddl_type) in zip(label.args, signature.actions[label.name], strict=True):
            types.setdefault(obj, pddl_type)
    for state in traj.states:
        for fact in sorted(state):
            for obj, (_, pddl_type) in zip(fact.nodes, signature.predicates[fact.label], strict=True):
                types.setdefault(obj, pddl_type)
    objects = " ".join(f"{o} - {t}" for o, t in sorted(types.items()))
    path = scratch / f"{trajectory.name}_objects.pddl"
    path.write_text(f"(define (problem typed) (:domain {signature.name}) (:objects {objects}))\n", encoding="utf-8")
    return path


def _one_step(traj: Trajectory, k: int) -> str:
    def state(facts: frozenset[Any]) -> str:
        return "(:state " + " ".join(str(f) for f in sorted(facts)) + ")"

    return (
        f"(:trajectory\n\n{state(traj.states[k])}\n\n(:action {traj.actions[k]})\n\n{state(traj.states[k + 1])}\n\n)\n"
    )


def learn_onedemo(inputs: Inputs, method: MethodName) -> str:
    """onedemo's domain for these inputs (the reference domain as the signature, as SAM gets it)."""
    return format_learned_domain(learn_files(inputs.trajectories, inputs.problems, inputs.reference, method))


def learn_sam(inputs: Inputs, scratch: Path) -> str:
    """SAM's domain, learned exactly as AMLGym's ``amlgym.algorithms.SAM`` adapter learns it.

    The adapter module is not imported: ``amlgym.algorithms`` imports every learner, torch among them.
    """
    from pddl_plus_parser.lisp_parsers import DomainParser, TrajectoryParser
    from sam_learning.learners import SAMLearner

    filled = []
    for i, path in enumerate(inputs.trajectories):
        text = re.sub(r" +", " ", path.read_text(encoding="utf-8"))
        text = text.replace("(:trajectory", "(").replace("(:action ", "(operator: ").replace("(:state ", "(:init ", 1)
        out = scratch / f"{i}_traj_filled"
        out.write_text(text, encoding="utf-8")
        filled.append(out)
    partial = DomainParser(inputs.reference, partial_parsing=True).parse_domain()
    sam = SAMLearner(partial_domain=partial)
    observations = [TrajectoryParser(partial).parse_trajectory(p) for p in filled]
    model, _report = sam.learn_action_model(observations)
    learned: str = model.to_pddl()
    return learned


_EQUALITY = re.compile(r"\(\s*not\s*\(\s*=\s+[^()]*\)\s*\)|\(\s*=\s+[^()]*\)")


def without_equality(text: str) -> str:
    """The model with every ``(= …)`` and ``(not (= …))`` literal left out."""
    return _EQUALITY.sub("", text)


def score(model: Path, inputs: Inputs, timeout: int, solving: bool) -> dict[str, float]:
    """AMLGym's scores of one model."""
    from amlgym.metrics import problem_solving, syntactic_precision, syntactic_recall

    bare = model.with_name(model.name + ".noeq.pddl")
    bare.write_text(without_equality(model.read_text(encoding="utf-8")), encoding="utf-8")
    out: dict[str, float] = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        out["precision"] = float(syntactic_precision(str(model), str(inputs.reference))["mean"])
        out["recall"] = float(syntactic_recall(str(model), str(inputs.reference))["mean"])
        out["precision_noeq"] = float(syntactic_precision(str(bare), str(inputs.reference))["mean"])
        out["recall_noeq"] = float(syntactic_recall(str(bare), str(inputs.reference))["mean"])
        if solving:
            with contextlib.redirect_stderr(io.StringIO()):
                result = problem_solving(
                    str(model),
                    str(inputs.reference),
                    [str(p) for p in inputs.solving],
                    timeout=timeout,
                    show_progress=False,
                )
            out["solving"] = float(result["solving_ratio"])
            out["false_plans"] = float(result["false_plans_ratio"])
            out["timed_out"] = float(result["timed_out"])
            out["syntax_errors"] = float(result["syntax_errors"])
    return out


def run_one(inputs: Inputs, scratch: Path, timeout: int, solving: bool) -> dict[str, dict[str, float]]:
    """Learns with the three learners on the same files and scores each model."""
    learners: dict[str, Callable[[], str]] = {
        "onedemo": lambda: learn_onedemo(inputs, "default"),
        "paper": lambda: learn_onedemo(inputs, "paper"),
        "sam": lambda: learn_sam(inputs, scratch),
    }
    out: dict[str, dict[str, float]] = {}
    for name, learn in learners.items():
        start = time.perf_counter()
        text = learn()
        learn_s = time.perf_counter() - start
        model = scratch / f"{inputs.domain}_{inputs.budget}_{name}.pddl"
        model.write_text(text, encoding="utf-8")
        out[name] = {**score(model, inputs, timeout, solving), "learn_s": learn_s}
    return out


def tables(results: dict[str, dict[str, dict[str, dict[str, float]]]], solving: bool) -> str:
    """One Markdown table per budget and one of the means."""
    cols = ["precision", "recall", "precision_noeq", "recall_noeq"] + (["solving", "false_plans"] * solving)
    heads = {
        "precision": "P",
        "recall": "R",
        "precision_noeq": "P no =",
        "recall_noeq": "R no =",
        "solving": "solved",
        "false_plans": "false plans",
    }
    lines: list[str] = []
    means: dict[str, dict[str, dict[str, float]]] = {}
    for budget, by_domain in results.items():
        title = "one transition per operator" if budget == "one" else f"{budget} trajectory(ies)"
        lines += [f"### N = {title}", ""]
        header = ["domain"] + [f"{heads[c]} {who}" for c in cols for who in LEARNERS]
        lines += ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
        for domain, by_learner in sorted(by_domain.items()):
            cells = [domain] + [f"{by_learner[who].get(c, float('nan')):.2f}" for c in cols for who in LEARNERS]
            lines.append("| " + " | ".join(cells) + " |")
        mean = {who: {c: _mean([d[who][c] for d in by_domain.values()]) for c in cols} for who in LEARNERS}
        means[budget] = mean
        cells = ["**mean**"] + [f"**{mean[who][c]:.3f}**" for c in cols for who in LEARNERS]
        lines += ["| " + " | ".join(cells) + " |", ""]
    lines += ["### Means over the domains", ""]
    header = ["N", "learner"] + [heads[c] for c in cols]
    lines += ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for budget, mean in means.items():
        for who in LEARNERS:
            lines.append("| " + " | ".join([budget, who] + [f"{mean[who][c]:.3f}" for c in cols]) + " |")
    return "\n".join(lines) + "\n"


def _mean(values: Sequence[float]) -> float:
    return sum(values) / len(values) if values else float("nan")


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--domains", help="comma-separated domains (default: every domain with trajectories)")
    parser.add_argument("--budgets", default="one", help="comma-separated N among one, 1, 3, 10 (docs: all four)")
    parser.add_argument("--timeout", type=int, default=5, help="planner seconds per problem")
    parser.add_argument("--no-solving", action="store_true", help="skip problem_solving (syntactic scores only)")
    parser.add_argument("--json", type=Path, help="write every number here")
    parser.add_argument("--keep", type=Path, help="keep the learned models and one-step trajectories in this folder")
    parser.add_argument("--tables-from", nargs="+", type=Path, metavar="JSON", help="print the tables of saved runs")
    args = parser.parse_args(argv)
    if args.tables_from:
        saved: dict[str, dict[str, dict[str, dict[str, float]]]] = {}
        for path in args.tables_from:  # a later file's domain replaces an earlier one's
            for budget, by_domain in json.loads(path.read_text(encoding="utf-8")).items():
                saved.setdefault(budget, {}).update(by_domain)
        ordered = {b: saved[b] for b in (*BUDGETS, *sorted(saved)) if b in saved}
        print(tables(ordered, all("solving" in r for d in saved.values() for x in d.values() for r in x.values())))
        return 0
    logging.disable(logging.WARNING)
    try:
        root = benchmarks_root()
        import sam_learning  # noqa: F401  (SAM, the reference learner)
    except ImportError as err:
        print(f"bench_amlgym: skipped, the bench extra is missing ({err}); see docs/benchmarks.md", file=sys.stderr)
        return 0
    domains = args.domains.split(",") if args.domains else domains_with_trajectories(root)
    budgets = args.budgets.split(",")
    results: dict[str, dict[str, dict[str, dict[str, float]]]] = {b: {} for b in budgets}
    start = time.perf_counter()
    here = Path.cwd()
    with tempfile.TemporaryDirectory(prefix="bench_amlgym_") as tmp_dir:
        tmp = str(args.keep.resolve()) if args.keep else tmp_dir
        Path(tmp).mkdir(parents=True, exist_ok=True)
        os.chdir(tmp)  # problem_solving writes its plan to ./tmp
        try:
            for budget in budgets:
                for domain in domains:
                    scratch = Path(tmp) / f"{domain}_{budget}"
                    scratch.mkdir(exist_ok=True)
                    t0 = time.perf_counter()
                    inputs = inputs_for(root, domain, budget, scratch)
                    results[budget][domain] = run_one(inputs, scratch, args.timeout, not args.no_solving)
                    r = results[budget][domain]
                    summary = " ".join(
                        f"{who}:P={r[who]['precision']:.2f},R={r[who]['recall']:.2f}"
                        + (f",S={r[who]['solving']:.1f},F={r[who]['false_plans']:.1f}" if "solving" in r[who] else "")
                        for who in LEARNERS
                    )
                    print(
                        f"[{time.perf_counter() - start:7.1f}s] N={budget} {domain} ({time.perf_counter() - t0:.1f}s)"
                        f" {summary}",
                        file=sys.stderr,
                        flush=True,
                    )
        finally:
            os.chdir(here)
    print(tables(results, not args.no_solving))
    if args.json:
        args.json.write_text(json.dumps(results, indent=1, sort_keys=True) + "\n", encoding="utf-8")
    print(f"total {time.perf_counter() - start:.0f} s, planner bound {args.timeout:g} s per problem", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
