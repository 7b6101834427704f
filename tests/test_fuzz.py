"""Fuzzing the command line with inputs mutated from valid ones (Hypothesis, derandomised: the same run in CI).

Each input kind (demonstration log, scene, skill record, ``markers.yaml``, ``camera.yaml``, ``topics.yaml``,
predicates file, events file, ``plan.json``, ``init.json`` and the DRL program) starts from a valid file and
is mutated: bytes flipped, inserted or deleted; lines deleted, duplicated or swapped; a JSON or YAML value
replaced by one of another type, a huge or non-finite number, deep nesting or odd unicode. The real command
that reads that kind runs in process (:func:`test_hostile_inputs.run_cli`, under a time limit). The property:
exit 0 or 1 (a result), or exit 2 with exactly one line on stderr starting ``error: ``; never a traceback,
never a hang; and a library given to a command that failed is unchanged. The whole module stays within
about 60 s; :data:`EXAMPLES` sets each kind's share. ``ONEDEMO_FUZZ_SCALE=10`` runs ten times as many
examples, ``ONEDEMO_FUZZ_DUMP=DIR`` keeps every input that crashed, by kind and error.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from hypothesis.configuration import set_hypothesis_home_dir

from test_hostile_inputs import Workspace, run_cli, tree_digest
from test_hostile_inputs import workspace as workspace  # the session fixture

set_hypothesis_home_dir(tempfile.mkdtemp(prefix="onedemo_hypothesis_"))  # its caches, out of the working tree

EXAMPLES = {
    "log": 60,
    "scene": 50,
    "skill": 250,
    "markers": 160,
    "camera": 160,
    "topics": 160,
    "predicates": 50,
    "events": 120,
    "plan": 50,
    "init": 40,
    "program": 40,
}
"""Examples per kind: the slow commands (learn, plan, simulate) get few, the fast ones more."""


JSON_KINDS = ("scene", "skill", "plan", "init")
JSONL_KINDS = ("log", "events")
YAML_KINDS = ("markers", "camera", "topics", "predicates")

ODD_TEXT = st.text(st.characters(blacklist_categories=["Cs"]), max_size=12)
HOSTILE_VALUES: list[Any] = [
    10**400,
    -(10**400),
    2**63,
    1e308,
    -0.0,
    -1,
    0,
    float("nan"),
    float("inf"),
    "",
    "x" * 300,
    "\u202edlrow\u0000",
    "ünïcødé ✓ 名前",
    "\n",
    None,
    True,
    "false",
    [],
    {},
    [1, 2, 3],
    {"a": 1},
    [
        [
            [
                [
                    [
                        [
                            [
                                [
                                    [
                                        [
                                            [
                                                [
                                                    [
                                                        [
                                                            [
                                                                [
                                                                    [
                                                                        [
                                                                            [
                                                                                [
                                                                                    [
                                                                                        [
                                                                                            [
                                                                                                [
                                                                                                    [
                                                                                                        [
                                                                                                            [
                                                                                                                [
                                                                                                                    [
                                                                                                                        [
                                                                                                                            [
                                                                                                                                [
                                                                                                                                    [
                                                                                                                                        [
                                                                                                                                            [
                                                                                                                                                [
                                                                                                                                                    [
                                                                                                                                                        [
                                                                                                                                                            [
                                                                                                                                                                [
                                                                                                                                                                    [
                                                                                                                                                                        [
                                                                                                                                                                            [
                                                                                                                                                                                [
                                                                                                                                                                                    [
                                                                                                                                                                                        [
                                                                                                                                                                                            [
                                                                                                                                                                                                [
                                                                                                                                                                                                    [
                                                                                                                                                                                                        [
                                                                                                                                                                                                            [
                                                                                                                                                                                                                [
                                                                                                                                                                                                                    [
                                                                                                                                                                                                                        [
                                                                                                                                                                                                                            [
                                                                                                                                                                                                                                [
                                                                                                                                                                                                                                    [
                                                                                                                                                                                                                                        [
                                                                                                                                                                                                                                            [
                                                                                                                                                                                                                                                [
                                                                                                                                                                                                                                                    [
                                                                                                                                                                                                                                                        [
                                                                                                                                                                                                                                                            [
                                                                                                                                                                                                                                                                []
                                                                                                                                                                                                                                                            ]
                                                                                                                                                                                                                                                        ]
                                                                                                                                                                                                                                                    ]
                                                                                                                                                                                                                                                ]
                                                                                                                                                                                                                                            ]
                                                                                                                                                                                                                                        ]
                                                                                                                                                                                                                                    ]
                                                                                                                                                                                                                                ]
                                                                                                                                                                                                                            ]
                                                                                                                                                                                                                        ]
                                                                                                                                                                                                                    ]
                                                                                                                                                                                                                ]
                                                                                                                                                                                                            ]
                                                                                                                                                                                                        ]
                                                                                                                                                                                                    ]
                                                                                                                                                                                                ]
                                                                                                                                                                                            ]
                                                                                                                                                                                        ]
                                                                                                                                                                                    ]
                                                                                                                                                                                ]
                                                                                                                                                                            ]
                                                                                                                                                                        ]
                                                                                                                                                                    ]
                                                                                                                                                                ]
                                                                                                                                                            ]
                                                                                                                                                        ]
                                                                                                                                                    ]
                                                                                                                                                ]
                                                                                                                                            ]
                                                                                                                                        ]
                                                                                                                                    ]
                                                                                                                                ]
                                                                                                                            ]
                                                                                                                        ]
                                                                                                                    ]
                                                                                                                ]
                                                                                                            ]
                                                                                                        ]
                                                                                                    ]
                                                                                                ]
                                                                                            ]
                                                                                        ]
                                                                                    ]
                                                                                ]
                                                                            ]
                                                                        ]
                                                                    ]
                                                                ]
                                                            ]
                                                        ]
                                                    ]
                                                ]
                                            ]
                                        ]
                                    ]
                                ]
                            ]
                        ]
                    ]
                ]
            ]
        ]
    ],
]
# a value nested deeper than onedemo.jsonfile.MAX_DEPTH
DEEP: list[Any] = []
for _ in range(150):
    DEEP = [DEEP]
HOSTILE_VALUES.append(DEEP)


def _paths(value: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """Every path to a value inside ``value`` (itself included), for picking one to replace."""
    out = [prefix]
    if isinstance(value, dict):
        for key, item in value.items():
            out += _paths(item, (*prefix, key))
    elif isinstance(value, list):
        for i, item in enumerate(value):
            out += _paths(item, (*prefix, i))
    return out


def _replaced(value: Any, path: tuple[Any, ...], new: Any) -> Any:
    if not path:
        return new
    head, rest = path[0], path[1:]
    if isinstance(value, dict):
        return {k: (_replaced(v, rest, new) if k == head else v) for k, v in value.items()}
    return [(_replaced(v, rest, new) if i == head else v) for i, v in enumerate(value)]


def _dump_json(value: Any, one_line: bool) -> str:
    try:
        return json.dumps(value, indent=None if one_line else 2, ensure_ascii=False)
    except (ValueError, RecursionError):
        return json.dumps(value, ensure_ascii=True, check_circular=False)


@st.composite
def json_value_swap(draw: st.DrawFn, text: str, one_line: bool) -> str:
    """One value of a JSON document replaced by a hostile one (or one key duplicated)."""
    value = json.loads(text)
    path = draw(st.sampled_from(_paths(value)))
    choice = draw(st.one_of(st.sampled_from(HOSTILE_VALUES), ODD_TEXT, st.integers(), st.floats()))
    out = _dump_json(_replaced(value, path, choice), one_line)
    if draw(st.booleans()) and out.startswith("{") and len(out) > 2:
        first = out.index(",") if "," in out else -1
        if first > 0:  # the first member given twice
            out = "{" + out[1:first] + ", " + out[1:first] + out[first:]
    return out


@st.composite
def yaml_value_swap(draw: st.DrawFn, text: str) -> str:
    """One value of a YAML document replaced by a hostile one, written back as YAML (flow or block)."""
    value = yaml.safe_load(text)
    path = draw(st.sampled_from(_paths(value)))
    choice = draw(st.one_of(st.sampled_from(HOSTILE_VALUES), ODD_TEXT, st.integers(), st.floats()))
    flow = draw(st.booleans())
    try:
        return yaml.safe_dump(_replaced(value, path, choice), default_flow_style=flow, allow_unicode=True)
    except (yaml.YAMLError, RecursionError):
        return text


@st.composite
def yaml_text_swap(draw: st.DrawFn, text: str) -> str:
    """A number, key or scalar of the YAML text replaced by a hostile token (aliases, tags, dates, deep)."""
    tokens = ["*a", "&a [1, *a]", "!!binary aGk=", "!!set {a, b}", "2001-13-45", "1.0e+400", ".nan", "9" * 400]
    tokens += ["{" * 200 + "}" * 200, "'", '"', "\t", "? [a]\n: b", "~", "yes", "0x" + "f" * 90, "1:2:3:4:5"]
    words = text.split(" ")
    i = draw(st.integers(0, len(words) - 1))
    words[i] = draw(st.sampled_from(tokens))
    return " ".join(words)


@st.composite
def line_edit(draw: st.DrawFn, text: str) -> str:
    """A line deleted, duplicated or swapped with another."""
    lines = text.splitlines()
    if not lines:
        return text
    i = draw(st.integers(0, len(lines) - 1))
    j = draw(st.integers(0, len(lines) - 1))
    op = draw(st.sampled_from(["delete", "duplicate", "swap"]))
    if op == "delete":
        del lines[i]
    elif op == "duplicate":
        lines.insert(j, lines[i])
    else:
        lines[i], lines[j] = lines[j], lines[i]
    return "\n".join(lines) + "\n"


@st.composite
def byte_edit(draw: st.DrawFn, text: str) -> bytes:
    """A few bytes flipped, inserted or deleted."""
    data = bytearray(text.encode("utf-8"))
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(0, max(0, len(data) - 1)))
        op = draw(st.sampled_from(["flip", "insert", "delete"]))
        byte = draw(st.integers(0, 255))
        if op == "flip" and data:
            data[i] ^= byte or 1
        elif op == "insert":
            data.insert(i, byte)
        elif data:
            del data[i]
    return bytes(data)


@st.composite
def jsonl_line_swap(draw: st.DrawFn, text: str) -> str:
    """One line of a JSON Lines file with one value replaced."""
    lines = text.splitlines()
    i = draw(st.integers(0, len(lines) - 1))
    lines[i] = draw(json_value_swap(lines[i], one_line=True))
    return "\n".join(lines) + "\n"


def mutations(kind: str, text: str) -> st.SearchStrategy[str | bytes]:
    """Every mutation that fits a kind of input."""
    common: list[st.SearchStrategy[str | bytes]] = [byte_edit(text), line_edit(text)]
    if kind in JSON_KINDS:
        common += [json_value_swap(text, one_line=False)] * 3
    elif kind in JSONL_KINDS:
        common += [jsonl_line_swap(text)] * 3
    elif kind in YAML_KINDS:
        common += [yaml_value_swap(text), yaml_value_swap(text), yaml_text_swap(text)]
    return st.one_of(common)


def check_one(workspace: Workspace, kind: str, data: str | bytes) -> None:
    """Runs the command that reads ``kind`` on ``data`` and checks the property."""
    with tempfile.TemporaryDirectory(prefix=f"fuzz_{kind}_") as folder:
        work = Path(folder)
        path = work / {"log": "in.jsonl", "events": "events.jsonl", "program": "program.drl"}.get(kind, f"in.{kind}")
        path.write_bytes(data if isinstance(data, bytes) else data.encode("utf-8", "surrogatepass"))
        library = work / "lib"
        if kind == "log":
            shutil.copytree(workspace.library, library)  # learn into a library that holds skills already
        argv = workspace.command(kind, path, work)
        before = tree_digest(library) if library.is_dir() else ""
        outcome = run_cli(argv, timeout_s=30)
        event(f"exit {outcome.code}" + (f" {outcome.crash[:60]}" if outcome.crash else ""))
        if outcome.crash and os.environ.get("ONEDEMO_FUZZ_DUMP"):  # keep the input that crashed, to report it
            dump = Path(os.environ["ONEDEMO_FUZZ_DUMP"]) / kind / outcome.crash.replace("/", "|")[:80]
            dump.mkdir(parents=True, exist_ok=True)
            (dump / f"{len(list(dump.iterdir()))}.bin").write_bytes(path.read_bytes())
        outcome.check()
        if outcome.code == 2 and before:
            assert tree_digest(library) == before, f"{' '.join(argv)} failed but changed the library"


def _fuzz(workspace: Workspace, kind: str) -> Callable[[], None]:
    valid = workspace.valid_text(kind)

    @settings(
        max_examples=EXAMPLES[kind] * int(os.environ.get("ONEDEMO_FUZZ_SCALE", "1")),
        deadline=None,
        derandomize=True,
        database=None,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    )
    @given(data=mutations(kind, valid))
    def run(data: str | bytes) -> None:
        check_one(workspace, kind, data)

    return run


@pytest.mark.parametrize("kind", list(EXAMPLES))
def test_mutated_inputs_give_a_result_or_one_error_line(workspace: Workspace, kind: str) -> None:
    _fuzz(workspace, kind)()
