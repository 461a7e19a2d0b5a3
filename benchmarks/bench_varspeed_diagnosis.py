"""Diagnosis of variable-speed records (issue 14, "Must show"): a table of verdicts, severities and intervals.

    .venv/bin/python benchmarks/bench_varspeed_diagnosis.py [--duration 62] [--snr 10] [--workers 2]
        [--quantity contact_force:sun-planet_1] [--no-tacho] [--cache DIR] [--steady-healthy]
        [--like-record] [--ring-limit PCT] [--steadiest PCT] [--healthy 10] [--torque-law LAW] [--why]

Records: kumar-roy-2022 as built in (Fox-Goodwin, dt = 5e-6 s, 2 % mesh damping, contact loss
on, from the static state), ``--duration`` s of which the first 2 s are discarded, at four kinds of
operation: a turbulent wind (mean 7.7 m/s, region 2) of turbulence intensity 0.1 and 0.2; a
+/- 3 % sine of the rotor speed (period 20 s) and a -3 % -> +3 % ramp over the record (SCADA-like
CSV profiles at constant input torque, which their cases state: ``[operating] torque_law = "constant"``,
``--torque-law``). Sun crack 0.17 and 0.45 on each, and ten healthy records
(the sine and the ramp twice each with other noise seeds, then winds of seeds 1, 2, ... alternating
TI 0.2 and 0.1; a wind that drives the rotor above rated speed, where region 2 ends, is
skipped; with ``--steady-healthy`` six more sines and ramps of other periods, phases and
swings instead, STEADY_HEALTHY). White noise at ``--snr`` dB on the channel. Each record is diagnosed with its
generator tachometer (60 pulses/rev; ``--tacho`` rotor: the rotor's once per revolution;
generator+rotor: the generator's, its origin from the rotor's mark, as a housing accelerometer
needs; or without, ``--no-tacho``: the angle tracked from the mesh line) against the sun grid the diagnosis chooses: steady state at the record's
mean speed for a model channel, following the record's speed in time for an accelerometer
(``geardiag.diagnose.run.FOLLOW_SPEED``, its cases read at their own tachometer's angle),
judging the sun only (every gear's grid would cost 9x the cases).

``--steadiest PCT`` diagnoses only the longest stretch of each record whose speed, over
quarter-revolution cells of the simulation's rotor angle, varies by at most PCT %, as a user
would cut a steady stretch out of a wind's record.

Printed: one row per record (operation, true severity, the speed's variation over the record,
the domain, verdict, estimate and 95 % interval; or "not judged" with the diagnosis's reason),
then the mean absolute severity error over the cracked records and the false alarms among the
healthy ones.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import math
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np


STEADY_HEALTHY = ("sine:13:90", "sine:31:180", "sine:9:45", "sine:45:270", "ramp:-1", "ramp:0.67")
"""With ``--steady-healthy``, the healthy records after the first four: sines SHAPE:PERIOD_S:PHASE_DEG and ramps
ramp:FACTOR (the swing times FACTOR, -1 downwards), each of its own speed, instead of the winds."""


def _profile(path: Path, kind: str, duration: float, rotor_hz: float, torque: float, swing: float) -> str:
    t = np.arange(0.0, duration + 1.0, 0.05)
    shape, *args = kind.split(":")
    if shape == "sine":
        period, phase = (float(a) for a in args) if args else (20.0, 0.0)
        speed = rotor_hz * (1 + swing * np.sin(2 * np.pi * t / period + np.radians(phase)))
    else:
        factor = float(args[0]) if args else 1.0
        speed = rotor_hz * (1 + factor * swing * (2 * t / duration - 1))
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["time_s", "rotor_speed_hz", "input_torque_nm"])
        w.writerows((f"{a:.4f}", f"{b:.9f}", f"{torque:.6g}") for a, b in zip(t, speed))
    return str(path)


def steadiest(ds, limit: float) -> tuple[float, float]:
    """(t0, t1) [s]: the longest stretch of a run whose rotor speed, over quarter-revolution cells, varies by at most
    ``limit`` ((max - min) / mean), from the simulation's rotor angle."""
    t, rev = ds["time"].values, ds["rotor_angle"].values
    edges = np.arange(math.ceil(4 * rev[0]), math.floor(4 * rev[-1]) + 1) / 4
    te = np.interp(edges, rev, t)
    v = 0.25 / np.diff(te)
    best, i = (0, 0), 0
    for j in range(v.size):  # a few hundred cells: the plain scan will do
        while np.ptp(v[i:j + 1]) / v[i:j + 1].mean() > limit:
            i += 1
        if j + 1 - i > best[1] - best[0]:
            best = (i, j + 1)
    return float(te[best[0]]), float(te[best[1]])


def between(signal, t0: float, t1: float):
    """The samples of ``signal`` from t0 to t1 [s]."""
    from geardiag.io.signals import Signal

    a = max(0, math.ceil((t0 - signal.start) * signal.sample_rate))
    b = int((t1 - signal.start) * signal.sample_rate)
    return Signal(signal.samples[a:b], signal.sample_rate, signal.name, signal.unit,
                  start=signal.start + a / signal.sample_rate)


def records(duration: float, folder: Path, swing: float = 0.03, only: str | None = None,
            steady_healthy: bool = False, torque_law: str = "constant"):
    """(label, case) of every record: cracked on each operation, then the ten healthy ones."""
    from geardiag.io.config import load_case
    from geardiag.params import Fault, Wind

    base = load_case("kumar-roy-2022")
    sim = dataclasses.replace(base.simulation, duration=duration, discard=2.0, initial="static",
                              keep=("contact_force", "velocity", "acceleration", "tacho"))
    base = dataclasses.replace(base, simulation=sim)
    op = base.operating

    def operation(kind, seed=0):
        if kind.startswith("wind"):
            return dataclasses.replace(op, wind=Wind(turbulence_intensity=float(kind[4:]), seed=seed))
        path = folder / f"{kind.replace(':', '_')}.csv"
        return dataclasses.replace(op, speed_profile=_profile(path, kind, duration, op.rotor_speed, op.input_torque,
                                                               swing), torque_law=torque_law)

    out = []
    for kind in ("wind0.1", "wind0.2", "sine", "ramp"):
        for level in (0.17, 0.45):
            out.append((kind, level, 0, dataclasses.replace(base, operating=operation(kind),
                                                            faults=(Fault("sun", "crack", level),))))
    healthy = [("sine", 0), ("sine", 0), ("ramp", 0), ("ramp", 0)] + [
        (f"wind0.{1 + seed % 2}", seed) for seed in range(1, 16)]  # winds that leave region 2 are skipped
    if steady_healthy:
        healthy[4:] = [(kind, 0) for kind in STEADY_HEALTHY]
    for i, (kind, seed) in enumerate(healthy):
        out.append((kind, 0.0, 10 + i, dataclasses.replace(base, operating=operation(kind, seed))))
    return [r for r in out if only is None or r[0].split(":")[0] in only.split(",")]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=62.0)
    ap.add_argument("--snr", type=float, default=10.0)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--quantity", default="contact_force:sun-planet_1")
    ap.add_argument("--no-tacho", action="store_true")
    ap.add_argument("--tacho", default="generator", choices=("generator", "rotor", "generator+rotor"),
                    help="the tachometer used: generator (60 pulses/rev), rotor (1 pulse/rev, at the rotor's zero: "
                         "the windowed averages of a housing accelerometer need the carrier's absolute angle), or "
                         "generator+rotor (the generator's angle, its origin from the rotor's mark)")
    ap.add_argument("--cache", default=None)
    ap.add_argument("--swing", type=float, default=0.03, help="the sine's and the ramp's relative amplitude")
    ap.add_argument("--only", default=None, help="operations, comma separated: wind0.1, wind0.2, sine, ramp")
    ap.add_argument("--like-record", action="store_true",
                    help="the grid simulated as each record was (diagnose(like_record=True): the same profile, or the "
                         "same wind, seed and aerodynamic torque), instead of from the record's measured speed")
    ap.add_argument("--ring-limit", type=float, default=None, metavar="PCT",
                    help="a probe: judge a housing accelerometer's record up to this speed variation [%%] instead of "
                         "geardiag.condition.RING_MAX_VARIATION (what the limit guards against, measured)")
    ap.add_argument("--steadiest", type=float, default=None, metavar="PCT",
                    help="diagnose only the longest stretch of each record whose speed varies by at most PCT %% "
                         "(quarter-revolution cells), as a user would cut a steady stretch out of a wind's record")
    ap.add_argument("--torque-law", default="constant", choices=("constant", "speed-squared"),
                    help="the [operating] torque_law the sine and ramp records' cases state (their profiles hold a "
                         "constant torque; speed-squared measures the default law against them)")
    ap.add_argument("--healthy", type=int, default=10, help="how many healthy records to judge (at most 10)")
    ap.add_argument("--why", action="store_true",
                    help="print under each row the sun's reason, its evidence count and lines used")
    ap.add_argument("--steady-healthy", action="store_true",
                    help="six more healthy sines and ramps of other periods, phases and swings instead of the "
                         "healthy winds (a housing accelerometer judges no record beyond an 8 %% swing)")
    args = ap.parse_args()

    from geardiag import condition, pipeline
    from geardiag.condition import Tacho
    from geardiag.diagnose import diagnose
    from geardiag.errors import ParameterError, SignalError
    from geardiag.features import add_noise
    from geardiag.io.signals import Signal, dataset_channel

    if args.ring_limit is not None:
        condition.RING_MAX_VARIATION = args.ring_limit / 100
    folder = Path(tempfile.mkdtemp(prefix="varspeed-diag-"))
    cache = Path(args.cache) if args.cache else folder / "grid"
    rows, errors, alarms, unjudged, healthy_unjudged = [], [], 0, 0, 0
    print(f"{'operation':9} {'true':>5} {'var %':>6} {'domain':6} {'verdict':28} {'estimate':>8}  interval   "
          f"[sim s, diag s]", flush=True)
    healthy = 0
    for kind, level, seed, case in records(args.duration, folder, args.swing, args.only, args.steady_healthy,
                                             args.torque_law):
        if not level and healthy == min(args.healthy, 10):
            break
        t0 = time.perf_counter()
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                ds = pipeline.simulate(case)
        except ParameterError as exc:  # a wind whose gusts drive the rotor above rated (no pitch control)
            print(f"{kind:9} {level:5.2f} skipped (wind seed {case.operating.wind.seed}): {exc}"[:160], flush=True)
            continue
        healthy += not level
        t1 = time.perf_counter()
        clean = dataset_channel(ds, args.quantity)
        signal = Signal(add_noise(clean.samples, args.snr, np.random.default_rng(seed)), clean.sample_rate,
                        clean.name, clean.unit, start=clean.start)
        shaft, _, phase = args.tacho.partition("+")
        tacho = None if args.no_tacho else Tacho(dataset_channel(ds, f"tacho:{shaft}"), shaft,
                                                 60 if shaft == "generator" else 1,
                                                 dataset_channel(ds, "tacho:rotor") if phase else None)
        if args.steadiest is not None:
            start, end = steadiest(ds, args.steadiest / 100)
            signal = between(signal, start, end)
            if tacho is not None:
                tacho = dataclasses.replace(tacho, signal=between(tacho.signal, start, end),
                                            phase=None if tacho.phase is None else between(tacho.phase, start, end))
            print(f"  the steadiest stretch: {start:.1f}-{end:.1f} s", flush=True)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                d = diagnose(signal, case, args.quantity, tacho=tacho, gears=("sun",), cache=cache,
                             workers=args.workers, like_record=args.like_record)
        except SignalError as exc:  # e.g. the model says the sun's fault barely changes this signal
            print(f"{kind:9} {level:5.2f} not judged: {exc.expected}"[:200], flush=True)
            unjudged += 1
            healthy_unjudged += not level
            continue
        t2 = time.perf_counter()
        low, high = d.severity_interval
        var = d.domain.get("speed_variation")
        print(f"{kind:9} {level:5.2f} {100 * var if var is not None else float('nan'):6.2f} "
              f"{d.domain['domain']:6} {d.verdict[:28]:28} {d.severity_estimate:8.3f}  [{low:.3f}, {high:.3f}]"
              f"   [{t1 - t0:.0f}, {t2 - t1:.0f}]", flush=True)
        if args.why:
            print(f"  sun: {d.gear.reason}; {d.gear.evidence_count} fault line(s) of {d.gear.lines_used} used",
                  flush=True)
        if level:
            errors.append(abs(d.severity_estimate - level))
            top = math.inf if math.isnan(high) else high  # NaN: the interval reaches beyond the grid
            found = math.isfinite(d.severity_estimate)  # an estimate beyond the grid is not the truth
            rows.append((kind, level, d.verdict == "cracked sun tooth" and found and low <= level <= top))
        elif d.verdict not in ("healthy", "inconclusive"):
            alarms += 1
    right = sum(ok for *_, ok in rows)
    print(f"records not judged (a SignalError, the reason printed): {unjudged}")
    if not rows:
        return
    print(f"cracked records: {right}/{len(rows)} right with the truth in the interval; mean absolute severity "
          f"error {np.mean(errors):.4f} (max {np.max(errors):.4f})")
    print(f"healthy records: {alarms} false alarm(s) of {healthy - healthy_unjudged} judged ({healthy} in all)")


if __name__ == "__main__":
    main()
