"""A simulation or a record -> its features: the one place that turns signals into numbers to compare.

The features of a fault are read off its comb of lines (:mod:`geardiag.analysis.comb`). A sun
tooth crack meets a given planet once per revolution of the sun *relative to the carrier*, at

.. math:: f_{sc} = f_s - f_c = f_1^m / Z_s,

so a signal tied to one planet (the force of mesh sun-planet_i or ring-planet_i, the speed of
planet_i) repeats its fault pattern at f_sc, while a signal summing every planet (the sun's
speed, the force of a later stage, a later shaft's speed) shows mainly the multiples of the
fault characteristic frequency f_s^d = n f_sc ([1] Eq. (20); [2], [3]). Every line the crack
adds lies on the comb j f_sc (j = 1, 2, ...): the harmonics of f_sc, the harmonics of f_s^d and
the sidebands f_1^m +/- k f_sc and f_1^m +/- k f_s^d, since f_1^m = Z_s f_sc itself is on the
comb (j = Z_s). The same holds for every gear (:func:`gear_combs`): a planet tooth meets the
sun and the ring once per planet revolution relative to the carrier, f_pc = f_m / Z_p; a ring
tooth meets each planet once per carrier revolution, f_c (n f_c summed over the planets); a
parallel-stage gear's tooth meets its mate once per revolution of its shaft ([2], [4]).
:func:`fault_lines` lists the lines of a gear's comb in a quantity.

:func:`summarise` is what :mod:`geardiag.sweep` keeps of each simulated case and what the
diagnosis's model reference grid reads back (:mod:`geardiag.diagnose`), so one cache serves
every channel. Per case it holds

- contact-force statistics per mesh (mean, std, min, max) [N] and the RMS of the
  vibratory velocity per DOF [rad/s];
- for every channel of :func:`geardiag.channels.standard_channels`: the amplitudes and local
  noise floors of the comb j f_sc, j = 1..4 Z_s (every line a sun crack can add, and the mesh
  harmonics j = h Z_s), the fault line ratio over the channel's fault lines (no lines left out,
  relative to the channel's strongest stage mesh line) with its 95 % interval, the amplitude of
  each stage's mesh line f_l^m, the classical metrics (:data:`METRICS`,
  :func:`geardiag.analysis.indicators.gear_metrics`) and the amplitude spectrum up to 350 Hz;
  in an accelerometer over a ring (``acceleration:SENSOR``, sampled at the sensor's rate) the
  sun's and the planets' combs are the orders of their windowed synchronous averages
  (:func:`comb_reading`, up to SYNCHRONOUS_TOP_HZ: more lines than the other channels', which
  are padded with NaN), NaN where the record is too short for the averages;
- optionally the time series themselves (``time_series=True``).

A simulation at a varying speed (one with ``rotor_angle``: a speed profile or a wind) is read
at constant rotor angle at its mean speed, as the diagnosis reads such a record
(:func:`geardiag.condition.channels_in_angle_domain`; attrs ``domain = "order"``,
``rotor_speed_hz`` the mean speed); the force and velocity statistics are of the time record.

Measurement noise (``noise_snr_db``): white Gaussian noise is added to every kept signal
first, each channel its own, with

.. math::
    \\mathrm{SNR} = 20 \\log_{10} \\frac{\\mathrm{RMS}(x - \\bar x)}{\\mathrm{RMS}(\\text{noise})}
    \\;[\\mathrm{dB}],

the signal's AC RMS over the whole band it is sampled in. Most of a shaft velocity's RMS
lies in the kHz modes (sun: 98 % above 150 Hz for the reference), so at a given SNR its
low-frequency lines see much more noise than a contact force's.

The dataset is NetCDF-friendly: numbers and fixed-width strings only, attrs strings or numbers.

References
----------
[1] Kumar R, Roy SK (2022) Model based diagnostic tool for detection of gear tooth crack in
    a wind turbine gearbox under constant load. Int J Syst Assur Eng Manag 13:1337-1352.
[2] Feng Z, Zuo MJ (2012) Vibration signal models for fault diagnosis of planetary
    gearboxes. J Sound Vib 331:4919-4939.
[3] McFadden PD (1994) Window functions for the calculation of the time domain averages of
    the vibration of the individual planet gears and sun gear in an epicyclic gearbox.
    J Vib Acoust 116(2):179-187 (the sun's rotation relative to the carrier).
[4] Randall RB (2011) Vibration-based Condition Monitoring. Wiley, ch. 2 (a local fault on a
    fixed-axis gear modulates its mesh once per revolution of that gear; cited from its
    contents).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import xarray as xr

from geardiag.analysis import indicators, peaks
from geardiag.analysis.comb import CombReading, average_comb, read_comb
from geardiag.analysis.feature import fault_ratio
from geardiag.analysis.planetary import gear_angles, planet_windows, windowed_averages
from geardiag.analysis.spectra import Spectrum, record_length
from geardiag.channels import Quantity, standard_channels
from geardiag.condition import channels_in_angle_domain
from geardiag.errors import SignalError
from geardiag.frequencies import Line, characteristic_frequencies, check_mesh_lines, line_catalogue, stage_names
from geardiag.model.torsional import mean_mesh_stiffness, modes, torsional_model
from geardiag.params import Accelerometer, Case, Drivetrain

__all__ = ["FEATURES_VERSION", "METRICS", "SPECTRUM_TOP_HZ", "MESH_HARMONICS_IN_BAND", "SIDEBAND_ORDERS",
           "GearComb", "gear_combs", "per_planet", "FaultLine", "fault_lines", "mesh_levels", "natural_frequencies",
           "nonfault_catalogue", "labelled_peaks", "add_noise", "summarise", "comb_of", "readable", "ring_sensor",
           "comb_reading", "synchronous_of", "synchronous_shortfall"]

FEATURES_VERSION = "5"
"""Changes whenever the features' content changes; part of each cached case's key (5: the records' end samples)."""
METRICS = ("rms", "kurtosis", "crest_factor", "fm0", "fm4", "na4")
SPECTRUM_TOP_HZ = 350.0
"""Top of the kept spectrum: the paper's highest band (Figs. 12, 15, 18, 23, 26: 100-350 Hz)."""
SNR_DEFINITION = "20 log10(RMS(x - mean x) / RMS(noise)), white Gaussian noise, each channel independent"
MESH_HARMONICS_IN_BAND = 4
"""Fault lines are read below this many first-stage mesh harmonics (up to 4 f1m)."""
SIDEBAND_ORDERS = 3
"""Sidebands h f1m +/- k f_s^d with k = 1..3 count for channels summing all planets."""
SYNCHRONOUS_TOP_HZ = 5000.0
"""A windowed synchronous average's orders are read up to this frequency (or 0.4 of the sample rate).

A housing accelerometer hears a tooth fault where the housing's resonances carry its
impulses, far above 4 f_m (kumar-roy-2022: what a sun crack adds lies mostly at 0.4-2.5 kHz,
its first mesh at 25 Hz); the model chooses which of these orders inform
(:func:`geardiag.analysis.feature.select_lines`)."""


# -- the comb of a fault -----------------------------------------------------------------

@dataclass(frozen=True, slots=True)
class GearComb:
    """The comb of lines a local fault on one gear adds: j x f_rep, j = 1 .. 4 ``teeth``.

    ``repetition_per_rotor_hz`` is f_rep per rotor Hz: how often the faulty tooth meets a
    given mating tooth flank, the rotation of its gear relative to the mesh (the sun
    relative to the carrier f_s - f_c, a planet relative to the carrier f_m / Z_p, a fixed
    ring f_c, a parallel-stage gear its shaft rate; [2], [4]); the stage's mesh frequency is
    the line j = ``teeth``. ``planets``: for a sun or ring, the number of planets whose
    passes a signal summing every planet superposes (so its comb keeps mostly the multiples
    of n, [1] Eq. (20), [2]); 1 for a planet or a parallel gear. ``symbol`` names f_rep in
    labels, ``summed_symbol`` the fault frequency n f_rep of a summed signal, ``mesh_symbol``
    the stage's mesh line. ``summary_name`` is the comb's name in :func:`summarise` datasets
    (every planet of a stage shares its first planet's).
    """

    gear: str
    stage: str
    role: str  # "sun", "planet", "ring" or "parallel"
    teeth: int
    repetition_per_rotor_hz: float
    planets: int
    symbol: str
    summed_symbol: str
    mesh_symbol: str
    summary_name: str = ""

    def __post_init__(self):
        if not self.summary_name:
            object.__setattr__(self, "summary_name", self.gear)

    @property
    def count(self) -> int:
        """Lines read: up to the fourth mesh harmonic."""
        return MESH_HARMONICS_IN_BAND * self.teeth

    def repetition_hz(self, rotor_hz: float) -> float:
        return self.repetition_per_rotor_hz * rotor_hz

    def needed_record(self, rotor_hz: float) -> tuple[float, float]:
        """(resolution [Hz], highest frequency [Hz]) a record needs for this comb.

        The resolution f_rep / 4 keeps four resolution cells (eight Hann bins) between
        neighbouring comb lines, so a line between them (a natural frequency) can be told
        from both; the highest frequency is the top of the comb, 4 f_m.
        """
        f_rep = self.repetition_hz(rotor_hz)
        return f_rep / 4, self.count * f_rep

    def on_planet(self, planet: str) -> GearComb:
        """The same comb for a fault on another planet of the stage (read as ``summary_name``'s, the model's)."""
        return replace(self, gear=planet) if self.role == "planet" else self


def gear_combs(drivetrain: Drivetrain) -> tuple[GearComb, ...]:
    """The comb of every gear a local fault can sit on, in chain order; one planet (the first) per stage.

    Every planet of a stage has the same comb; :meth:`GearComb.on_planet` names another.
    """
    freq = characteristic_frequencies(drivetrain, 1.0)
    tagged = len(drivetrain.planetary) > 1
    out = []
    for parts in drivetrain.layout():
        mesh = f"f{parts.key[5:]}m"
        if parts.planetary:
            stage, tag = parts.stage, parts.key[5:] if tagged else ""
            n = stage.n_planets
            out += [
                GearComb(f"sun{tag}", parts.key, "sun", stage.sun.teeth, freq.shaft_hz[f"sun{tag}_relative"], n,
                         f"f_sc{tag}", f"f_s{tag}^d", mesh),
                GearComb(f"planet{tag}_1", parts.key, "planet", stage.planet.teeth,
                         freq.shaft_hz[f"planet{tag}_relative"], 1, f"f_pc{tag}", f"f_pc{tag}", mesh),
                GearComb(f"ring{tag}", parts.key, "ring", stage.ring.teeth, freq.shaft_hz[f"carrier{tag}"], n,
                         f"f_c{tag}", f"f_r{tag}^d", mesh),
            ]
        else:
            for gear, teeth in ((parts.input, parts.stage.wheel.teeth), (parts.output, parts.stage.pinion.teeth)):
                out.append(GearComb(gear, parts.key, "parallel", teeth, freq.shaft_hz[gear], 1,
                                    f"f_g{gear[4:]}", f"f_g{gear[4:]}", mesh))
    return tuple(out)


@dataclass(frozen=True, slots=True)
class FaultLine:
    """A line the fault adds: comb index ``harmonic`` (frequency = harmonic x f_rep), label, kind."""

    harmonic: int
    frequency_hz: float
    label: str
    kind: str  # "fault" (harmonic of the repetition frequency) or "fault sideband"


def _sideband_label(j: int, teeth: int, step: int, symbol: str, mesh_symbol: str) -> str | None:
    for h in range(1, MESH_HARMONICS_IN_BAND + 1):
        d = j - h * teeth
        if d != 0 and d % step == 0 and abs(d) // step <= SIDEBAND_ORDERS:
            k = abs(d) // step
            mesh = mesh_symbol if h == 1 else f"{h} {mesh_symbol}"
            return f"{mesh} {'+' if d > 0 else '-'} {'' if k == 1 else f'{k} '}{symbol}"
    return None


def ring_sensor(case: Case, quantity: Quantity, comb: GearComb) -> Accelerometer | None:
    """The accelerometer ``quantity`` records if it sits over the ring of ``comb``'s planetary stage, else None."""
    if quantity.variable != "acceleration" or comb.role == "parallel":
        return None
    sensor = next((s for s in case.sensors if isinstance(s, Accelerometer) and s.name == quantity.component), None)
    parts = next(p for p in case.drivetrain.layout() if p.key == comb.stage)
    return sensor if sensor is not None and sensor.location in parts.gears else None


def comb_reading(x, fs: float, comb: GearComb, rotor_hz: float, case: Case, quantity: Quantity, *,
                 start: float = 0.0, rotor_rev=None, band_hz: float | None = None, unit: str = "") -> CombReading:
    """``comb`` read in ``x`` [fs Hz], a record of ``quantity`` starting at ``start`` [s].

    A sun's or a planet's comb in an accelerometer over that stage's ring is read in the
    windowed synchronous averages of the gear (:mod:`geardiag.analysis.planetary`: the
    planet-pass modulation of the path divided out; a planet's through the passes of the planet
    ``comb.summary_name``, the one the model summary holds, whichever planet's fault
    ``comb.gear`` names); every other comb in the spectrum
    (:func:`geardiag.analysis.comb.read_comb`). The carrier's angle comes from the rotor's,
    ``rotor_rev`` [rev] at each sample, or ``rotor_hz`` (start + t) at constant speed, with
    the model's convention: planet 1 under the angle 0 (the top) at time 0. The average's
    orders are read up to SYNCHRONOUS_TOP_HZ (at least the comb's 4 f_m).
    """
    sensor = ring_sensor(case, quantity, comb)
    if sensor is None or comb.role not in ("sun", "planet"):
        return read_comb(x, fs, comb.repetition_hz(rotor_hz), comb.count, band_hz=band_hz, unit=unit)
    x = np.asarray(x, dtype=float)
    rotor = rotor_hz * (start + np.arange(x.size) / fs) if rotor_rev is None else np.asarray(rotor_rev, dtype=float)
    parts = next(p for p in case.drivetrain.layout() if p.key == comb.stage)
    stage = parts.stage
    carrier = rotor * characteristic_frequencies(case.drivetrain, 1.0).shaft_hz[parts.input]
    planets = np.asarray(stage.angles) / (2 * math.pi)
    weights = planet_windows(carrier, planets, sensor.angle / (2 * math.pi))
    if comb.role == "planet":  # only the passes of the planet whose comb the summary holds
        own = parts.dofs[1:-1].index(comb.summary_name)
        weights = np.where(np.arange(planets.size)[:, None] == own, weights, 0.0)
    teeth = stage.sun.teeth if comb.role == "sun" else stage.planet.teeth
    angles = gear_angles(carrier, planets, comb.role, stage.ring.teeth, teeth)
    f_rep = comb.repetition_hz(rotor_hz)
    count = max(comb.count, int(min(SYNCHRONOUS_TOP_HZ, 0.4 * fs) / f_rep))
    averages = windowed_averages(x, fs, angles, weights, count)
    return average_comb(averages.averages, f_rep, count, unit=unit)


def _summary_reading(x, fs: float, comb: GearComb, rotor_hz: float, case: Case, quantity: Quantity, start: float,
                     band_hz: float) -> CombReading:
    """:func:`comb_reading` for :func:`summarise`: a windowed average the record is too short for reads NaN.

    (The diagnosis refuses such a record before it simulates a grid: :func:`synchronous_shortfall`.)
    """
    try:
        return comb_reading(x, fs, comb, rotor_hz, case, quantity, start=start, band_hz=band_hz)
    except SignalError:
        if ring_sensor(case, quantity, comb) is None:
            raise
    nan = np.full(comb.count, math.nan)
    empty = Spectrum(np.zeros(1), np.zeros(1), fs, 1, 1, "rectangular")
    return CombReading(comb.repetition_hz(rotor_hz), nan, nan.copy(), nan.copy(), 0, 0, empty, (), synchronous=True)


def synchronous_shortfall(signal_samples, fs: float, comb: GearComb, rotor_hz: float, case: Case,
                          quantity: Quantity, start: float = 0.0) -> str | None:
    """Why a record cannot give ``comb``'s windowed synchronous averages (how long it must be), or None if it can.

    None too for a comb that is not read through a ring sensor's averages (:func:`ring_sensor`).
    """
    if ring_sensor(case, quantity, comb) is None or comb.role not in ("sun", "planet"):
        return None
    try:
        comb_reading(signal_samples, fs, comb, rotor_hz, case, quantity, start=start)
    except SignalError as error:
        return error.expected
    return None


def synchronous_of(reading: CombReading) -> int | None:
    """The number of orders of ``reading`` if it is a synchronous average (:func:`fault_lines`), else None."""
    return reading.amplitude.size if reading.synchronous else None


def per_planet(quantity: Quantity, comb: GearComb, drivetrain: Drivetrain) -> str | None:
    """The planet of ``comb``'s stage that ``quantity`` belongs to (its own mesh force or speed), or None."""
    if comb.role == "parallel":
        return None
    for m in drivetrain.mesh_parts():
        if m.stage == comb.stage and m.kind != "parallel" and quantity.component == m.name:
            return m.second if m.kind == "sun-planet" else m.first
    parts = next(p for p in drivetrain.layout() if p.key == comb.stage)
    return quantity.component if quantity.component in parts.dofs[1:-1] else None


def fault_lines(drivetrain: Drivetrain, rotor_hz: float, quantity: Quantity,
                comb: GearComb | None = None, synchronous_count: int | None = None) -> tuple[FaultLine, ...]:
    """The lines a fault on ``comb``'s gear adds to ``quantity``'s spectrum below 4 f_m (module docstring).

    ``comb`` defaults to the first sun's (the paper's crack). A quantity tied to one planet
    of the comb's stage, or a comb of a planet or a parallel gear: every j f_rep with j not a
    multiple of the mesh index (the mesh harmonics), labelled "j f_rep" or, within 3 of a
    mesh harmonic, "h f_m +/- k f_rep". A sun or ring comb in a quantity summing every
    planet: the harmonics m (n f_rep) ([1] Eq. (20)) and the sidebands h f_m +/- k n f_rep,
    k = 1..3 ([1] Secs. 3-4). Sorted by frequency. ``synchronous_count``: the reading is a
    windowed synchronous average of that many orders (:func:`comb_reading`), which places
    each planet's passes at their own angle of the gear: every order not a mesh harmonic.
    """
    comb = gear_combs(drivetrain)[0] if comb is None else comb
    f_rep = comb.repetition_hz(rotor_hz)
    z, n = comb.teeth, comb.planets
    summed = n > 1 and per_planet(quantity, comb, drivetrain) is None and synchronous_count is None
    lines = []
    for j in range(1, comb.count if synchronous_count is None else synchronous_count + 1):
        if j % z == 0:
            continue
        if not summed:
            label, kind = _sideband_label(j, z, 1, comb.symbol, comb.mesh_symbol), "fault sideband"
            if label is None:
                label, kind = (comb.symbol if j == 1 else f"{j} {comb.symbol}"), "fault"
        elif j % n == 0:
            m = j // n
            label, kind = (comb.summed_symbol if m == 1 else f"{m} {comb.summed_symbol}"), "fault"
        else:
            label = _sideband_label(j, z, n, comb.summed_symbol, comb.mesh_symbol)
            if label is None:
                continue
            kind = "fault sideband"
        lines.append(FaultLine(j, j * f_rep, label, kind))
    return tuple(lines)


def mesh_levels(reading: CombReading, drivetrain: Drivetrain, rotor_hz: float) -> dict[str, indicators.LineLevel]:
    """Level of each stage's mesh line f_l^m (first harmonic) in the reading's spectrum, where it lies inside.

    :func:`geardiag.analysis.indicators.line_level`, the detected peaks kept out of the floor.
    """
    spec = reading.spectrum
    others = [p.frequency for p in reading.peaks]
    out = {}
    for stage, f in characteristic_frequencies(drivetrain, rotor_hz).mesh_hz.items():
        if f + 60 * spec.bin_width >= spec.frequency[-1]:
            continue
        try:
            out[stage] = indicators.line_level(spec, f, exclude=[o for o in others if abs(o - f) > spec.bin_width])
        except SignalError:
            found, amplitude = indicators.line_amplitude(spec, f)
            out[stage] = indicators.LineLevel(f, found, amplitude, math.nan, math.nan)
    return out


# -- the catalogue of other lines -------------------------------------------------------

def natural_frequencies(case: Case) -> np.ndarray:
    """Natural frequencies [Hz] of ``case``'s drivetrain with the mean mesh stiffnesses (rigid mode left out)."""
    model = torsional_model(case.drivetrain, case.operating)
    f = modes(model, mean_mesh_stiffness(case)[0]).frequencies_hz
    return np.asarray(f[f > 0], dtype=float)


def nonfault_catalogue(case: Case, rotor_hz: float, top_hz: float) -> tuple[Line, ...]:
    """The lines of ``case`` below ``top_hz`` that are not a fault's: shaft, mesh, natural, natural sidebands."""
    natural = [float(f) for f in natural_frequencies(case) if f <= top_hz]
    return line_catalogue(case.drivetrain, rotor_hz, natural_hz=natural, include_fault=False, max_hz=top_hz,
                          sidebands=1)


def labelled_peaks(spectrum: Spectrum, case: Case, rotor_hz: float, band: tuple[float, float] | None = None,
                   *, false_alarms: float = peaks.DEFAULT_FALSE_ALARMS) -> tuple[peaks.LabelledPeak, ...]:
    """Peaks of ``spectrum`` (within ``band`` [Hz]) above the floor, labelled from ``case``'s line catalogue.

    The catalogue (:func:`geardiag.frequencies.line_catalogue`) holds the shaft, mesh and
    sun-fault lines at ``rotor_hz``, the natural frequencies below the band's top and the
    sidebands of [1] Sec. 4; :func:`geardiag.analysis.peaks.identify_peaks` finds and
    names the peaks, the relative tolerance 1e-3 allowing for the speed's uncertainty.
    """
    f = spectrum.frequency
    lo, hi = (float(f[0]), float(f[-1])) if band is None else (float(band[0]), float(band[1]))
    if not (lo < hi):
        raise SignalError("band", band, "must be (lo, hi) with lo < hi [Hz]")
    keep = (f >= lo) & (f <= hi)
    if np.count_nonzero(keep) < 8:
        raise SignalError("band", band, f"holds fewer than 8 spectrum points; the spectrum covers {f[0]:g} to "
                          f"{f[-1]:g} Hz with {spectrum.spacing:g} Hz spacing")
    part = Spectrum(f[keep], spectrum.amplitude[keep], spectrum.sample_rate, spectrum.segment_length,
                    spectrum.segments, spectrum.window, spectrum.unit, spectrum.axis)
    check_mesh_lines(case.drivetrain, rotor_hz, spectrum.spacing, spectrum.sample_rate)
    natural = [float(v) for v in natural_frequencies(case) if v <= hi]
    catalogue = line_catalogue(case.drivetrain, rotor_hz, natural_hz=natural, max_hz=max(hi, 1e-3) * 1.01)
    return peaks.identify_peaks(part, catalogue, false_alarms=false_alarms, relative_tolerance=1e-3)


# -- the features of a simulated case ------------------------------------------------------

def add_noise(x, snr_db: float, rng: np.random.Generator) -> np.ndarray:
    """``x`` plus white Gaussian noise at ``snr_db`` = 20 log10(RMS(x - mean) / RMS(noise)) [dB]."""
    if not (isinstance(snr_db, (int, float)) and math.isfinite(snr_db)):
        raise SignalError("noise_snr_db", snr_db, "must be a finite number of dB")
    if not isinstance(rng, np.random.Generator):
        raise SignalError("rng", rng, "must be a numpy Generator (numpy.random.default_rng(seed)) when noise is added")
    x = np.asarray(x, dtype=float)
    sigma = float(np.std(x)) / 10 ** (snr_db / 20)
    return x + rng.normal(0.0, sigma, size=x.shape)


def summarise(ds: xr.Dataset, case: Case, noise_snr_db: float | None = None, rng: np.random.Generator | None = None,
              time_series: bool = False, tacho: str | None = None) -> xr.Dataset:
    """Compact dataset of one simulated case (module docstring).

    Parameters
    ----------
    ds : xarray.Dataset
        A result of :func:`geardiag.pipeline.simulate` (``contact_force`` and/or ``velocity``).
    case : Case
        The case ``ds`` was simulated from (drivetrain, rotor speed, faults).
    noise_snr_db : float, optional
        Add white Gaussian noise at this SNR [dB] to every signal first (module docstring).
    rng : numpy.random.Generator
        Source of the noise; required with ``noise_snr_db``.
    time_series : bool
        Keep the (noisy) ``contact_force`` and ``velocity`` time series.
    tacho : str, optional
        Read a varying-speed case at its own tachometer's angle (:attr:`geardiag.condition.Tacho.spec`).

    Returns
    -------
    xarray.Dataset
        Dims ``mesh``, ``dof``, ``channel``, ``comb`` (one per gear of :func:`gear_combs`),
        ``line`` (every comb's lines one after the other: coordinates ``line_comb``, the
        gear, ``line_harmonic``, its index j, and ``line_frequency`` [Hz]), ``stage``,
        ``spectrum_frequency`` and, with ``time_series``, ``time``.
    """
    if noise_snr_db is not None and rng is None:
        raise SignalError("rng", None, "must be a numpy Generator (numpy.random.default_rng(seed)) when noise is added")
    time = np.asarray(ds["time"].values, dtype=float)
    if time.size < 3:
        raise SignalError("time", time.size, "needs at least 3 samples")
    fs = 1.0 / float(np.median(np.diff(time)))
    signals: dict[str, np.ndarray] = {}
    for name in ("contact_force", "velocity", "acceleration"):
        if name in ds:
            values = np.array(ds[name].values, dtype=float)
            if noise_snr_db is not None:
                values = np.stack([add_noise(values[:, k], noise_snr_db, rng) for k in range(values.shape[1])], axis=1)
            signals[name] = values
    rates = {"contact_force": fs, "velocity": fs}
    if "acceleration" in signals:
        rates["acceleration"] = float(ds.attrs["sensor_sample_rate_hz"])

    drivetrain = case.drivetrain
    rotor = case.operating.rotor_speed
    data: dict = {}
    coords: dict = {}
    if "contact_force" in signals:
        f = signals["contact_force"]
        coords["mesh"] = [str(m) for m in ds.mesh.values]
        for stat, fn in (("mean", np.mean), ("std", np.std), ("min", np.min), ("max", np.max)):
            data[f"contact_force_{stat}"] = ("mesh", fn(f, axis=0), {"units": "N"})
    if "velocity" in signals:
        v = signals["velocity"]
        coords["dof"] = [str(d) for d in ds.dof.values]
        data["velocity_rms"] = ("dof", np.sqrt(np.mean(v**2, axis=0)),
                                {"units": "rad/s", "long_name": "RMS of the vibratory velocity about nominal"})

    analysed = signals  # what the features are read from: at constant rotor angle when the speed varies
    starts = {name: float(ds["sensor_time"].values[0] if name == "acceleration" else time[0]) for name in signals}
    domain = "time"
    if "rotor_angle" in ds:  # a varying speed: read at constant rotor angle, as the diagnosis reads such a record
        analysed, resampled, starts, rotor = channels_in_angle_domain(ds, signals, rates, tacho, drivetrain)
        rates, domain = rates | resampled, "order"
        fs = next((resampled[n] for n in ("contact_force", "velocity") if n in resampled), fs)
    duration = next((analysed[n].shape[0] for n in ("contact_force", "velocity") if n in analysed), time.size) / fs
    combs = [c for c in gear_combs(drivetrain)  # every comb read_comb can read: 3 periods, below fs/2
             if duration * c.repetition_hz(rotor) >= 3 and fs > 2 * c.needed_record(rotor)[1]]
    primary = combs[0] if combs else None
    stages = list(stage_names(drivetrain))
    band = min(SPECTRUM_TOP_HZ, 0.999 * fs / 2)
    channels, rows = [], []
    for name in standard_channels(drivetrain, case.sensors):
        variable, component = name.split(":")
        if variable not in analysed or primary is None:
            continue
        dim = {"contact_force": "mesh", "velocity": "dof", "acceleration": "sensor"}[variable]
        x = np.ascontiguousarray(analysed[variable][:, [str(v) for v in ds[dim].values].index(component)])
        x_fs = rates[variable]
        quantity = Quantity(variable, component)
        start = starts[variable]
        readings = [_summary_reading(x, x_fs, c, rotor, case, quantity, start, band) for c in combs]
        plain = next((r for r in readings if not r.synchronous), None)  # the channel's Hann spectrum
        if plain is None:
            plain = read_comb(x, x_fs, primary.repetition_hz(rotor), primary.count, band_hz=band)
        meshes = mesh_levels(plain, drivetrain, rotor)
        mesh_amplitude = [meshes[st].amplitude if st in meshes else math.nan for st in stages]
        reference = float(np.nanmax(mesh_amplitude)) if np.any(np.isfinite(mesh_amplitude)) else math.nan
        ratios = []
        for c, r in zip(combs, readings):
            used = np.array([ln.harmonic for ln in fault_lines(drivetrain, rotor, quantity, c, synchronous_of(r))],
                            dtype=int) - 1
            ratios.append(fault_ratio(r.amplitude[used], r.floor[used], reference, r.floor_points)
                          if used.size and np.all(np.isfinite(r.amplitude[used])) and reference > 0 else None)
        metrics = indicators.gear_metrics(x, x_fs, primary.repetition_hz(rotor), primary.teeth)
        channels.append(name)
        rows.append((readings, ratios, metrics, mesh_amplitude, plain.spectrum))
    if channels:
        spectrum = rows[0][4]
        top = spectrum.frequency <= band
        counts = [max(rs[i].amplitude.size for rs, *_ in rows) for i in range(len(combs))]  # a synchronous reading has more

        def padded(values, i):
            return np.concatenate([values, np.full(counts[i] - values.size, math.nan)])

        line_comb = [c.gear for c, n in zip(combs, counts) for _ in range(n)]
        line_harmonic = [j for n in counts for j in range(1, n + 1)]
        line_frequency = [j * c.repetition_hz(rotor) for c, n in zip(combs, counts) for j in range(1, n + 1)]
        coords.update(channel=channels, comb=[c.gear for c in combs], stage=stages,
                      line_comb=("line", line_comb), line_harmonic=("line", line_harmonic),
                      line_frequency=("line", line_frequency, {"units": "Hz"}),
                      spectrum_frequency=("spectrum_frequency", spectrum.frequency[top], {"units": "Hz"}))
        data["line_amplitude"] = (("channel", "line"),
                                  np.array([np.concatenate([padded(r.amplitude, i) for i, r in enumerate(rs)])
                                            for rs, *_ in rows]),
                                  {"long_name": "amplitude of the comb line j f_rep (Hann, whole periods of f_rep)"})
        data["line_floor"] = (("channel", "line"),
                              np.array([np.concatenate([padded(r.floor, i) for i, r in enumerate(rs)])
                                        for rs, *_ in rows]),
                              {"long_name": "local noise floor (median) at the comb line"})
        data["floor_points"] = (("channel", "comb"),
                                np.array([[r.floor_points for r in rs] for rs, *_ in rows], dtype=float))
        data["mesh_amplitude"] = (("channel", "stage"), np.array([m for _, _, _, m, _ in rows]),
                                  {"long_name": "amplitude of each stage's mesh line f_l^m (NaN outside the band)"})
        for key, index in (("fault_ratio", 0), ("fault_ratio_low", 1), ("fault_ratio_high", 2)):
            data[key] = (("channel", "comb"),
                         np.array([[math.nan if q is None else (q.value, q.low, q.high)[index] for q in qs]
                                   for _, qs, *_ in rows]),
                         {"units": "1",
                          "long_name": "sqrt(sum over the comb's fault lines of A^2 - sigma^2) / A(mesh)"})
        for metric in METRICS:
            data[metric] = ("channel", np.array([m[metric] for _, _, m, _, _ in rows]),
                            {"long_name": f"{metric} on the synchronous average of {primary.gear} (relative)"})
        grid = spectrum.frequency[top]  # a channel sampled at another rate is interpolated onto this grid
        data["spectrum"] = (("channel", "spectrum_frequency"),
                            np.array([np.interp(grid, spec.frequency, spec.amplitude) for *_, spec in rows]),
                            {"long_name": "Hann amplitude spectrum of the analysed record"})
    if time_series:
        coords["time"] = ("time", time, {"units": "s"})
        if "contact_force" in signals:
            data["contact_force"] = (("time", "mesh"), signals["contact_force"], {"units": "N"})
        if "velocity" in signals:
            data["velocity"] = (("time", "dof"), signals["velocity"], {"units": "rad/s"})
        if "acceleration" in signals:
            coords["sensor_time"] = ("sensor_time", np.asarray(ds["sensor_time"].values, dtype=float), {"units": "s"})
            coords["sensor"] = [str(v) for v in ds.sensor.values]
            data["acceleration"] = (("sensor_time", "sensor"), signals["acceleration"], {"units": "m/s^2"})
    fault = case.faults[0] if len(case.faults) == 1 else None
    attrs = {
        "features_version": FEATURES_VERSION,
        "rotor_speed_hz": float(rotor),
        "input_torque_nm": float(case.operating.input_torque),
        "faults": "; ".join(f.label for f in case.faults) or "none",
        "fault_gear": fault.gear if fault else "",
        "fault_kind": fault.kind if fault else "",
        "severity": float(fault.severity) if fault else 0.0,
        "crack_level": float(case.severity("sun", "crack")),
        "sample_rate_hz": float(fs),
        **({"sensor_sample_rate_hz": rates["acceleration"]} if "acceleration" in rates else {}),
        "record_s": float(duration),
        "domain": domain,
        "noise_snr_db": float(noise_snr_db) if noise_snr_db is not None else math.nan,
        "snr_definition": SNR_DEFINITION,
    }
    if channels:
        attrs.update(segment_length=int(spectrum.segment_length), window="hann")
    return xr.Dataset(data, coords=coords, attrs=attrs)


def readable(comb: GearComb, rotor_hz: float, duration: float, fs: float) -> bool:
    """Whether ``duration`` [s] at ``fs`` [Hz] resolves and holds ``comb`` (:meth:`GearComb.needed_record`)."""
    resolution, highest = comb.needed_record(rotor_hz)
    return duration >= record_length(resolution) * (1 - 1e-9) and fs > 2 * highest


def comb_of(summary: xr.Dataset, channel: str, gear: str) -> tuple[np.ndarray, np.ndarray, float]:
    """(amplitude, floor, floor points) of ``gear``'s comb in ``channel`` of a :func:`summarise` dataset."""
    row = summary.sel(channel=channel)
    where = np.asarray(summary.line_comb.values) == gear
    return (np.asarray(row.line_amplitude.values)[where], np.asarray(row.line_floor.values)[where],
            float(row.floor_points.sel(comb=gear).values))
