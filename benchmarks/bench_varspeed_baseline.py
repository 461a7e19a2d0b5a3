"""Baseline mode on variable-speed records: healthy pairs unchanged, a sun crack changed, with a tachometer.

    .venv/bin/python benchmarks/bench_varspeed_baseline.py [--duration 122] [--snr 10] [--swing 0.03]

kumar-roy-2022 as built in, from the static state, ``--duration`` s (2 s discarded; 62 s hold 16
rotor revolutions at 0.3 Hz, where 8 segments of 3 need 24, and are refused), at a
+/- ``--swing`` sine of the rotor speed (20 s period) or a -swing -> +swing ramp over the record,
constant input torque (``bench_varspeed_diagnosis.py``'s profiles). The reference is a healthy
record at one operation; each test record is compared with it
(:func:`geardiag.baseline.compare`, both records' rotor angle from their generator
tachometers, 60 pulses/rev): healthy records of the other operation and other noise seeds, then
sun cracks of 0.1 and 0.2. Printed: the verdict, the gear named and the strongest feature shift
over its threshold, for ``contact_force:sun-planet_1`` at ``--snr`` dB. Each comparison is
speed-matched where the reference's segments span :data:`geardiag.baseline.MATCH_SPAN` of speed
and the test's mean speed lies among them; each record is also compared plainly, with the
reference's mean (the comparison before speed matching, MATCH_SPAN set to infinity).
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
from bench_varspeed_diagnosis import _profile  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=122.0)
    ap.add_argument("--snr", type=float, default=10.0)
    ap.add_argument("--swing", type=float, default=0.03)
    ap.add_argument("--quantity", default="contact_force:sun-planet_1")
    args = ap.parse_args()

    from geardiag import baseline, pipeline
    from geardiag.baseline import comparison
    from geardiag.condition import Tacho
    from geardiag.features import add_noise
    from geardiag.io.config import load_case
    from geardiag.io.signals import Signal, dataset_channel
    from geardiag.params import Fault

    folder = Path(tempfile.mkdtemp(prefix="varspeed-baseline-"))
    base = load_case("kumar-roy-2022")
    base = dataclasses.replace(base, simulation=dataclasses.replace(
        base.simulation, duration=args.duration, discard=2.0, initial="static",
        keep=("contact_force", "velocity", "tacho")))
    op = base.operating

    def record(kind, level, seed):
        profile = _profile(folder / f"{kind}.csv", kind, args.duration, op.rotor_speed, op.input_torque, args.swing)
        case = dataclasses.replace(base, operating=dataclasses.replace(op, speed_profile=profile),
                                   faults=(Fault("sun", "crack", level),) if level else ())
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ds = pipeline.simulate(case)
        clean = dataset_channel(ds, args.quantity)
        signal = Signal(add_noise(clean.samples, args.snr, np.random.default_rng(seed)), clean.sample_rate,
                        clean.name, clean.unit, start=clean.start)
        return signal, Tacho(dataset_channel(ds, "tacho:generator"), "generator", 60)

    matched = comparison.MATCH_SPAN
    reference, ref_tacho = record("sine", 0.0, 100)
    print(f"reference: healthy, sine +/- {100 * args.swing:g} %, {args.quantity} at {args.snr:g} dB", flush=True)
    rows = [("sine", 0.0, 1), ("sine", 0.0, 2), ("ramp", 0.0, 3), ("ramp", 0.0, 4), ("sine", 0.1, 5),
            ("ramp", 0.1, 6), ("sine", 0.2, 7), ("ramp", 0.2, 8)]
    for kind, level, seed in rows:
        test, tacho = record(kind, level, seed)
        for span in (matched, float("inf")):
            comparison.MATCH_SPAN = span
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                result = baseline.compare(test, reference, base, args.quantity, tacho=tacho, reference_tacho=ref_tacho)
            worst = max(result.changes, key=lambda c: c.ratio)
            print(f"{kind:5} crack {level:4.2f}: {result.verdict:9} gear {result.fault_gear or '-':8} strongest "
                  f"{worst.name} at {worst.ratio:.2f} of its threshold ({worst.shift:+.3g}, threshold "
                  f"{worst.threshold:.3g}); {'speed-matched' if result.speed_matched else 'plain'}", flush=True)
        comparison.MATCH_SPAN = matched


if __name__ == "__main__":
    main()
