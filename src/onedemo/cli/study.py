"""``onedemo study --out DIR [--volunteers N] [--seed S | --seeds A-B] [--jobs J | --scheduler ADDR] [--quick] …``.

Runs the campaign, :func:`onedemo.app.campaign.run_campaign`, with one progress bar per stage, prints the
Table 4 analogue and the ablations, and writes ``DIR/report.json``, ``DIR/report.md``, ``DIR/volunteers.png``,
``DIR/ablations.png`` and the volunteers' logs under ``DIR/logs``. ``--quick`` runs 3 volunteers and three of
the variants. ``--start-method`` chooses how the ``--jobs`` worker processes start (``fork`` or ``spawn``);
``--scheduler tcp://HOST:PORT`` runs the jobs on a Dask cluster instead, ``--scheduler local:N`` on N Dask
worker processes here (docs/cluster.md); the report is the same either way. ``--faults`` runs every valid plan
of the default method once more per fault kind, with one seeded fault each, monitored and recovering
(``report.json`` ``faults``, a table in ``report.md``). ``--seeds A-B`` runs one campaign per seed, together
(:func:`onedemo.app.campaign.sweep.run_sweep`): each seed's report in ``DIR/seeds/<seed>/``, and in ``DIR`` the
means with 95 % t intervals (``report.json``, ``report.md``, ``seeds.png``). Progress, the workers, the retries
and timings go to stderr, and what ran the jobs and how long each stage took to ``DIR/run.json`` (not part of
the report); ``--json`` prints ``report.json`` on stdout.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable, Mapping
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TaskID, TextColumn, TimeElapsedColumn
from rich.table import Table

from onedemo.app.campaign.pool import START_METHODS, EngineOptions
from onedemo.cli.output import Output, add_output_arguments
from onedemo.errors import InputError
from onedemo.jsonfile import dumps, write_atomic
from onedemo.planning.planners import PLANNERS
from onedemo.study.results import QUICK_VARIANTS, STUDY_PLANNER, STUDY_PLANNING, VARIANTS

if TYPE_CHECKING:
    from onedemo.app.campaign import CampaignOptions
    from onedemo.app.campaign.pool import Engine
    from onedemo.app.campaign.sweep import SweepResult
    from onedemo.study.report_data import Report
    from onedemo.study.results import CampaignResult
    from onedemo.study.sweep import Interval, SweepReport


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Declares the arguments of ``study``."""
    parser.add_argument("--out", type=Path, required=True, metavar="DIR", help="report folder")
    parser.add_argument("--volunteers", type=int, default=None, metavar="N", help="number of volunteers (8)")
    parser.add_argument("--seed", type=int, default=None, metavar="S", help="seed of the whole campaign (0)")
    parser.add_argument(
        "--seeds",
        default=None,
        metavar="A-B",
        help="one campaign per seed from A to B, run together; means and 95 %% t intervals across them",
    )
    parser.add_argument("--jobs", type=int, default=None, metavar="J", help="worker processes (2)")
    parser.add_argument(
        "--start-method",
        choices=START_METHODS,
        default=None,
        help="how worker processes start: fork (copies of this process, the default) or spawn (fresh "
        "interpreters); the report is the same",
    )
    parser.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDR",
        help="run the jobs on a Dask cluster: tcp://HOST:PORT of a running scheduler, or local:N for N worker "
        "processes here (needs onedemo[cluster]); the report is the same",
    )
    parser.add_argument("--quick", action="store_true", help="3 volunteers, variants " + ", ".join(QUICK_VARIANTS))
    parser.add_argument("--planner", choices=sorted(PLANNERS), default=STUDY_PLANNER, help=f"planner ({STUDY_PLANNER})")
    parser.add_argument(
        "--satisficing", action="store_true", help="lama-first plans instead of optimal ones (A* with LM-cut)"
    )
    parser.add_argument(
        "--variants", default=None, metavar="A,B", help="variants to run: " + ", ".join(v.name for v in VARIANTS)
    )
    parser.add_argument(
        "--faults",
        action="store_true",
        help="run every valid plan of the default method once more per fault kind (slip, nudge, move, topple), "
        "one seeded fault each, monitored and recovering",
    )
    parser.add_argument("--sizes", action="store_true", help="add the size variant: the tasks with 3, 5 and 7 cm parts")
    add_output_arguments(parser)


def run(args: argparse.Namespace) -> int:
    """Runs the campaign (or the seed sweep) and prints the report."""
    from onedemo.app.campaign import CampaignOptions, open_engine
    from onedemo.app.campaign.cluster import ClusterError
    from onedemo.app.campaign.pool import JobError
    from onedemo.app.campaign.sweep import SweepResult, check_seeds

    n = args.volunteers or (3 if args.quick else 8)
    if n < 2:
        raise InputError("--volunteers", 0, f"expected at least 2 volunteers, found {n}")
    variants = _variants(args)
    seeds = None if args.seeds is None else check_seeds(args.seeds)
    _check_exclusive(args)
    output = Output.of(args)
    console = Console(highlight=False, width=None if sys.stdout.isatty() else 132)
    chatter = Console(highlight=False, file=sys.stderr, quiet=output.quiet)
    started = time.perf_counter()
    display = _Display(chatter)
    planning = replace(STUDY_PLANNING, planner=args.planner, optimal=not args.satisficing)
    try:
        with open_engine(_engine_options(args), display.status) as engine:
            mode = "satisficing, lama-first" if args.satisficing else "optimal, A* with LM-cut"
            chatter.print(f"planner: {args.planner} ({mode}); `onedemo plan` defaults to fast-downward, satisficing")
            chatter.print(f"jobs on {engine.name}: {engine.workers} workers connected")
            if engine.dashboard:
                chatter.print(f"dashboard: {engine.dashboard}")
            display.where = f"{engine.workers} workers"
            with display.progress:
                done = _campaigns(args, engine, CampaignOptions(n, variants, planning), seeds, display)
    except (JobError, ClusterError) as err:  # the campaign failed: not bad input
        print(f"error: {err}", file=sys.stderr)
        return 1
    if isinstance(done, SweepResult):
        return _sweep(done, args, output, console, chatter, started)
    return _single(done, args, output, console, chatter, started)


def _campaigns(
    args: argparse.Namespace,
    engine: Engine,
    options: CampaignOptions,
    seeds: tuple[int, ...] | None,
    display: _Display,
) -> CampaignResult | SweepResult:
    """The campaign of ``--seed``, or the sweep of ``--seeds``, on ``engine``."""
    from onedemo.app.campaign import run_campaign  # MuJoCo is imported only when the study runs
    from onedemo.app.campaign.sweep import run_sweep
    from onedemo.sim.faults import FAULT_KINDS

    options = replace(options, faults=FAULT_KINDS if args.faults else ())
    if seeds is None:
        return run_campaign(args.seed or 0, args.out / "logs", options, engine, display.stage)
    return run_sweep(seeds, lambda seed: args.out / "seeds" / str(seed) / "logs", options, engine, display.stage)


def _engine_options(args: argparse.Namespace) -> EngineOptions:
    """What ``--jobs``, ``--start-method`` and ``--scheduler`` ask to run the jobs on (2 processes by default)."""
    return EngineOptions(2 if args.jobs is None else args.jobs, args.start_method or "fork", args.scheduler)


def _variants(args: argparse.Namespace) -> tuple[str, ...] | None:
    """The variants asked for (``--quick``'s, ``--variants``, or all: ``None``)."""
    variants: tuple[str, ...] | None = QUICK_VARIANTS if args.quick else None
    if args.variants:
        variants = tuple(v.strip() for v in args.variants.split(",") if v.strip())
        unknown = sorted(set(variants) - {v.name for v in VARIANTS})
        if unknown:
            raise InputError("--variants", 0, f"expected variants among {[v.name for v in VARIANTS]}, found {unknown}")
    return variants


def _check_exclusive(args: argparse.Namespace) -> None:
    """``--seed`` or ``--seeds``; ``--jobs`` and ``--start-method`` only without ``--scheduler``."""
    if args.seeds is not None and args.seed is not None:
        raise InputError("--seeds", 0, "expected --seed S or --seeds A-B, found both")
    if args.scheduler is not None:
        for flag, value in (("--jobs", args.jobs), ("--start-method", args.start_method)):
            if value is not None:
                raise InputError(
                    flag,
                    0,
                    f"expected {flag} only without --scheduler (the cluster's workers run the jobs; local:N starts N "
                    "of them), found both",
                )


class _Display:
    """One progress bar per stage (of every seed at once), with the workers and the retries beside it."""

    def __init__(self, chatter: Console) -> None:
        self.progress = Progress(
            TextColumn("{task.description:<22}"),
            BarColumn(),
            MofNCompleteColumn(),
            TimeElapsedColumn(),
            TextColumn("{task.fields[where]}"),
            console=chatter,
            transient=False,
        )
        self.where = ""
        self.tasks: dict[str, TaskID] = {}

    def stage(self, name: str, total: int) -> Callable[[], None]:
        if name in self.tasks:
            task = self.tasks[name]
            self.progress.update(task, total=(self.progress.tasks[task].total or 0) + total)
        else:
            task = self.progress.add_task(name, total=total, where=self.where)
            self.tasks[name] = task
        return lambda: self.progress.advance(task)

    def status(self, stage: str, workers: int, retried: int) -> None:
        if stage in self.tasks:
            retries = "" if not retried else f", {retried} retried"
            self.progress.update(self.tasks[stage], where=f"{workers} workers{retries}")


def _retries(chatter: Console, engine: str, retried: Mapping[str, int]) -> None:
    """The summary line of the retries (only on a cluster: the pool never retries)."""
    if engine.startswith(("local:", "tcp://", "tls://", "ws://", "wss://")):
        total = sum(retried.values())
        where = "" if not total else " (" + ", ".join(f"{stage} {k}" for stage, k in retried.items()) + ")"
        chatter.print(f"jobs retried after a worker died or failed: {total}{where}")


def _single(
    result: CampaignResult, args: argparse.Namespace, output: Output, console: Console, chatter: Console, started: float
) -> int:
    from onedemo.study.report import write_report

    report = write_report(result, args.out)
    if args.sizes:  # skills taught on 5 cm cubes, tasks with 3, 5 and 7 cm ones: a section of report.md
        from onedemo.app.sizes import write_sizes

        report["sizes"] = write_sizes(args.out, min(args.volunteers or (3 if args.quick else 8), 4), args.seed)
    write_atomic(
        args.out / "run.json",
        dumps({"engine": result.engine, "retried": dict(result.retried), "seconds": dict(result.seconds)}),
    )
    output.document(report)
    if not output.json:
        print_report(console, report)
    if result.faults:
        walls = [o.replan_wall_s for o in result.faults if o.recoveries]
        if walls:
            chatter.print(
                f"replanning after a fault (ground, plan, regenerate): mean {sum(walls) / len(walls):.2f} s, "
                f"max {max(walls):.2f} s of wall time over {len(walls)} runs"
            )
    stages = ", ".join(f"{name} {seconds:.0f} s" for name, seconds in result.seconds.items())
    chatter.print(f"stages: {stages}")
    _retries(chatter, result.engine, result.retried)
    chatter.print(f"study done in {time.perf_counter() - started:.0f} s; report in {args.out / 'report.md'}")
    return 0


def _sweep(
    sweep: SweepResult, args: argparse.Namespace, output: Output, console: Console, chatter: Console, started: float
) -> int:
    from onedemo.study.report import write_report
    from onedemo.study.sweep import write_sweep_report

    reports = {seed: write_report(result, args.out / "seeds" / str(seed)) for seed, result in sweep.results.items()}
    report = write_sweep_report(reports, args.out)
    seconds = {str(seed): dict(result.seconds) for seed, result in sweep.results.items()}
    write_atomic(
        args.out / "run.json", dumps({"engine": sweep.engine, "retried": dict(sweep.retried), "seconds": seconds})
    )
    output.document(report)
    if not output.json:
        print_sweep(console, report)
    _retries(chatter, sweep.engine, sweep.retried)
    chatter.print(
        f"{len(reports)} seeds done in {time.perf_counter() - started:.0f} s; report in {args.out / 'report.md'}, "
        f"each seed's in {args.out / 'seeds'}"
    )
    return 0


def print_sweep(console: Console, report: SweepReport) -> None:
    """Every variant's means and intervals across the seeds."""
    from onedemo.study.report_data import MEASURES, variant_order

    seeds = report["seeds"]
    table = Table(title=f"{len(seeds)} seeds ({seeds[0]}–{seeds[-1]}): mean [95 % t interval]")
    table.add_column("variant")
    for column in ("planned", "valid", "open loop", "closed loop"):
        table.add_column(column, justify="right")
    for name in variant_order(report["variants"]):
        v = report["variants"][name]
        cells = [_interval(v[m]) for m in MEASURES]
        table.add_row(name, *cells)
    console.print(table)


def _interval(stat: Interval | None) -> str:
    from onedemo.study.markdown import percent

    return "n/a" if stat is None else f"{percent(stat['mean'])} [{percent(stat['low'])}, {percent(stat['high'])}]"


def print_report(console: Console, report: Report) -> None:
    """The Table 4 analogue and the ablations in the terminal."""
    from onedemo.study.markdown import percent
    from onedemo.study.report_data import ablation_names

    o = report["overall"]
    table = Table(title=f"Table 4 analogue ({o['problems']} problems, method: {o['method']})")
    for column in (
        "volunteer",
        "style",
        "skills",
        "pick",
        "place",
        "stack",
        "unstack",
        "move",
        "time",
        "ceiling",
        "planned",
        "valid",
        "open loop",
        "closed loop",
    ):
        table.add_column(column, justify="right" if column not in ("style",) else "left")
    for d in report["domains"]:
        k = d["kinds"]
        table.add_row(
            f"#{d['volunteer']}",
            d["style"],
            str(d["skills"]),
            str(k["pick"]),
            str(k["place"]),
            str(k["stack"]),
            str(k["unstack"]),
            str(k["move"]),
            d["demonstration_time"],
            f"{d['ceiling']:.0%}",
            f"{d['planning_success']:.0%}",
            f"{d['plan_valid']:.0%}",
            f"{d['execution_success']:.0%}",
            percent(d["execution_success_closed_loop"], 0),
        )
    console.print(table)
    console.print(
        f"overall: planned {o['planning_success']:.1%} (paper 93.5 %; ceiling {o['ceiling']:.1%}, best case on any "
        f"arrangements {o['best_case']:.1%}), valid {o['plan_valid']:.1%}, executed {o['execution_success']:.1%} "
        f"open loop, {percent(o['execution_success_closed_loop'])} closed loop"
    )
    for d in report["domains"]:
        for m in d["missing"]:
            console.print(f"  #{d['volunteer']} misses: {m}")
    ablations = Table(title="ablations on the same problems")
    for column in ("variant", "planned", "valid", "open loop", "closed loop"):
        ablations.add_column(column, justify="left" if column == "variant" else "right")
    for name in ablation_names(report):
        a = report["ablations"][name]
        ablations.add_row(
            name,
            f"{a['planning_success']:.1%}",
            f"{a['plan_valid']:.1%}",
            f"{a['execution_success']:.1%}",
            percent(a["execution_success_closed_loop"]),
        )
    console.print(ablations)
    h = report["hysteresis"]["spurious_flips"]
    console.print(f"spurious triplet flips: {h['with_hysteresis']} with hysteresis, {h['without_hysteresis']} without")
    if "faults" in report:
        faults = Table(
            title=f"one seeded fault per run ({report['faults']['programs']} valid programs, default method)"
        )
        for column in ("fault", "runs", "fired", "reached", "false successes", "no plan", "extra steps", "time"):
            faults.add_column(column, justify="left" if column == "fault" else "right")
        for kind, fk in report["faults"]["kinds"].items():
            extra = "n/a" if fk["extra_steps_mean"] is None else f"{fk['extra_steps_mean']:.2f}"
            time_s = "n/a" if fk["recovery_sim_s_mean"] is None else f"{fk['recovery_sim_s_mean']:.1f} s"
            faults.add_row(
                kind,
                str(fk["runs"]),
                str(fk["injected"]),
                f"{fk['reached']} ({percent(fk['goal_rate'])})",
                str(fk["false_successes"]),
                str(fk["no_plan"]),
                extra,
                time_s,
            )
        console.print(faults)
