"""Is a sun crack's reading in a housing accelerometer's windowed averages a family over the severity?

    .venv/bin/python benchmarks/bench_housing_family.py [--only sine,wind0.1] [--levels 0,0.1,0.25,0.5,0.8]
        [--duration 62]

The records of benchmarks/bench_varspeed_diagnosis.py (kumar-roy-2022, static start, first 2 s
dropped; a +/- 3 % sine, a ramp, turbulent winds of seed 0), noise-free ``acceleration:housing``,
each simulated again at every severity of ``--levels`` with its own operation unchanged (the same
profile, or the same wind, seed and aerodynamic torque): what a model grid simulated as the record
was would hold. Each is read as the diagnosis reads the sun's comb, at the simulation's rigid rotor
angle (no tachometer error), in the sun's windowed synchronous averages
(:func:`geardiag.features.comb_reading`). Printed per operation and severity: the power the crack
adds over the healthy case, sum of A^2 - A_healthy^2 [(m/s^2)^2] over the averages' orders, in all
and by band of orders, and how many orders rise with the severity at every step. A reading that is
a family rises with the severity. Never asserts anything.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from bench_varspeed_diagnosis import records  # noqa: E402

ORDER_BANDS = ((1, 50), (50, 400), (400, 1200), (1200, 2500), (2500, 5000))
"""Bands of the sun averages' orders (multiples of the sun's rate to the carrier) the added power is split into."""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=62.0)
    ap.add_argument("--only", default="sine,wind0.1", help="operations, comma separated: wind0.1, wind0.2, sine, ramp")
    ap.add_argument("--levels", default="0,0.1,0.25,0.5,0.8", help="crack levels, the first 0 (the healthy case)")
    args = ap.parse_args()
    levels = [float(v) for v in args.levels.split(",")]
    if levels[0] != 0 or len(levels) < 3:
        ap.error("--levels must start with 0 and hold at least two more")

    from geardiag import pipeline
    from geardiag.channels import parse_quantity
    from geardiag.condition import condition
    from geardiag.diagnose.run import candidate_combs
    from geardiag.features import comb_reading
    from geardiag.io.signals import dataset_channel
    from geardiag.params import Fault

    folder = Path(tempfile.mkdtemp(prefix="housing-family-"))
    operations = {}
    for kind, _, _, case in records(args.duration, folder, only=args.only):
        operations.setdefault(kind, case)  # the cracked records' operation (seed 0)
    print(f"{'operation':9} {'var %':>6} {'crack':>5}  {'added':>9}  "
          + "  ".join(f"{a}-{b}".rjust(9) for a, b in ORDER_BANDS), flush=True)
    for kind, case0 in operations.items():
        quantity = parse_quantity("acceleration:housing", case0.drivetrain, case0.sensors)
        comb = candidate_combs(case0, quantity, ("sun",))[0]
        power = []
        for level in levels:
            case = dataclasses.replace(case0, faults=(Fault("sun", "crack", level),) if level else ())
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                ds = pipeline.simulate(case)
            acc = dataset_channel(ds, "acceleration:housing")
            rigid = np.interp(ds["sensor_time"].values, ds["time"].values, ds["rotor_angle"].values)
            cond = condition(acc, case.drivetrain, resolution_hz=0.01, top_hz=100.0, rotor_angle=rigid)
            s = cond.signal
            reading = comb_reading(s.samples, s.sample_rate, comb, cond.rotor_hz, case, quantity, start=s.start)
            power.append(reading.amplitude ** 2)
            added = power[-1] - power[0]
            order = np.arange(1, added.size + 1)
            by_band = [added[(order >= a) & (order < b)].sum() for a, b in ORDER_BANDS]
            print(f"{kind:9} {100 * cond.variation:6.2f} {level:5.2f}  {added.sum():9.3g}  "
                  + "  ".join(f"{v:9.2g}" for v in by_band), flush=True)
        added = np.array(power[1:]) - power[0]
        rising = np.all(np.diff(added, axis=0) >= 0, axis=0) & (added[-1] > 0)
        print(f"{kind:9} orders rising with the severity at every step: {int(rising.sum())} of {added.shape[1]}; "
              f"healthy power {power[0].sum():.3g}", flush=True)


if __name__ == "__main__":
    main()
