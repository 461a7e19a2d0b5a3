"""Scenario sweeps on Dask: many cases, one machine or a cluster.

A sweep is a base configuration plus axes over any config key, in the key's config
units (``crack.level``, ``operating.input_torque_nm``, ``simulation.damping.mesh_ratio``,
``drivetrain.parallel[0].mean_stiffness_n_per_m``), combined as a product or zipped.
Every case is built and validated before anything runs. Each case is one Dask task
returning a compact ``xarray.Dataset``; the client writes it to ``OUT/cases/KEY.nc`` the
moment it arrives (atomically: a killed run leaves no half-written file), so a sweep that
is interrupted, or loses a worker, loses no finished case. KEY is a content hash of the
case, the task and its options, so a re-run skips what is already on disk, once that file
is checked: it must read, and its ``case_key``, ``task`` and ``geardiag_version`` attributes
must be this case's; a file that fails is moved to ``OUT/cases/rejected/`` with a
:class:`CacheWarning` saying why, and the case is computed again. Temporary files of a
killed run are removed by the next one. Two runs into one folder share the work: a case
being computed is locked (``OUT/cases/KEY.lock``, holding the pid of its run), and the
other run waits for its file instead of computing it again; a lock whose process is dead
is broken. A case that
raises is recorded in ``OUT/cases/KEY.error.txt`` and the sweep goes on; a re-run tries
it again. At the end all cases are combined into ``OUT/sweep.nc`` along a ``case``
dimension, with one coordinate per axis.

This is the only module that imports Dask. With no scheduler address it starts a
``dask.distributed.LocalCluster`` of worker processes (one thread each); with an
address it connects to that scheduler, whose workers must have geardiag installed.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import logging
import math
import multiprocessing
import os
import re
import time
import traceback
import warnings
from collections.abc import Callable, Sequence
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
import xarray as xr
from distributed import Client, LocalCluster, as_completed

from geardiag import __version__, callable_module
from geardiag.errors import ParameterError
from geardiag.features import summarise
from geardiag.io import store
from geardiag.io.cache import (
    LOCK_POLL_S,
    CacheWarning,
    code_digest,
    lock,
    move_aside,
    remove_stale_temporaries,
    unusable,
)
from geardiag.io.config import case_from_dict, case_to_dict, dumps_case, load_case, read_toml
from geardiag.io.profile import check_speed_profile
from geardiag.limits import check_mesh_resolution, check_resources
from geardiag.model.torsional import modes
from geardiag.params import Case
from geardiag.pipeline import simulate

__all__ = ["Axis", "SweepSpec", "SweepReport", "read_sweep", "expand", "case_key", "code_digest", "run_cases", "sweep",
           "TASKS", "dask_client", "CacheWarning"]


@dataclass(frozen=True, slots=True)
class Axis:
    """One swept config key and its values (in the key's config units)."""

    key: str
    values: tuple


@dataclass(frozen=True, slots=True)
class SweepSpec:
    """What to sweep: a base case, axes, how to combine them, and what each case returns.

    ``task`` is ``"simulate"`` (time integration, compact statistics and diagnosis
    features), ``"timeseries"`` (the whole simulated result) or ``"modes"`` (natural
    frequencies only). ``noise_snr_db`` adds white measurement noise
    at that signal-to-noise ratio to each kept signal before it is summarised, drawn
    from a generator seeded by ``seed`` and the case's key (reproducible per case).
    ``time_series`` keeps the full (decimated) time series of each case.
    """

    base: str
    axes: tuple[Axis, ...]
    combine: Literal["product", "zip"] = "product"
    task: Literal["simulate", "timeseries", "modes"] = "simulate"
    seed: int = 0
    noise_snr_db: float | None = None
    time_series: bool = False

    def __post_init__(self):
        if not isinstance(self.seed, int) or isinstance(self.seed, bool) or self.seed < 0:
            raise ParameterError("seed", self.seed, "must be an integer >= 0 (it seeds numpy's random generator "
                                                    "with the case's key)")
        if not isinstance(self.time_series, bool):
            raise ParameterError("time_series", self.time_series, "must be true or false")
        if self.noise_snr_db is not None and (not isinstance(self.noise_snr_db, (int, float))
                                              or isinstance(self.noise_snr_db, bool)):
            raise ParameterError("noise_snr_db", self.noise_snr_db, "must be a finite number of dB or omitted")
        if self.combine not in ("product", "zip"):
            raise ParameterError("combine", self.combine, "must be 'product' or 'zip'")
        if self.task not in TASKS:
            raise ParameterError("task", self.task, f"must be one of {', '.join(TASKS)}")
        if not self.axes:
            raise ParameterError("axes", {}, "needs at least one axis, e.g. \"crack.level\" = [0, 0.1, 0.3]")
        for axis in self.axes:
            if len(axis.values) == 0:
                raise ParameterError(f"axes.{axis.key}", [], "needs at least one value")
        if self.combine == "zip" and len({len(a.values) for a in self.axes}) > 1:
            raise ParameterError("axes", {a.key: len(a.values) for a in self.axes},
                                 "zipped axes must all have the same number of values")
        if self.noise_snr_db is not None and not math.isfinite(self.noise_snr_db):
            raise ParameterError("noise_snr_db", self.noise_snr_db, "must be a finite number of dB or omitted")
        if self.noise_snr_db is not None and self.noise_snr_db < MIN_SNR_DB:
            raise ParameterError("noise_snr_db", self.noise_snr_db,
                                 f"must be >= {MIN_SNR_DB:.0f} dB (geardiag.sweep.MIN_SNR_DB) or omitted: below it the "
                                 "noise's RMS exceeds the signal's by more than 1 / eps of double precision, and every "
                                 "noisy sample rounds the signal away")
        if self.n_cases > MAX_CASES:
            sizes = " x ".join(str(len(a.values)) for a in self.axes) if self.combine == "product" else "zipped"
            raise ParameterError("axes", f"{self.n_cases:,} cases ({sizes})",
                                 f"above the limit of {MAX_CASES:,} cases of one sweep (geardiag.sweep.MAX_CASES); "
                                 "fewer values per axis, or split the sweep")

    @property
    def n_cases(self) -> int:
        """How many cases the sweep has (known before any is built)."""
        sizes = [len(a.values) for a in self.axes]
        return math.prod(sizes) if self.combine == "product" else (sizes[0] if sizes else 0)


MIN_SNR_DB = 20 * math.log10(np.finfo(float).eps)
"""Lowest ``noise_snr_db`` [dB], -313: 20 log10(eps) of double precision. Below it the noise's RMS exceeds the
signal's RMS by more than 1 / eps, so the signal is below the rounding of a noisy sample and is lost from the
record itself, not only buried in it (a very low SNR, -40 dB, is a legitimate question: does a diagnosis
still find the fault)."""

MAX_CASES = 100_000
"""Cases one sweep may have (the product of its axes' lengths): every case is built and checked
before anything runs, and each writes a file; a larger study is several sweeps."""

_SPEC_KEYS = {"base", "axes", "combine", "task", "seed", "noise_snr_db", "time_series"}


def read_sweep(path: str | Path) -> SweepSpec:
    """Read a sweep description from TOML.

    Example::

        base = "kumar-roy-2022"          # built-in name, or a config path relative to this file
        combine = "product"              # or "zip"
        task = "simulate"
        seed = 1
        noise_snr_db = 20.0              # optional

        [axes]
        "crack.level" = [0.0, 0.1, 0.2, 0.3]
        "operating.input_torque_nm" = { start = 1.5e5, stop = 2.5e5, num = 3 }
        "simulation.duration_s" = [2.0]
    """
    path = Path(path)
    data = read_toml(path, "sweep")
    unknown = sorted(set(data) - _SPEC_KEYS)
    if unknown:
        raise ParameterError(unknown[0], data[unknown[0]], f"unknown key; valid keys are {', '.join(sorted(_SPEC_KEYS))}")
    if "base" not in data:
        raise ParameterError("base", None, "is required: a built-in config name or a config file path")
    base = str(data["base"])
    if not base.startswith("kumar-roy") and not Path(base).is_absolute():
        candidate = path.parent / base
        base = str(candidate) if candidate.exists() else base
    axes_table = data.get("axes", {})
    if not isinstance(axes_table, dict):
        raise ParameterError("axes", axes_table, "must be a table of config key = list of values")
    axes = tuple(Axis(key, _axis_values(key, value)) for key, value in axes_table.items())
    options = {k: data[k] for k in ("combine", "task", "seed", "noise_snr_db", "time_series") if k in data}
    return SweepSpec(base=base, axes=axes, **options)


def _axis_values(key: str, value: Any) -> tuple:
    if isinstance(value, list):
        return tuple(value)
    if isinstance(value, dict):
        if set(value) in ({"start", "stop", "num"}, {"start", "stop", "step"}):
            for name in ("start", "stop", "step"):
                v = value.get(name, 1.0)
                if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v):
                    raise ParameterError(f"axes.{key}.{name}", value[name], "must be a finite number")
        if set(value) == {"start", "stop", "num"}:
            num = value["num"]
            if not isinstance(num, int) or isinstance(num, bool) or not 1 <= num <= MAX_CASES:
                raise ParameterError(f"axes.{key}.num", num, f"must be an integer from 1 to {MAX_CASES:,} "
                                                             "(geardiag.sweep.MAX_CASES)")
            return tuple(float(v) for v in np.linspace(value["start"], value["stop"], num))
        if set(value) == {"start", "stop", "step"}:
            if not value["step"] > 0:
                raise ParameterError(f"axes.{key}.step", value["step"], "must be > 0")
            count = (value["stop"] - value["start"]) / value["step"] + 1e-9  # a float: a step of 1e-300 gives 1e300
            if not count < MAX_CASES:
                shown = f"{math.floor(count) + 1:,}" if count < 1e15 else f"{count:.3g}"  # not 300 digits
                raise ParameterError(f"axes.{key}", value, f"gives {shown} values, above the limit of {MAX_CASES:,} "
                                                           "(geardiag.sweep.MAX_CASES); a larger step")
            n = math.floor(count) + 1
            return tuple(float(value["start"] + i * value["step"]) for i in range(max(n, 0)))
    raise ParameterError(f"axes.{key}", value,
                         "must be a list of values or a range {start, stop, num} / {start, stop, step}")


_INDEX = re.compile(r"\[(\d+)\]")


def _set_key(data: dict, key: str, value: Any) -> None:
    parts = _INDEX.sub(r".\1", key).split(".")
    if not key or any(not p for p in parts):
        raise ParameterError("axes", key, "must be a dotted config key such as crack.level or "
                                          "drivetrain.parallel[0].mean_stiffness_n_per_m")
    node = data
    for i, part in enumerate(parts[:-1]):
        nxt = parts[i + 1]
        if not isinstance(node, (dict, list)):
            raise ParameterError(key, value, f"{'.'.join(parts[:i])} is a value, not a table: it has no key {part!r}")
        if isinstance(node, list):
            if not part.isdigit():
                raise ParameterError(key, value, f"{'.'.join(parts[:i])} is a list: index it, as in "
                                                 f"{'.'.join(parts[:i])}[0].{part}")
            idx = int(part)
            if idx >= len(node):
                raise ParameterError(key, value, f"index {idx} is out of range (there are {len(node)})")
            node = node[idx]
        else:
            if part not in node:
                node[part] = [] if nxt.isdigit() else {}
            node = node[part]
    last = parts[-1]
    if not isinstance(node, (dict, list)):
        raise ParameterError(key, value, f"{'.'.join(parts[:-1])} is a value, not a table: it has no key {last!r}")
    if isinstance(node, list):
        if not last.isdigit() or int(last) >= len(node):
            raise ParameterError(key, value, f"{last!r} is not an index of that list (there are {len(node)})")
        node[int(last)] = value
    else:
        node[last] = value


def expand(spec: SweepSpec) -> list[tuple[dict[str, Any], Case]]:
    """Every case of the sweep, validated, with its axis values; raise on the first bad case.

    A simulating task's case is also checked against the resource limits of
    :func:`geardiag.limits.check_resources` and for a time step that resolves its meshes
    (:func:`geardiag.limits.check_mesh_resolution`), and every case's speed profile is read
    (:func:`geardiag.io.profile.check_speed_profile`), so an impossible case stops the sweep before it starts.
    """
    base = case_to_dict(load_case(spec.base))
    keys = [a.key for a in spec.axes]
    combos = (itertools.product(*(a.values for a in spec.axes)) if spec.combine == "product"
              else zip(*(a.values for a in spec.axes)))
    cases = []
    for i, combo in enumerate(combos):
        labels = dict(zip(keys, combo))
        data = copy.deepcopy(base)
        try:
            for key, value in labels.items():
                _set_key(data, key, value)
            case = case_from_dict(data)
            check_speed_profile(case)
            if spec.task in ("simulate", "timeseries"):
                check_resources(case)
                check_mesh_resolution(case)
        except ParameterError as exc:
            where = ", ".join(f"{k}={_short(v)}" for k, v in labels.items())
            raise ParameterError(f"case {i} ({where}): {exc.field}", exc.value, exc.expected) from None
        cases.append((labels, case))
    return cases


def _short(value: Any, width: int = 60) -> str:
    """``repr(value)``, cut to ``width`` characters for an error line."""
    text = repr(value)
    return text if len(text) <= width else text[: width - 3] + "..."


def case_key(case: Case, task: str, options: dict[str, Any] | None = None) -> str:
    """Content hash of what a case's result depends on: the case, the task, its options, the code.

    The files a case names (a speed profile, an accelerometer's FRF) enter by their content,
    not their path: a study run again with another speed swing rewrites ``speed-profile.csv``
    in place, and a key of the path alone would hand back the old swing's result. The code
    enters as the version and :func:`code_digest`: a cached summary is the simulation and
    the analysis that read it, and a change to either (the windowed averages read at the
    bins' centres, under one version number) must not hand back what the old code read.
    """
    files = [f"{path}: {_file_digest(path)}" for path in referenced_files(case)]
    text = "\n".join([task, json.dumps(options or {}, sort_keys=True), __version__, code_digest(), dumps_case(case),
                      *files])
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def referenced_files(case: Case) -> list[str]:
    """The files ``case``'s result depends on besides its parameters: its speed profile and FRF files."""
    files = [case.operating.speed_profile] if case.operating.speed_profile else []
    return files + [s.frf_file for s in case.sensors if getattr(s, "frf_file", None)]


def _file_digest(path: str) -> str:
    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()
    except OSError as exc:  # the simulation will say what is wrong with it; the key only must differ
        return f"unreadable ({type(exc).__name__})"


# -- tasks: module-level functions so Dask can pickle them ------------------------------

def _modes_task(case: Case, options: dict[str, Any]) -> xr.Dataset:
    return modes(case).to_xarray()[["natural_frequency", "mean_mesh_stiffness"]]


def _simulate_task(case: Case, options: dict[str, Any]) -> xr.Dataset:
    ds = simulate(case)
    rng = np.random.default_rng([options.get("seed", 0), int(options["key"][:12], 16)])
    return summarise(ds, case, noise_snr_db=options.get("noise_snr_db"), rng=rng,
                     time_series=options.get("time_series", False), tacho=options.get("tacho"))


def _timeseries_task(case: Case, options: dict[str, Any]) -> xr.Dataset:
    return simulate(case)


TASKS: dict[str, Callable[[Case, dict[str, Any]], xr.Dataset]] = {
    "simulate": _simulate_task,      # compact: statistics and diagnosis features
    "timeseries": _timeseries_task,  # the full result of pipeline.simulate
    "modes": _modes_task,            # natural frequencies only
}


# -- running ----------------------------------------------------------------------------

@dataclass(frozen=True, slots=True)
class SweepReport:
    """What a run did: counts, the result file of every case, errors by case index."""

    succeeded: int
    failed: int
    skipped: int
    seconds: float
    files: tuple[Path | None, ...]
    errors: dict[int, str] = field(default_factory=dict)

    def __str__(self) -> str:
        return (f"{self.succeeded + self.skipped + self.failed} cases: {self.succeeded} computed, "
                f"{self.skipped} already on disk, {self.failed} failed ({self.seconds:.1f} s)")


CONNECT_TIMEOUT_S = 4
"""Seconds to wait for a scheduler given by address before the run is refused."""


@contextmanager
def dask_client(client: Client | None = None, scheduler: str | None = None, workers: int | None = None):
    """The Dask client to run on: ``client`` as given, else one connected to ``scheduler``,
    else a new LocalCluster of ``workers`` processes (default: one per core, one thread
    each). What is made here is closed on exit; a given client is left open."""
    if client is not None:
        yield client
        return
    if scheduler:
        try:
            own = Client(scheduler, timeout=CONNECT_TIMEOUT_S)
        except (OSError, ValueError, TypeError) as exc:
            detail = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise ParameterError("scheduler", scheduler, f"no Dask scheduler answers there within {CONNECT_TIMEOUT_S} s "
                                 f"({detail}); give the address of a running scheduler, tcp://HOST:8786") from None
        with own:
            yield own
        return
    n = workers or os.cpu_count() or 1
    # no dashboard; the scheduler's own HTTP routes on a free local port, not on 8787 of every interface;
    # the workers' logs silenced: a failed case's traceback is in its error.txt, not on the terminal
    with LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                      scheduler_kwargs={"dashboard_address": "127.0.0.1:0"}, silence_logs=logging.CRITICAL) as cluster:
        with Client(cluster) as own:
            yield own


def _run(task: str, case: Case, options: dict[str, Any]) -> xr.Dataset:
    return TASKS[task](case, options)


def run_cases(
    cases: Sequence[Case],
    out: str | Path,
    task: str = "simulate",
    options: dict[str, Any] | None = None,
    client: Client | None = None,
    scheduler: str | None = None,
    workers: int | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> SweepReport:
    """Run ``task`` on every case with Dask, caching each result under ``out/cases``.

    A cached file is used only when it reads and is this case's result (module docstring);
    a case another run is computing (its lock file is held by a live process) is waited
    for, not computed twice.

    Parameters
    ----------
    cases : sequence of Case
    out : path
        Output folder (created).
    task : str
        A key of :data:`TASKS`.
    options : dict
        Passed to the task; part of each case's content hash.
    client : dask.distributed.Client, optional
        Use this client (e.g. a notebook's). Otherwise connect to ``scheduler`` or start a
        LocalCluster of ``workers`` processes (default: the number of cores).
    progress : callable(done, total), optional
        Called after every finished, skipped or failed case.
    """
    if getattr(multiprocessing.current_process(), "_inheriting", False):  # the check multiprocessing makes itself
        raise RuntimeError("geardiag: a model run started while a worker process was importing the main script, "
                           "which would wait for its parent's cases for ever; put the script's calls under "
                           "`if __name__ == \"__main__\":` (Dask starts its workers by importing the script again)")
    if task not in TASKS:
        raise ParameterError("task", task, f"must be one of {', '.join(TASKS)}")
    options = dict(options or {})
    folder = Path(out) / "cases"
    folder.mkdir(parents=True, exist_ok=True)
    remove_stale_temporaries(folder)
    keys = [case_key(c, task, options) for c in cases]
    files: list[Path | None] = [None] * len(cases)
    errors: dict[int, str] = {}
    counts = {"done": 0, "skipped": 0, "succeeded": 0}

    def tell():
        if progress:
            progress(counts["done"], len(cases))

    def cached(i: int) -> bool:
        path = folder / f"{keys[i]}.nc"
        if not path.exists():
            return False
        reason = unusable(path, keys[i], task, __version__)
        if reason is not None:
            move_aside(path, reason)
            return False
        files[i] = path
        counts["skipped"] += 1
        counts["done"] += 1
        return True

    pending = [i for i in range(len(cases)) if not cached(i)]
    tell()
    start = time.perf_counter()
    with ExitStack() as stack:
        running, waited = None, False
        while pending:
            mine, busy = [], []
            for i in pending:
                if cached(i):
                    continue
                lockfile = folder / f"{keys[i]}.lock"
                if not lock(lockfile):
                    busy.append(i)
                elif cached(i):  # finished by another run between the look and the lock
                    lockfile.unlink(missing_ok=True)
                else:
                    mine.append(i)
            tell()
            if mine:
                if running is None:
                    running = stack.enter_context(dask_client(client, scheduler, workers))
                try:
                    _compute(running, mine, cases, keys, task, options, folder, files, errors, counts, tell)
                finally:
                    for i in mine:
                        (folder / f"{keys[i]}.lock").unlink(missing_ok=True)
            elif busy:
                if not waited:
                    warnings.warn(f"{len(busy)} case(s) in {folder} are being computed by another run (their .lock "
                                  "files); waiting for them", CacheWarning, stacklevel=2)
                    waited = True
                time.sleep(LOCK_POLL_S)
            pending = busy
    return SweepReport(counts["succeeded"], len(errors), counts["skipped"], time.perf_counter() - start,
                       tuple(files), errors)


def _compute(client: Client, todo: list[int], cases, keys, task, options, folder: Path, files, errors, counts,
             tell) -> None:
    """Run ``todo`` (indices of ``cases``) on ``client``; write each result (or its error) the moment it arrives."""
    futures = {}
    for i in todo:
        opts = {**options, "key": keys[i]}
        fut = client.submit(_run, task, cases[i], opts, key=f"geardiag-{task}-{keys[i]}", pure=False)
        futures[fut] = i
    for fut in as_completed(futures):
        i = futures[fut]
        key = keys[i]
        if fut.status == "error":
            exc = fut.exception()
            text = "".join(traceback.format_exception(type(exc), exc, fut.traceback()))
            errors[i] = f"{type(exc).__name__}: {exc}"
            (folder / f"{key}.error.txt").write_text(text)
        else:
            path = folder / f"{key}.nc"
            ds = fut.result()
            ds.attrs.update({"geardiag_version": __version__, "case_key": key, "task": task,
                             "case_toml": dumps_case(cases[i])})
            store.write(ds, path)
            (folder / f"{key}.error.txt").unlink(missing_ok=True)
            files[i] = path
            counts["succeeded"] += 1
        fut.release()
        counts["done"] += 1
        tell()


def combine(labels: Sequence[dict[str, Any]], report: SweepReport) -> xr.Dataset:
    """One dataset with a ``case`` dimension: axis values as coordinates, failed cases as NaN."""
    parts = []
    for i, path in enumerate(report.files):
        if path is not None:
            part = store.read(path)
            parts.append(part.expand_dims(case=[i]))
    n = len(labels)
    combined = xr.concat(parts, dim="case", join="outer", combine_attrs="drop") if parts else xr.Dataset()
    combined = combined.reindex(case=np.arange(n))
    for key in labels[0] if labels else []:
        values = [lab[key] for lab in labels]
        if any(isinstance(v, (list, dict)) for v in values):  # a list-valued key: one JSON string per case
            values = [json.dumps(v) for v in values]
        combined = combined.assign_coords({key: ("case", values)})
    status = ["ok" if report.files[i] is not None else "failed" for i in range(n)]
    combined = combined.assign_coords(status=("case", status))
    combined["error"] = ("case", [report.errors.get(i, "") for i in range(n)])
    return combined


def sweep(
    spec: SweepSpec | str | Path,
    out: str | Path,
    client: Client | None = None,
    scheduler: str | None = None,
    workers: int | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> xr.Dataset:
    """Run a sweep and return the combined dataset (also written to ``out/sweep.nc``).

    Parameters
    ----------
    spec : SweepSpec or str or Path
        The sweep, or the path of a sweep TOML file (:func:`read_sweep`); axis values in
        their config key's units (``operating.input_torque_nm``).
    out : str or Path
        Folder of the results: ``out/cases/KEY.nc`` per case, ``out/sweep.nc``.
    client : distributed.Client, optional
        An existing Dask client (a notebook's), left open.
    scheduler : str, optional
        Address of a Dask scheduler to connect to (``tcp://HOST:8786``).
    workers : int, optional
        Worker processes of the LocalCluster started when neither is given (default one per core).
    progress : callable, optional
        ``progress(done, total)`` as cases finish.

    Returns
    -------
    xarray.Dataset
        Every case along ``case``, one coordinate per axis, ``status`` and ``error`` per case
        (a failed case is NaN); the run's :class:`SweepReport` in ``attrs["report"]``.
    """
    if not isinstance(spec, SweepSpec):
        spec = read_sweep(spec)
    expanded = expand(spec)
    labels = [lab for lab, _ in expanded]
    cases = [case for _, case in expanded]
    options = {"seed": spec.seed, "noise_snr_db": spec.noise_snr_db, "time_series": spec.time_series}
    report = run_cases(cases, out, spec.task, options, client=client, scheduler=scheduler, workers=workers,
                       progress=progress)
    combined = combine(labels, report)
    combined.attrs.update({"geardiag_version": __version__, "report": str(report),
                           "axes": json.dumps({a.key: list(a.values) for a in spec.axes}),
                           "combine": spec.combine, "task": spec.task, "base": spec.base})
    store.write(combined, Path(out) / "sweep.nc")
    return combined


callable_module(__name__, sweep)  # geardiag.sweep(spec, out, ...) calls sweep() while the module stays importable
