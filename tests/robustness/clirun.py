"""Shared by the robustness tests: the CLI run in-process with its wall time and peak allocation, the
one-line-error check, and a built-in configuration written with text edits."""

from __future__ import annotations

import time
import tracemalloc
from dataclasses import dataclass

from typer.testing import CliRunner

from geardiag.cli import app
from geardiag.io.config import load_case, write_case

REFUSAL_S = 5.0
"""A refusal must come within this many seconds of wall time."""
REFUSAL_PEAK_BYTES = 200 * 2**20
"""... and allocate at most this much (Python and numpy allocations, tracemalloc's peak)."""


@dataclass
class Run:
    exit_code: int
    stdout: str
    stderr: str
    seconds: float
    peak_bytes: int


def cli(*args: str, trace_memory: bool = False) -> Run:
    """Run ``geardiag ARGS`` in this process; its exit code, outputs, wall time and (``trace_memory``, slower)
    peak allocation."""
    if trace_memory:
        tracemalloc.start()
    start = time.perf_counter()
    try:
        result = CliRunner().invoke(app, [str(a) for a in args])
        seconds = time.perf_counter() - start
        peak = tracemalloc.get_traced_memory()[1] if trace_memory else 0
    finally:
        if trace_memory:
            tracemalloc.stop()
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        raise result.exception
    return Run(result.exit_code, result.stdout, result.stderr, seconds, peak)


def assert_refused(run: Run, *fragments: str, seconds: float = REFUSAL_S) -> str:
    """Exit 2, exactly one stderr line and it starts with ``error:``, no traceback, in time; the line returned."""
    lines = [line for line in run.stderr.splitlines() if line.strip()]
    assert run.exit_code == 2, (run.exit_code, run.stdout, run.stderr)
    assert len(lines) == 1 and lines[0].startswith("error:"), run.stderr
    assert "Traceback" not in run.stdout + run.stderr
    assert run.seconds < seconds, f"refused after {run.seconds:.1f} s"
    for fragment in fragments:
        assert fragment in lines[0], (fragment, lines[0])
    return lines[0]


def config(tmp_path, edit=(), name="kumar-roy-2022", file="case.toml"):
    """A built-in configuration written to ``tmp_path / file`` with each (old, new) text edit applied once."""
    path = tmp_path / file
    write_case(load_case(name), path)
    text = path.read_text()
    for old, new in edit:
        assert old in text, old
        text = text.replace(old, new, 1)
    path.write_text(text)
    return path
