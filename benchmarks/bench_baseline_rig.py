"""Baseline mode on the spur rig at a +/- 5 % sine of its speed: speed-matched against plain.

    .venv/bin/python benchmarks/bench_baseline_rig.py [--healthy 10] [--snr 20] [--tracked]

The records of ``tests/unit/test_baseline_varspeed.py``: spur-rig (motor 20 Hz, 19/48 pair, 380 Hz
mesh, 501 Hz mode), 6 s after 0.2 s dropped from the static state, 10 kHz, 2 % mesh damping; the
motor's speed follows a +/- 5 % sine of 2 s period with the torque T0 (f / f0)^2. The reference
is healthy at phase 0 (noise seed 100); every test record runs a quarter period later: ``--healthy``
healthy records (noise seeds 1, 2, ...) and gear1 cracks of 0.1, 0.2, 0.3 and 0.5. The
gear1-gear2 force at ``--snr`` dB, each record's angle from its generator tachometer (60
pulses/rev), or tracked from its mesh line (``--tracked``). Each comparison is made twice, on
the same records: speed-matched (:data:`geardiag.baseline.MATCH_SPAN`) and plain (MATCH_SPAN
set to infinity). Printed: the verdict, the gear named, the strongest feature over its
threshold, and the count of healthy records called changed.
"""

from __future__ import annotations

import argparse
import dataclasses
import tempfile
import warnings
from pathlib import Path

import numpy as np


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--healthy", type=int, default=10)
    ap.add_argument("--snr", type=float, default=20.0)
    ap.add_argument("--tracked", action="store_true", help="angle tracked from the mesh line, no tachometer")
    args = ap.parse_args()

    from geardiag import baseline, pipeline
    from geardiag.baseline import comparison
    from geardiag.condition import Tacho
    from geardiag.features import add_noise
    from geardiag.io.config import load_case
    from geardiag.io.profile import write_profile
    from geardiag.io.signals import Signal, dataset_channel
    from geardiag.operating import OperatingProfile
    from geardiag.params import Damping

    rotor_hz, fs, record_s, discard, swing, period = 20.0, 10_000.0, 6.0, 0.2, 0.05, 2.0
    channel = "contact_force:gear1-gear2"
    base = load_case("spur-rig")
    folder = Path(tempfile.mkdtemp(prefix="baseline-rig-"))

    def simulate(phase: float, crack: float):
        t = np.arange(0.0, record_s + 1.0, 0.05)
        speed = rotor_hz * (1 + swing * np.sin(2 * np.pi * t / period + phase))
        path = folder / f"sine-{phase:.3f}.csv"
        write_profile(OperatingProfile(t, speed, base.operating.input_torque * (speed / rotor_hz) ** 2, "sine"), path)
        case = base.with_fault("gear1", "crack", crack) if crack else base
        case = dataclasses.replace(
            case, operating=dataclasses.replace(base.operating, rotor_speed=rotor_hz, speed_profile=str(path)),
            simulation=dataclasses.replace(base.simulation, output_rate=fs, duration=record_s + discard,
                                           discard=discard, initial="static", damping=Damping(mesh_ratio=0.02),
                                           keep=("contact_force", "tacho")))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return pipeline.simulate(case)

    def record(ds, seed):
        clean = dataset_channel(ds, channel)
        signal = Signal(add_noise(clean.samples, args.snr, np.random.default_rng(seed)), fs, clean.name, clean.unit)
        tacho = None if args.tracked else Tacho(dataset_channel(ds, "tacho:generator"), "generator", 60)
        return signal, tacho

    reference, ref_tacho = record(simulate(0.0, 0.0), 100)
    healthy = simulate(np.pi / 2, 0.0)
    rows = [("healthy", 0.0, healthy, seed) for seed in range(1, args.healthy + 1)]
    rows += [(f"gear1 {level:g}", level, simulate(np.pi / 2, level), 1) for level in (0.1, 0.2, 0.3, 0.5)]
    print(f"spur-rig, +/- {100 * swing:g} % sine, {channel} at {args.snr:g} dB, angle "
          f"{'tracked' if args.tracked else 'from the generator tachometer'}; reference healthy at phase 0", flush=True)
    matched, alarms = comparison.MATCH_SPAN, {"speed-matched": 0, "plain": 0}
    for label, level, ds, seed in rows:
        test, tacho = record(ds, seed)
        for mode, span in (("speed-matched", matched), ("plain", float("inf"))):
            comparison.MATCH_SPAN = span
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                result = baseline.compare(test, reference, base, channel, tacho=tacho, reference_tacho=ref_tacho)
            worst = max(result.changes, key=lambda c: c.ratio)
            alarms[mode] += level == 0 and result.verdict == "changed"
            print(f"{label:10} seed {seed:3}  {mode:13} {result.verdict:9} gear {result.fault_gear or '-':6} "
                  f"strongest {worst.name} at {worst.ratio:.2f} of its threshold", flush=True)
        comparison.MATCH_SPAN = matched
    print(f"healthy records called changed: speed-matched {alarms['speed-matched']} of {args.healthy}, "
          f"plain {alarms['plain']} of {args.healthy}")


if __name__ == "__main__":
    main()
