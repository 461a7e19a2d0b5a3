"""The case cache (``OUT/cases``, also the diagnosis grid cache): only a verifiably right file is reused.

A truncated, empty or foreign file (another case's result under this case's name) is moved to
``cases/rejected/`` with one warning line and the case is computed again; temporaries and locks
of a killed run are removed; two runs into one folder compute each case once. The task is a
fast stand-in for the simulation (the cache does not depend on what a task computes).
"""

from __future__ import annotations

import dataclasses
import os
import subprocess
import sys
import threading
import time
import warnings

import pytest
import xarray as xr

from geardiag import sweep
from geardiag.diagnose.grid import run_grid
from geardiag.io import cache, store
from geardiag.io.cache import CacheWarning
from geardiag.io.config import load_case

CALLS: list[str] = []
_calls_lock = threading.Lock()


def _fast(case, options):
    """A cheap task: a dataset that says which case it is; every call is counted."""
    time.sleep(options.get("sleep", 0.0))
    with _calls_lock:
        CALLS.append(options["key"])
    return xr.Dataset({"severity": ((), case.severity("sun", "crack"))})


@pytest.fixture(autouse=True)
def fast_task(monkeypatch):
    monkeypatch.setitem(sweep.TASKS, "fast", _fast)
    monkeypatch.setitem(sweep.TASKS, "simulate", _fast)  # the grid cache's task
    CALLS.clear()
    yield


def _client():
    from distributed import Client, LocalCluster

    cluster = LocalCluster(n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None,
                           scheduler_kwargs={"dashboard_address": "127.0.0.1:0"})
    return cluster, Client(cluster)


@pytest.fixture(scope="module")
def client():
    cluster, c = _client()
    with cluster, c:
        yield c


@pytest.fixture(scope="module")
def cases():
    base = load_case("kumar-roy-2022")
    return [base.with_fault("sun", "crack", level) for level in (0.1, 0.2, 0.3)]


def run(cases, out, client, **options):
    return sweep.run_cases(cases, out, "fast", options, client=client)


def test_rerun_reuses_valid_files(tmp_path, cases, client):
    first = run(cases, tmp_path, client)
    assert first.succeeded == 3 and len(CALLS) == 3
    with warnings.catch_warnings():
        warnings.simplefilter("error", CacheWarning)
        second = run(cases, tmp_path, client)
    assert second.skipped == 3 and second.succeeded == 0 and len(CALLS) == 3


def _damage(path, how, other=None):
    if how == "truncated":
        data = path.read_bytes()
        path.write_bytes(data[: len(data) // 2])
    elif how == "zero-byte":
        path.write_bytes(b"")
    elif how == "garbage":
        path.write_bytes(b"\0" * 4096)
    elif how == "other case":
        path.write_bytes(other.read_bytes())
    elif how == "old version":
        ds = store.read(path)
        ds.attrs["geardiag_version"] = "0.0.1"
        store.write(ds, path)
    elif how == "other task":
        ds = store.read(path)
        ds.attrs["task"] = "modes"
        store.write(ds, path)


@pytest.mark.parametrize("how", ["truncated", "zero-byte", "garbage", "other case", "old version", "other task"])
def test_bad_cached_file_is_moved_aside_and_recomputed(tmp_path, cases, client, how):
    first = run(cases, tmp_path, client)
    victim, other = first.files[0], first.files[2]
    _damage(victim, how, other)
    with pytest.warns(CacheWarning) as caught:
        again = run(cases, tmp_path, client)
    assert len(caught) == 1
    message = str(caught[0].message)
    assert str(victim) in message and "\n" not in message and "computed again" in message
    assert again.succeeded == 1 and again.skipped == 2 and again.failed == 0
    assert CALLS.count(first.files[0].stem) == 2
    assert float(store.read(victim).severity) == pytest.approx(0.1), "the case's own result, recomputed"
    assert [p.name for p in (tmp_path / "cases" / "rejected").iterdir()] == [f"{victim.name}.bad-1"]


def test_foreign_file_names_the_key_it_has(tmp_path, cases, client):
    first = run(cases, tmp_path, client)
    first.files[0].write_bytes(first.files[2].read_bytes())  # crack 0.3's result under crack 0.1's name
    with pytest.warns(CacheWarning, match=f"case_key is '{first.files[2].stem}'"):
        run(cases, tmp_path, client)


def _dead_pid() -> int:
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid


def test_temporaries_of_a_killed_run_are_removed(tmp_path, cases, client):
    folder = tmp_path / "cases"
    folder.mkdir()
    stale = folder / f".abc.nc.{_dead_pid()}.tmp"
    stale.write_bytes(b"half a file")
    live = folder / f".def.nc.{os.getpid()}.tmp"  # a write under way in a live run: left alone
    live.write_bytes(b"being written")
    report = run(cases, tmp_path, client)
    assert report.succeeded == 3
    assert not stale.exists() and live.exists()


def test_stale_lock_of_a_dead_run_is_broken(tmp_path, cases, client):
    key = sweep.case_key(cases[0], "fast", {})
    folder = tmp_path / "cases"
    folder.mkdir()
    lock = folder / f"{key}.lock"
    import socket

    lock.write_text(f"{_dead_pid()}@{socket.gethostname()}")
    start = time.perf_counter()
    report = run(cases, tmp_path, client)
    assert report.succeeded == 3 and time.perf_counter() - start < 5
    assert not lock.exists()


@pytest.mark.filterwarnings("ignore:.*being computed by another run:geardiag.io.cache.CacheWarning")
def test_two_concurrent_runs_compute_each_case_once(tmp_path, cases, client):
    cluster, other = _client()  # a second, independent client: its own scheduler and worker
    results = {}
    with cluster, other:
        threads = [threading.Thread(target=lambda name, c: results.setdefault(name, run(cases, tmp_path, c, sleep=0.5)),
                                    args=(name, c)) for name, c in (("a", client), ("b", other))]
        for t in threads:
            t.start()
        for t in threads:
            t.join(timeout=60)
    assert set(results) == {"a", "b"}
    assert sorted(CALLS) == sorted({*CALLS}) and len(CALLS) == 3, CALLS
    for report in results.values():
        assert report.failed == 0 and all(f is not None and f.exists() for f in report.files)
    assert results["a"].succeeded + results["b"].succeeded == 3
    assert not list((tmp_path / "cases").glob("*.lock"))


def test_grid_cache_truncated_file_is_recomputed(tmp_path, cases, client):
    grid = run_grid(cases, cache=tmp_path, client=client)
    assert len(grid) == 3 and len(CALLS) == 3
    files = sorted((tmp_path / "cases").glob("*.nc"))
    data = files[1].read_bytes()
    files[1].write_bytes(data[:100])
    with pytest.warns(CacheWarning, match="does not read"):
        again = run_grid(cases, cache=tmp_path, client=client)
    assert len(CALLS) == 4
    assert [float(g.severity) for g in again] == pytest.approx([0.1, 0.2, 0.3])


def test_cli_sweep_says_in_one_line_which_file_it_moved_aside(tmp_path):
    """As a user sees it (a subprocess): the re-run warns once, in one line, and recomputes the damaged case."""
    spec = tmp_path / "sweep.toml"
    spec.write_text('base = "kumar-roy-2022"\ntask = "modes"\n[axes]\n"crack.level" = [0.0, 0.1]\n')
    cmd = [sys.executable, "-m", "geardiag.cli", "sweep", str(spec), "-o", str(tmp_path / "out"), "--workers", "1"]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    first = subprocess.run(cmd, capture_output=True, text=True, timeout=120, env=env)
    assert first.returncode == 0, first.stderr
    victim = sorted((tmp_path / "out" / "cases").glob("*.nc"))[0]
    victim.write_bytes(b"")
    again = subprocess.run(cmd, capture_output=True, text=True, timeout=120, env=env)
    assert again.returncode == 0, again.stderr
    warned = [line for line in again.stderr.splitlines() if line.startswith("warning:")]
    assert len(warned) == 1 and str(victim) in warned[0] and "does not read" in warned[0], again.stderr
    assert "Traceback" not in again.stdout + again.stderr
    assert "1 computed, 1 already on disk, 0 failed" in again.stdout
    assert victim.stat().st_size > 0


def test_two_concurrent_cli_sweeps_compute_each_case_once(tmp_path):
    """Two `geardiag sweep` processes into one folder: together they compute each case once."""
    spec = tmp_path / "sweep.toml"
    spec.write_text('base = "kumar-roy-2022"\ntask = "modes"\n[axes]\n"crack.level" = [0.0, 0.1, 0.2, 0.3]\n')
    cmd = [sys.executable, "-m", "geardiag.cli", "sweep", str(spec), "-o", str(tmp_path / "out"), "--workers", "1"]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    procs = [subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env) for _ in "ab"]
    outs = [p.communicate(timeout=180) for p in procs]
    assert [p.returncode for p in procs] == [0, 0], [err for _, err in outs]
    import re

    computed = [int(re.search(r"(\d+) computed, (\d+) already on disk, 0 failed", out).group(1)) for out, _ in outs]
    assert sum(computed) == 4, outs
    assert len(list((tmp_path / "out" / "cases").glob("*.nc"))) == 4
    assert not list((tmp_path / "out" / "cases").glob("*.lock"))


def test_a_case_key_follows_the_content_of_the_files_the_case_names(tmp_path):
    """A speed profile rewritten in place (a study re-run with another swing) must not reuse the old result."""
    profile = tmp_path / "speed-profile.csv"
    profile.write_text("time_s,rotor_speed_hz,input_torque_nm\n0,0.30,250000\n10,0.31,250000\n")
    base = load_case("kumar-roy-2022")
    case = dataclasses.replace(base, operating=dataclasses.replace(base.operating, speed_profile=str(profile)))
    first = sweep.case_key(case, "simulate")
    assert sweep.case_key(case, "simulate") == first
    profile.write_text("time_s,rotor_speed_hz,input_torque_nm\n0,0.30,250000\n10,0.33,250000\n")
    assert sweep.case_key(case, "simulate") != first
    profile.unlink()
    assert sweep.case_key(case, "simulate") not in (first, sweep.case_key(base, "simulate"))
    assert sweep.referenced_files(case) == [str(profile)] and sweep.referenced_files(base) == []


def test_a_case_key_follows_the_code(monkeypatch):
    """A cached summary is the code's reading of a case: other code, other key (same version number); another
    docstring or comment, the same key."""
    from pathlib import Path

    root = Path(sweep.__file__).resolve().parent
    files = sorted(p.relative_to(root).as_posix() for p in root.rglob("*") if p.suffix in (".py", ".toml"))
    assert "analysis/planetary.py" in files and "configs/kumar-roy-2022.toml" in files
    code = 'def f(x):\n    """Twice x."""\n    return 2 * x  # doubled\n'
    assert cache._code_of(code.encode()) == cache._code_of(code.replace("Twice", "Two times").replace("# d", "# D")
                                                               .encode())
    assert cache._code_of(code.encode()) != cache._code_of(code.replace("2 * x", "3 * x").encode())
    assert cache._code_of(b'def f():\n    """Only a docstring."""\n') == cache._code_of(b"def f():\n    pass\n")
    assert len(cache.code_digest()) == 64 and cache.code_digest() == cache.code_digest()
    case = load_case("kumar-roy-2022")
    first = sweep.case_key(case, "simulate")
    monkeypatch.setattr(sweep, "code_digest", lambda: "0" * 64)
    assert sweep.case_key(case, "simulate") != first
