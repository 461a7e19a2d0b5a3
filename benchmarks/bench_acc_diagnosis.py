"""Model-based diagnosis from the housing accelerometer (issue 13's must-show line).

    .venv/bin/python benchmarks/bench_acc_diagnosis.py [--record 62] [--snr 10] [--cache DIR] [--workers 2]
                                                        [--only faults|healthy|shifted] [--estimate-speed]

Prints a table of ``geardiag.diagnose(..., "acceleration:housing")`` on simulated records of
kumar-roy-2022 (2 % mesh damping as the config, static start, first 2 s dropped, ``--record``
seconds kept, the sensor's own noise (seeded per record) plus white noise at ``--snr`` dB of
the channel's AC RMS), off the config's operating point (rotor 0.3013 Hz, the grid there to 5
digits, :func:`geardiag.diagnose.grid.grid_speed`; it was at 0.301 Hz when grids kept 3; load as
stated, the grid at the config's 250 kN m):

1. sun crack 0.15 and planet_1 crack 0.2 (neither on the grid's levels below);
2. 10 healthy records, load 225-275 kN m (+-10 %), noise seeds 0-9: false alarms;
3. the same 12 records with the record's housing resonances 20 % above the config's
   (350/1500/4200 Hz -> 420/1800/5040 Hz) while the model grid keeps the config's.

The rotor speed is given (``rotor_hz``, as a tachometer would give it), or with
``--estimate-speed`` read off the record's mesh lines; the gears judged are the sun and
planet_1 (each with its own grid of :data:`LEVELS`). Never asserts anything.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import tempfile
import time
import warnings

import numpy as np

from geardiag import diagnose as D
from geardiag import pipeline
from geardiag.errors import SignalError
from geardiag.features import add_noise
from geardiag.io.config import load_case
from geardiag.io.signals import Signal
from geardiag.params import Accelerometer, Fault

QUANTITY = "acceleration:housing"
ROTOR_HZ = 0.3013
LEVELS = (0.0, 0.05, 0.1, 0.25, 0.35, 0.5, 0.65, 0.8)
"""The grid's severities: 0.15 and 0.2 left out, so that both faults are off the grid."""
GEARS = ("sun", "planet_1")


def shifted(case, factor):
    """``case`` with the housing accelerometer's resonance frequencies times ``factor``."""
    sensors = tuple(dataclasses.replace(s, resonances=tuple(dataclasses.replace(r, frequency=r.frequency * factor)
                                                            for r in s.resonances))
                    if isinstance(s, Accelerometer) and s.name == "housing" else s for s in case.sensors)
    return dataclasses.replace(case, sensors=sensors)


def record(case, faults, torque, seconds, seed, snr_db):
    """A simulated housing record of ``case`` with ``faults`` at ``torque`` [N m]."""
    sensors = tuple(dataclasses.replace(s, noise_seed=seed) if isinstance(s, Accelerometer) else s
                    for s in case.sensors)
    sim = dataclasses.replace(case.simulation, initial="static", discard=2.0, duration=2.0 + seconds,
                              keep=("acceleration",))
    c = dataclasses.replace(case, faults=faults, sensors=sensors, simulation=sim,
                            operating=dataclasses.replace(case.operating, rotor_speed=ROTOR_HZ, input_torque=torque))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = pipeline.simulate(c)
    x = ds.acceleration.sel(sensor="housing").values
    return Signal(add_noise(x, snr_db, np.random.default_rng(1000 + seed)), float(ds.attrs["sensor_sample_rate_hz"]),
                  QUANTITY, "m/s^2", start=float(ds.sensor_time.values[0]))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--record", type=float, default=62.0, help="seconds recorded (after 2 s dropped)")
    parser.add_argument("--snr", type=float, default=10.0)
    parser.add_argument("--cache", default=None, help="grid cache folder (default: a fresh temporary one)")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--only", choices=("faults", "healthy", "shifted"), default=None)
    parser.add_argument("--estimate-speed", action="store_true", help="do not give the rotor speed")
    args = parser.parse_args()
    cache = args.cache or tempfile.mkdtemp(prefix="geardiag-bench-acc-")

    from distributed import Client, LocalCluster

    config = load_case("kumar-roy-2022")
    runs = []
    for housing, case in (("config", config), ("+20 %", shifted(config, 1.2))):
        if args.only in (None, "faults") or (args.only == "shifted" and housing != "config"):
            runs += [(housing, case, (Fault("sun", "crack", 0.15),), 2.5e5, 0),
                     (housing, case, (Fault("planet_1", "crack", 0.2),), 2.5e5, 1)]
        if args.only in (None, "healthy") or (args.only == "shifted" and housing != "config"):
            runs += [(housing, case, (), 2.5e5 * (0.9 + 0.2 * k / 9), 10 + k) for k in range(10)]
        if args.only in ("faults", "healthy"):
            break
    given = "estimated" if args.estimate_speed else "given"
    print(f"{QUANTITY}, {args.record:g} s records at {args.snr:g} dB, rotor {ROTOR_HZ} Hz {given}; grid levels "
          f"{LEVELS}, gears {', '.join(GEARS)}; cache {cache}\n")
    header = (f"{'housing':8s} {'record':24s} {'verdict':24s} {'gear':9s} {'estimate':>8s} {'95 % interval':16s} "
              f"{'sun est [int] lines':28s} {'planet_1 est [int] lines':28s} {'s':>5s}")
    print(header)
    with (LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True, dashboard_address=None) as cl,
          Client(cl) as client):
        for housing, case, faults, torque, seed in runs:
            name = (", ".join(f"{f.gear} {f.severity:g}" for f in faults) or "healthy") + f", {torque / 1e3:.0f} kN m"
            t0 = time.perf_counter()
            s = record(case, faults, torque, args.record, seed, args.snr)
            try:
                with warnings.catch_warnings(record=True) as caught:
                    warnings.simplefilter("always")
                    r = D.diagnose(s, config, QUANTITY, rotor_hz=None if args.estimate_speed else ROTOR_HZ,
                                   levels=LEVELS, gears=GEARS, cache=cache, client=client)
            except SignalError as error:
                print(f"{housing:8s} {name:24s} {type(error).__name__}: {error}", flush=True)
                continue
            lo, hi = r.severity_interval
            per = {g.gear: g for g in r.gears}
            cols = []
            for gear in GEARS:
                g = per.get(gear)
                cols.append("-" if g is None else f"{g.severity_estimate:.3f} [{g.severity_interval[0]:.3f}, "
                            f"{g.severity_interval[1]:.3f}] {g.evidence_count}/{g.lines_used}")
            est = r.severity_estimate
            speed = "" if not args.estimate_speed else f" speed {r.speed.rotor_hz:.5g} Hz"
            speed += "".join(f"; {w.category.__name__}: {w.message}" for w in caught
                             if w.category.__name__ == "SpeedWarning")
            print(f"{housing:8s} {name:24s} {r.verdict[:24]:24s} {r.gear.gear:9s} "
                  f"{est if not math.isnan(est) else math.nan:8.3f} [{lo:.3f}, {hi:.3f}]   "
                  f"{cols[0]:28s} {cols[1]:28s} {time.perf_counter() - t0:5.0f}{speed}", flush=True)


if __name__ == "__main__":
    main()
