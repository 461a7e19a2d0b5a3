"""A varying record's spectrum feature referred to a mesh line clear of the modes, against the strongest line.

    .venv/bin/python benchmarks/bench_reference_line.py [--snr 60] [--only nrel,two-stage] [--workers 2]

Records on two gearboxes other than the reference, each diagnosed from its sun-planet force with its
generator tachometer (60 pulses/rev), against the steady grid at its mean speed, judging the
cracked stage's sun only:

- nrel-grc-750kw (0.368333 Hz, 324.1 kN m): a +/- 3 % sine of the rotor speed (period 20 s) with
  sun crack 0.3, the same sine healthy, and a -3 % -> +3 % ramp with sun crack 0.2; 22 s, 2 s
  discarded, constant input torque. Its f2m (172.6 Hz) lies 3.8 % above its 166.1 Hz mode.
- two-stage-planetary: an 8 m/s wind of turbulence intensity 0.1 (seed 0, its own scaled rotor),
  sun2 crack 0.3, 22 s, 2 s discarded. Its f2m there (58.15 Hz) lies 1.3 % below its 58.89 Hz mode.

Each record is read twice on the same grid: as built (the reference line passes over a stage
mesh line near a natural frequency, :func:`geardiag.diagnose.gear.resonant_stages`) and with that
rule off (the strongest stage line, as before). White noise at ``--snr`` dB on the channel.
Printed: per record and reading, the reference line, verdict, estimate and 95 % interval, and
whether the interval holds the truth.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from bench_varspeed_diagnosis import _profile  # noqa: E402  (the same +/- 3 % sine and ramp CSVs)


def records(folder: Path, only: str | None):
    """(label, case, quantity, gear, true severity) of every record."""
    from geardiag.io.config import load_case
    from geardiag.params import Fault, Wind

    out = []
    nrel = load_case("nrel-grc-750kw")
    sim = dataclasses.replace(nrel.simulation, duration=22.0, discard=2.0, initial="static")
    for kind, level in (("sine", 0.3), ("sine", 0.0), ("ramp", 0.2)):
        op = dataclasses.replace(nrel.operating, torque_law="constant", speed_profile=_profile(
            folder / f"nrel_{kind}.csv", kind, 22.0, nrel.operating.rotor_speed, nrel.operating.input_torque, 0.03))
        faults = (Fault("sun", "crack", level),) if level else ()
        out.append((f"nrel {kind}", dataclasses.replace(nrel, operating=op, simulation=sim, faults=faults),
                    "contact_force:sun-planet_1", "sun", level))
    two = load_case("two-stage-planetary")
    wind = Wind.scaled_to(two.operating.rotor_speed, two.operating.input_torque, mean_speed=8.0,
                          turbulence_intensity=0.1, seed=0)
    sim = dataclasses.replace(two.simulation, duration=22.0, discard=2.0, initial="static")
    out.append(("two-stage wind 0.1", dataclasses.replace(two, operating=dataclasses.replace(two.operating, wind=wind),
                                                          simulation=sim, faults=(Fault("sun2", "crack", 0.3),)),
                "contact_force:sun2-planet2_1", "sun2", 0.3))
    keys = None if only is None else only.split(",")
    return [r for r in out if keys is None or any(r[0].startswith(k.replace("-", " ").split()[0]) for k in keys)]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--snr", type=float, default=60.0)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--only", default=None, help="nrel, two-stage (comma separated)")
    ap.add_argument("--cache", default=None)
    args = ap.parse_args()

    from geardiag import pipeline
    from geardiag.condition import Tacho
    from geardiag.diagnose import diagnose
    from geardiag.diagnose import gear as gear_module
    from geardiag.features import add_noise
    from geardiag.io.signals import Signal, dataset_channel

    folder = Path(tempfile.mkdtemp(prefix="reference-line-"))
    cache = Path(args.cache) if args.cache else folder / "grid"
    built = gear_module.resonant_stages
    print(f"{'record':20} {'true':>5} {'reading':9} {'line':5} {'its SNR':>7} {'verdict':24} {'estimate':>8}  "
          "interval  truth in", flush=True)
    for seed, (label, case, quantity, gear, level) in enumerate(records(folder, args.only)):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ds = pipeline.simulate(case)
        clean = dataset_channel(ds, quantity)
        signal = Signal(add_noise(clean.samples, args.snr, np.random.default_rng(seed)), clean.sample_rate,
                        clean.name, clean.unit, start=clean.start)
        tacho = Tacho(dataset_channel(ds, "tacho:generator"), "generator", 60)
        for reading, rule in (("as built", built), ("strongest", lambda *a, **k: ())):
            gear_module.resonant_stages = rule
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    d = diagnose(signal, case, quantity, tacho=tacho, gears=(gear,), cache=cache,
                                 workers=args.workers)
            finally:
                gear_module.resonant_stages = built
            low, high = d.severity_interval
            top = math.inf if math.isnan(high) else high
            held = low <= level <= top if level else d.verdict in ("healthy", "inconclusive")
            snr = d.gear.findings[0].snr_db  # the reference line's, over its floor [dB]
            print(f"{label:20} {level:5.2f} {reading:9} {d.gear.reference_line:5} {snr:7.1f} {d.verdict[:24]:24} "
                  f"{d.severity_estimate:8.3f}  [{low:.3f}, {high:.3f}]  {'yes' if held else 'NO'}", flush=True)


if __name__ == "__main__":
    main()
