"""How the housing accelerometer's diagnosis at a varying speed depends on the rotor angle it is read with (issue 14).

    .venv/bin/python benchmarks/bench_housing_angle.py [--only sine] [--duration 62] [--snr 10]
        [--folder DIR] [--cache DIR] [--workers 2]

Records: kumar-roy-2022 as built in, ``--duration`` s from the static state (2 s discarded), at the
operation ``--only`` of benchmarks/bench_varspeed_diagnosis.py (sine: +/- 3 % of the rotor speed,
period 20 s, constant input torque; ramp: -3 % -> +3 %); sun crack 0.17, 0.45 and healthy. Each is
diagnosed on ``acceleration:housing`` (judging the sun) against the grid simulated as the record was
(``like_record``: the record's own operation, so the grid's cases are the record's simulation at the
grid's severities and the grid is read at the simulation's own rotor angle), so the only thing that
differs between the rows is the rotor angle the record is read with (``diagnose(rotor_angle=...)``):

- ``simulation``: the simulation's rigid rotation of the profile (``rotor_angle``), the grid's own;
- ``rotor 1 ppr``: the rotor's once-per-revolution tachometer (the cubic spline through its pulses);
- ``generator 60 ppr``: the generator's tachometer over the speed ratio, offset to the rotor
  tachometer's angle (its mean difference: the once-per-revolution mark gives the carrier's origin,
  the fine tachometer its course); it carries the drivetrain's torsional deflection;
- ``... low-passed F Hz``: that angle through a zero-phase 4th-order Butterworth low-pass (padded
  4 s at each end, so it stays increasing);
- ``simulation + E rad``: the simulation's angle plus a smooth error of RMS E [rad] (12 sines of
  random frequency in 0.05-2 Hz), not tied to any shaft.

Printed: each angle's RMS difference from the simulation's [rad of the rotor, the mean removed],
then the verdict, estimate and 95 % interval of each record, noise-free and at ``--snr`` dB.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_varspeed_diagnosis import records  # noqa: E402  (the same records as the diagnosis table)

QUANTITY = "acceleration:housing"


def _record(case, path: Path):
    """The record's housing acceleration, its time axis, the simulation's rotor angle and both tachometers."""
    from geardiag import pipeline
    from geardiag.io.signals import dataset_channel

    if not path.exists():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ds = pipeline.simulate(case)
        acc = dataset_channel(ds, QUANTITY)
        ts = np.asarray(ds["sensor_time"].values)
        rigid = np.interp(ts, np.asarray(ds["time"].values), np.asarray(ds["rotor_angle"].values))
        tachos = {s: dataset_channel(ds, f"tacho:{s}") for s in ("rotor", "generator")}
        np.savez(path, x=acc.samples, fs=acc.sample_rate, start=acc.start, rigid=rigid,
                 **{f"tacho_{s}": t.samples for s, t in tachos.items()},
                 **{f"tacho_{s}_fs": t.sample_rate for s, t in tachos.items()},
                 **{f"tacho_{s}_start": t.start for s, t in tachos.items()})
    return dict(np.load(path))


def angles(rec: dict, case, filters=(2.0, 5.0, 20.0), errors=(1e-4, 3e-4, 1e-3)) -> dict[str, np.ndarray]:
    """Every rotor angle [rev] the record is read with (module docstring), by label."""
    import scipy.signal

    from geardiag.condition import Tacho, tacho_rotor_angle
    from geardiag.io.signals import Signal

    fs = float(rec["fs"])
    signal = Signal(rec["x"], fs, QUANTITY, "m/s^2", start=float(rec["start"]))

    def tacho(shaft, ppr):
        t = Signal(rec[f"tacho_{shaft}"], float(rec[f"tacho_{shaft}_fs"]), f"tacho:{shaft}", "V",
                   start=float(rec[f"tacho_{shaft}_start"]))
        return tacho_rotor_angle(signal, Tacho(t, shaft, ppr), case.drivetrain)

    rigid = rec["rigid"]
    rotor = tacho("rotor", 1)
    gen = tacho("generator", 60)
    ok = np.isfinite(rotor) & np.isfinite(gen)
    gen = np.where(ok, gen + np.mean(rotor[ok] - gen[ok]), np.nan)
    out = {"simulation": np.where(ok, rigid, np.nan), "rotor 1 ppr": np.where(ok, rotor, np.nan),
           "generator 60 ppr": gen}
    for cut in filters:
        sos = scipy.signal.butter(4, cut, fs=fs, output="sos")
        low = np.full(gen.shape, np.nan)
        low[ok] = scipy.signal.sosfiltfilt(sos, gen[ok], padlen=int(4 * fs))
        out[f"generator 60 ppr low-passed {cut:g} Hz"] = low
    t = np.arange(rigid.size) / fs
    rng = np.random.default_rng(5)
    f, phase = rng.uniform(0.05, 2.0, 12), rng.uniform(0, 2 * math.pi, 12)
    smooth = np.sin(2 * math.pi * f[:, None] * t[None, :] + phase[:, None]).sum(axis=0)
    smooth /= smooth.std()
    for e in errors:
        out[f"simulation + {e:g} rad"] = np.where(ok, rigid + smooth * e / (2 * math.pi), np.nan)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", default="sine", choices=("sine", "ramp"))
    ap.add_argument("--duration", type=float, default=62.0)
    ap.add_argument("--snr", type=float, default=10.0)
    ap.add_argument("--folder", default=None, help="where the records and their profiles are kept (reused)")
    ap.add_argument("--cache", default=None, help="the grid cache (default: FOLDER/grid)")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()

    from geardiag.analysis.order import angle_error
    from geardiag.diagnose import diagnose
    from geardiag.features import add_noise
    from geardiag.io.signals import Signal

    folder = Path(args.folder) if args.folder else Path.cwd() / "housing-angle"
    folder.mkdir(parents=True, exist_ok=True)
    cache = Path(args.cache) if args.cache else folder / "grid"
    chosen = [r for r in records(args.duration, folder, 0.03, args.only) if r[1] > 0 or r[2] == 10]
    t0 = time.perf_counter()
    recs = [(level, seed, case, _record(case, folder / f"{args.only}_{level}_{seed}.npz"))
            for _, level, seed, case in chosen]
    print(f"{len(recs)} records ({args.only}, {args.duration:g} s) in {time.perf_counter() - t0:.0f} s", flush=True)
    read = [angles(rec, case) for *_, case, rec in recs]
    print(f"{'angle the record is read with':40} {'vs simulation':>13}  " + "  ".join(
        f"{f'{lv:g}, ' + ('noise-free' if snr is None else f'{args.snr:g} dB'):>30}"
        for snr in (None, args.snr) for lv, *_ in recs), flush=True)
    for label in read[0]:
        cells = []
        for snr in (None, args.snr):
            for (level, seed, case, rec), angle in zip(recs, read):
                x = rec["x"] if snr is None else add_noise(rec["x"], snr, np.random.default_rng(seed))
                signal = Signal(x, float(rec["fs"]), QUANTITY, "m/s^2", start=float(rec["start"]))
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    d = diagnose(signal, case, QUANTITY, rotor_angle=angle[label], gears=("sun",), cache=cache,
                                 workers=args.workers, like_record=True)
                low, high = d.severity_interval
                cells.append(f"{d.verdict.replace('cracked sun tooth', 'cracked')[:12]:>12} {d.severity_estimate:.3f} "
                             f"[{low:.3f}, {high:.3f}]")
        error = angle_error(read[0][label], read[0]["simulation"])
        print(f"{label:40} {error:13.2e}  " + "  ".join(cells), flush=True)


if __name__ == "__main__":
    main()
