"""Fast Downward run the way its own driver runs it, on onedemo's PDDL text, for batches of small tasks.

The build of Fast Downward is the one the ``up-fast-downward`` wheel ships; only the way to it differs
from :mod:`onedemo.planning.planners.fast_downward`: the task's PDDL text is written to a temporary
directory, without unified-planning reading the text and writing it back (on the campaign's three-cube
tasks that round trip costs more than the search itself). The two components then run as the driver would
run them: Fast Downward's translator (``fast_downward.translate``, a Python package of the wheel) turns the
PDDL into ``output.sas`` — in this process, which saves two interpreter start-ups per task — and the search
binary reads it with the driver's own ``lama-first`` options, or A* with LM-cut when optimal. The search's
exit code gives the status — 0 solved, 10/11 proven unsolvable, 21/23 out of time, 12 incomplete search —
and the translator's and the search's output are the log.
"""

from __future__ import annotations

import contextlib
import functools
import importlib
import importlib.resources
import importlib.util
import io
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from onedemo.planning.planners.failure import failure_reason
from onedemo.planning.task import PlanningTask, PlanStatus, SearchResult, Step

UNSOLVABLE = (10, 11)
OUT_OF_TIME = (21, 23)
TRANSLATE_INPUT_ERROR = 31


class FastDownwardDriver:
    """Fast Downward from the ``up-fast-downward`` wheel, driven directly."""

    name = "fast-downward-driver"

    def solve(self, task: PlanningTask, timeout_s: float, optimal: bool = False) -> SearchResult:
        """Plans with Fast Downward's translator (in process) and its search binary."""
        start = time.monotonic()
        with tempfile.TemporaryDirectory(prefix="onedemo-fd-") as tmp:
            folder = Path(tmp)
            (folder / "domain.pddl").write_text(task.domain_pddl, encoding="utf-8")
            (folder / "problem.pddl").write_text(task.problem_pddl, encoding="utf-8")
            code, log = _translate(folder)
            if code != 0:
                return SearchResult(
                    PlanStatus.ERROR,
                    (),
                    self.name,
                    failure_reason(f"Fast Downward's translator failed with code {code}", log),
                    log,
                    time.monotonic() - start,
                )
            search = ["--search", "astar(lmcut())"] if optimal else _lama_first()
            cmd = [str(_binary()), *search, "--internal-plan-file", "sas_plan"]
            remaining = timeout_s - (time.monotonic() - start)
            try:
                if remaining <= 0:
                    raise subprocess.TimeoutExpired(cmd, timeout_s)  # the translation used the whole budget
                with (folder / "output.sas").open("rb") as sas:
                    done = subprocess.run(
                        cmd, cwd=folder, stdin=sas, capture_output=True, timeout=remaining, check=False
                    )
            except subprocess.TimeoutExpired as err:
                out = err.stdout.decode(errors="replace") if isinstance(err.stdout, bytes) else ""
                return SearchResult(
                    PlanStatus.TIMEOUT,
                    (),
                    self.name,
                    f"no plan within {timeout_s:g} s",
                    log + out,
                    time.monotonic() - start,
                )
            log += done.stdout.decode(errors="replace") + done.stderr.decode(errors="replace")
            elapsed = time.monotonic() - start
            plan = folder / "sas_plan"
            if done.returncode == 0 and plan.exists():
                steps = tuple(_step(line) for line in plan.read_text().splitlines() if line.startswith("("))
                return SearchResult(PlanStatus.SOLVED, steps, self.name, "", log, elapsed)
        if done.returncode in UNSOLVABLE:
            return SearchResult(
                PlanStatus.UNSOLVABLE_PROVEN, (), self.name, "Fast Downward proved the task unsolvable", log, elapsed
            )
        if done.returncode in OUT_OF_TIME:
            return SearchResult(PlanStatus.TIMEOUT, (), self.name, f"no plan within {timeout_s:g} s", log, elapsed)
        return SearchResult(
            PlanStatus.ERROR, (), self.name, f"Fast Downward's search ended with code {done.returncode}", log, elapsed
        )


def _translate(folder: Path) -> tuple[int, str]:
    """Runs Fast Downward's translator in this process: ``domain.pddl`` + ``problem.pddl`` → ``output.sas``."""
    from fast_downward.translate import main as translator
    from fast_downward.translate import options, pddl_parser

    options.set_options(
        [str(folder / "domain.pddl"), str(folder / "problem.pddl"), "--sas-file", str(folder / "output.sas")]
    )
    out = io.StringIO()
    try:
        with contextlib.redirect_stdout(out):
            translator.main()
    except pddl_parser.ParseError as err:
        return TRANSLATE_INPUT_ERROR, out.getvalue() + str(err)
    except SystemExit as err:  # the translator exits on input it does not support
        if isinstance(err.code, int):
            return err.code, out.getvalue()
        return TRANSLATE_INPUT_ERROR, out.getvalue() + str(err.code)
    return 0, out.getvalue()


@functools.cache
def _binary() -> Path:
    """The search binary the wheel ships."""
    root = importlib.resources.files("up_fast_downward").joinpath("downward/builds/release/bin/downward")
    return Path(str(root))


@functools.cache
def _lama_first() -> list[str]:
    """The search options of the driver's ``lama-first`` alias, read from the driver package the wheel ships."""
    folder = Path(str(importlib.resources.files("up_fast_downward").joinpath("downward/driver")))
    name = "onedemo_fd_driver"
    if name not in sys.modules:
        spec = importlib.util.spec_from_file_location(
            name, folder / "__init__.py", submodule_search_locations=[str(folder)]
        )
        if spec is None or spec.loader is None:  # pragma: no cover - the wheel always ships its driver
            raise RuntimeError(f"cannot read Fast Downward's driver from {folder}")
        package = importlib.util.module_from_spec(spec)
        sys.modules[name] = package
        spec.loader.exec_module(package)
    aliases = importlib.import_module(f"{name}.aliases")
    return list(aliases.ALIASES["lama-first"])


def _step(line: str) -> Step:
    name, *args = line.strip().strip("()").split()
    return Step(name, tuple(args))
