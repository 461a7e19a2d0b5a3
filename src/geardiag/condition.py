"""A record and its speed reference -> the record in the rotor-angle domain where the speed varies.

The second stage of the diagnosis (docs/architecture.md): after the signal is checked and
before its spectrum is read. A fault comb is a set of lines locked to a shaft, at fixed
orders of its rotation; at constant speed they are fixed frequencies and the spectrum in Hz
reads them. While the speed varies by delta = (f_max - f_min) / f_mean over the record, a
line at f sweeps f delta, and above :func:`geardiag.analysis.order.order_domain_threshold`
(delta* = resolution / top line: 0.28 % for the reference drivetrain's sun comb) the
spectrum in Hz smears them. Then the record is resampled at constant steps of the rotor's
angle (computed order tracking, :func:`geardiag.analysis.order.angular_resample`) and given
the sample rate samples_per_rev x f_mean: the record as it would be at its mean speed,
every locked line back on one frequency. Everything after this stage (spectrum, comb,
model reference at the mean speed, verdict) is unchanged.

The rotor angle comes from, in this order of preference:

- a tachometer (:class:`Tacho`): its rising edges (:func:`~geardiag.analysis.order.pulse_times`),
  pulse j at shaft angle j / pulses_per_rev, a cubic spline between pulses
  (:func:`~geardiag.analysis.order.shaft_angle`), divided by the shaft's speed ratio to the rotor;
- a given constant speed (``rotor_hz``): the time domain, nothing resampled;
- the signal itself: its rotor speed read off the mesh lines (done by the caller), and the
  angle from the phase of a mesh line (:func:`tracked_rotor_angle`, a band of +/- ``track``
  around it, TRACKING_BAND to start with).

Samples outside the first and last tachometer pulse have no known angle and are dropped.
"""

from __future__ import annotations

import math
import re
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from geardiag.analysis import indicators, peaks
from geardiag.analysis.order import angular_resample, demodulated_angle, pulse_times, shaft_angle
from geardiag.analysis.spectra import amplitude_spectrum
from geardiag.analysis.speed import SpeedWarning, estimate_rotor_speed
from geardiag.errors import SignalError
from geardiag.frequencies import characteristic_frequencies
from geardiag.io.signals import FORMATS, Signal, dataset_channel, netcdf_channels, read_signal
from geardiag.params import Drivetrain

__all__ = ["TRACKING_BAND", "MAX_TRACKING_BAND", "TRACKING_ORDERS", "Tacho", "parse_tacho_spec", "read_tacho",
           "Conditioned", "tacho_rotor_angle", "tracked_rotor_angle", "follow_mesh_line", "confirm_tracked",
           "check_speed_reference",
           "mesh_coherence", "band_clipped", "angle_speed_range", "angle_speed", "speed_samples", "to_angle_domain",
           "channels_in_angle_domain", "RING_MAX_VARIATION", "check_ring_reading", "condition"]

TRACKING_BAND = 0.02
"""Half width of the band around a tracked mesh line, relative to its frequency (holds a 2 % speed change);
the diagnosis widens it to the speed's measured excursion (:func:`geardiag.diagnose.run.conditioned_record`)."""
MAX_TRACKING_BAND = 0.3
"""Widest half width of a tracked mesh line's band, relative to its frequency: the band of the line's sweep,
f (1 +/- 0.3), stays below its second harmonic's, 2 f (1 -/+ 0.3)."""
TRACKING_ORDERS = 0.5
"""A mesh line's phase is smoothed to this many rotor orders: speed changes up to one cycle per two revolutions
are tracked. (0.1 order smoothed away a +/- 3 % ramp over a 50 s record at 0.3 Hz, whose curvature lies at a
few hundredths of a hertz: tracked variation 3.8 % against 5.9 %, angle error 0.058 rad RMS; at 0.5 order 6.2 %
and 0.0054 rad, kumar-roy-2022 sun-planet_1 force at 10 dB.)"""


@dataclass(frozen=True, slots=True)
class Tacho:
    """A tachometer record: its pulse train ``signal``, on ``shaft`` [a shaft of the drivetrain], ``pulses_per_rev``.

    ``phase``: the pulse train of a once-per-revolution mark on the rotor, for a tachometer on
    another shaft (or with more pulses): the fine tachometer gives the angle's course, the mark
    its origin (:func:`tacho_rotor_angle`), which a ring accelerometer's windowed averages need.
    """

    signal: Signal
    shaft: str
    pulses_per_rev: int = 1
    phase: Signal | None = None

    def __post_init__(self):
        ppr = self.pulses_per_rev
        if not (isinstance(ppr, (int, np.integer)) and not isinstance(ppr, bool) and ppr >= 1):
            raise SignalError("tacho_ppr", ppr, "must be an integer >= 1")

    @property
    def label(self) -> str:
        """How the angle was found, for the reasons of a result."""
        phase = "" if self.phase is None else f", its origin from the rotor's once-per-revolution {self.phase.name}"
        return f"tachometer {self.signal.name} on {self.shaft}, {self.pulses_per_rev} pulse(s)/rev{phase}"

    @property
    def knows_origin(self) -> bool:
        """Whether the angle's origin is the rotor's mark: a once-per-revolution rotor tachometer, or a phase mark."""
        return self.phase is not None or (self.shaft == "rotor" and self.pulses_per_rev == 1)

    @property
    def spec(self) -> str:
        """The tachometer as the model grid reads its own (:func:`geardiag.features.summarise`): SHAFT/PPR[+rotor]."""
        return f"{self.shaft}/{self.pulses_per_rev}" + ("+rotor" if self.phase is not None else "")


def parse_tacho_spec(spec: str) -> tuple[str, int, bool]:
    """(shaft, pulses per revolution, whether the rotor's mark gives the origin) of a :attr:`Tacho.spec`."""
    shaft, _, rest = str(spec).partition("/")
    ppr, _, phase = rest.partition("+")
    if not shaft or not ppr.isdigit() or phase not in ("", "rotor"):
        raise SignalError("tacho", spec, "must read SHAFT/PULSES_PER_REV, optionally +rotor (e.g. generator/60+rotor)")
    return shaft, int(ppr), bool(phase)


def read_tacho(path, channel: str, *, shaft: str | None = None, pulses_per_rev: int | None = None,
               sample_rate: float | None = None) -> Tacho:
    """The tachometer ``channel`` of the file ``path`` (any format :func:`geardiag.io.signals.read_signal` reads).

    A geardiag NetCDF channel ``tacho:SHAFT`` says its shaft and its pulses per revolution
    (the ``pulses_per_rev`` coordinate); any other channel (a CSV or TDMS column) needs both
    ``shaft`` and ``pulses_per_rev``. A value given that contradicts the file raises.
    """
    netcdf = FORMATS.get(Path(str(path)).suffix.lower()) == "netcdf"
    try:
        signal = read_signal(path, channel, sample_rate=sample_rate)
    except SignalError as exc:  # the tachometer's channel, named as such: a NetCDF's tachometers listed
        if exc.field != "channel":
            raise
        if netcdf:
            tachos = [c for c in netcdf_channels(path) if c.startswith("tacho:")]
            raise SignalError("tacho", channel, f"is not in {Path(str(path)).name}; its tachometers: "
                              f"{', '.join(tachos) or 'none'}") from None
        raise SignalError("tacho", channel, exc.expected) from None
    stored_shaft, stored_ppr = None, None
    parts = str(channel).split(":")
    if len(parts) == 2 and parts[0] == "tacho" and netcdf:
        import xarray as xr

        with xr.open_dataset(path) as ds:
            if "pulses_per_rev" in ds.coords:
                stored_shaft = parts[1]
                stored_ppr = int(ds["pulses_per_rev"].sel(tacho_shaft=parts[1]).values)
    for name, given, stored in (("tacho_shaft", shaft, stored_shaft), ("tacho_ppr", pulses_per_rev, stored_ppr)):
        if given is None and stored is None:
            raise SignalError(name, None, f"must be given for the tachometer {channel!r}: the file does not say it")
        if given is not None and stored is not None and given != stored:
            raise SignalError(name, given, f"contradicts {Path(str(path)).name}, whose {channel} says {stored}")
    return Tacho(signal, shaft if shaft is not None else stored_shaft,
                 pulses_per_rev if pulses_per_rev is not None else stored_ppr)


@dataclass(frozen=True, slots=True, eq=False)
class Conditioned:
    """The record the spectrum is read from, and how it was made.

    ``signal``: the record itself (``domain`` "time") or resampled at constant rotor-angle
    steps with the sample rate samples_per_rev x ``rotor_hz`` ("order"). ``rotor_hz``: the
    mean rotor speed [Hz] when a speed reference gave it, else None (the caller estimates
    it). ``variation``: the rotor speed's (max - min) / mean over the record [-] (NaN when
    no angle was found), ``threshold`` the variation above which the order domain is used,
    ``source`` how the angle was found; ``speed_range``, in the order domain, the lowest and
    highest speed over the mean (over quarter-revolution cells), which sweeps a line that does
    not turn with the shafts over a band (:meth:`geardiag.frequencies.Line.swept`);
    ``history``, in the order domain, the rotor speed in time (:func:`speed_samples`: times
    [s] from the record's first resampled sample, speeds [Hz]), which the model grid follows.
    """

    signal: Signal
    rotor_hz: float | None
    domain: str
    variation: float
    threshold: float
    source: str
    speed_range: tuple[float, float] = (1.0, 1.0)
    history: tuple[np.ndarray, np.ndarray] | None = None

    def as_dict(self) -> dict:
        """The diagnosis JSON's ``domain``."""
        return {"domain": self.domain, "speed_variation": None if math.isnan(self.variation) else self.variation,
                "speed_range": list(self.speed_range), "threshold": self.threshold, "speed_reference": self.source}

    @property
    def note(self) -> str:
        """One line for the result's reasons."""
        if math.isnan(self.variation):
            return f"time domain ({self.source})"
        how = ("resampled to constant rotor angle (order domain)" if self.domain == "order"
               else "spectrum in Hz (time domain)")
        return (f"{how}: rotor speed varies {100 * self.variation:.3g} % over the record (order domain above "
                f"{100 * self.threshold:.2g} %), angle from the {self.source}")


def _rotor_ratio(drivetrain: Drivetrain, shaft: str) -> float:
    """The speed of ``shaft`` per unit rotor speed [-]; an unknown shaft raises, naming the choices."""
    ratios = {"rotor": 1.0, **characteristic_frequencies(drivetrain, 1.0).shaft_hz}  # the input turns at rotor speed
    planet = re.fullmatch(r"(planet\d*)_\d+", shaft)
    if planet and planet.group(1) in ratios:  # one planet of a stage spins as every planet of it
        return float(ratios[planet.group(1)])
    if shaft not in ratios:
        raise SignalError("tacho_shaft", shaft, f"must be a shaft of {drivetrain.name}: {', '.join(ratios)}")
    return float(ratios[shaft])


def tacho_rotor_angle(signal: Signal, tacho: Tacho, drivetrain: Drivetrain) -> np.ndarray:
    """The rotor angle [rev] at each sample of ``signal`` from ``tacho`` (NaN outside its first and last pulse).

    The tachometer may have its own sample rate and start; its pulse times are taken on
    the signal's time axis. Pulse 0 is rotor angle 0; with the rotor's once-per-revolution
    mark (``tacho.phase``) the angle is offset instead so that the marks fall at whole
    revolutions (the circular mean of the angle at the marks), the carrier's origin kept.
    """
    ratio = _rotor_ratio(drivetrain, tacho.shaft)
    pulses = pulse_times(tacho.signal.samples, tacho.signal.sample_rate) + (tacho.signal.start - signal.start)
    if pulses.size < 4:
        raise SignalError(f"{tacho.signal.name}", f"{pulses.size} pulses",
                          "needs at least 4 pulses over the record to give an angle (a longer record, or a "
                          "tachometer with more pulses per revolution)")
    if pulses[-1] < 0 or pulses[0] > signal.duration:
        raise SignalError(f"{tacho.signal.name}", f"pulses at {pulses[0] + signal.start:.6g}-"
                          f"{pulses[-1] + signal.start:.6g} s",
                          f"do not overlap the record ({signal.start:.6g}-{signal.start + signal.duration:.6g} s)")
    shaft = shaft_angle(signal.samples.size, signal.sample_rate, tacho_times=pulses,
                        pulses_per_rev=int(tacho.pulses_per_rev))
    angle = shaft / abs(ratio)  # a pickup counts marks, not the direction they pass in
    if tacho.phase is None:
        return angle
    marks = pulse_times(tacho.phase.samples, tacho.phase.sample_rate) + (tacho.phase.start - signal.start)
    at = np.interp(marks, np.arange(angle.size) / signal.sample_rate, angle, left=math.nan, right=math.nan)
    at = at[np.isfinite(at)]
    if at.size < 1:
        raise SignalError(f"{tacho.phase.name}", f"{marks.size} marks",
                          f"none within the pulses of {tacho.signal.name}: the rotor's mark must pass during the "
                          "record")
    offset = -math.atan2(np.mean(np.sin(2 * math.pi * at)), np.mean(np.cos(2 * math.pi * at))) / (2 * math.pi)
    return angle + offset  # the marks at whole revolutions (their circular mean)


def tracked_rotor_angle(signal: Signal, drivetrain: Drivetrain, rotor_hz: float, track: float,
                        stage: str = "stage1") -> np.ndarray:
    """The rotor angle [rev] from the phase of ``stage``'s mesh line near ``rotor_hz``, in a band of +/- ``track``.

    No tachometer: the mesh line is a component locked to the rotor at the mesh order, so
    its phase is the angle (:func:`~geardiag.analysis.order.demodulated_angle`), smoothed to
    :data:`TRACKING_ORDERS` orders. ``track`` must cover the speed's excursion.
    """
    order = characteristic_frequencies(drivetrain, 1.0).mesh_hz[stage]
    centre = order * rotor_hz
    return demodulated_angle(signal.samples, signal.sample_rate, order,
                             (centre * (1 - track), centre * (1 + track)), bandwidth_orders=TRACKING_ORDERS)


def follow_mesh_line(signal: Signal, drivetrain: Drivetrain, rotor_hz: float, stage: str = "stage1",
                     passes: int = 6) -> tuple[np.ndarray, float]:
    """The rotor angle [rev] tracked from ``stage``'s mesh line starting near ``rotor_hz``, and the band used.

    The line is tracked (:func:`tracked_rotor_angle`) in a band that settles on the sweep
    (:func:`_settled`) from +/- TRACKING_BAND about ``rotor_hz``; if that band had to grow (the
    speed varies), also from +/- MAX_TRACKING_BAND about ``rotor_hz`` x 1, 1 - MAX_TRACKING_BAND / 2
    and 1 + MAX_TRACKING_BAND / 2 (the estimate may sit at either end of the sweep). At a steady
    speed the first is kept: the line nearest the estimate (a real record holds many lines a
    wide band can settle on: a SpectraQuest accelerometer at 30 Hz, from the widest band, gave
    36.5 Hz). Otherwise the angle kept is the one that makes the lines it was not tracked on
    most coherent (:func:`_confirmation`: the other stages' mesh lines and the tracked line's
    2nd and 3rd harmonics; the right angle puts each on its order). Not the tracked line
    itself: any angle tracked on a line makes that line coherent (on the spur rig's cracked
    gear the +/- 30 % start locked onto the 501 Hz mode's ringing, which made "the mesh line"
    five times as coherent as the true angle did).

    Settling: the band is re-centred on the middle of the tracked speed range, (lowest +
    highest) / 2, and set to 0.75 x the range over that middle + TRACKING_BAND (half the
    excursion, with room), or half again wider while the tracked speed reaches the band's edge
    taper (its outer fifth: the line is clipped there, so the tracked range under-reads the
    true one), at most MAX_TRACKING_BAND, until neither moves, ``passes`` times at most. The
    middle, not the mean: a wind's speed spends most of its time below its gusts
    (kumar-roy-2022's TI 0.1 wind, 10 dB: a band about the mean left the gusts' top in its
    taper, the phase slipped 0.19 rev in 5 s and the mean came out 1.5 % low; now 0.001 rev
    RMS and the mean to 1e-4).

    Why several starts, and why the band also narrows. A band grown from +/- 2 % at one end of a
    fast sweep (where a whole record's spectrum peaks: a sine dwells at its ends) can stall:
    once the line has left the band altogether the tracked speed wanders inside it instead of
    reaching its edge (a +/- 20 % sine started at its top: 0.31-0.36 Hz tracked of 0.24-0.36 Hz,
    4 rad RMS). A band wider than the sweep takes in the line's neighbours (a fault's
    shaft-order sidebands, a mode's sidebands) and slips (the spur rig's +/- 5 % sine at 20 dB
    started at its top: grown to +/- 19.7 %, 0.69 rad RMS; narrowed to +/- 10.8 %, 0.009 rad).
    SignalError when the line cannot be tracked from any start.
    """
    candidates, failure = [], None
    try:
        candidates.append(_settled(signal, drivetrain, stage, rotor_hz, TRACKING_BAND, passes))
    except SignalError as e:
        failure = e
    if candidates and candidates[0][1] <= 1.05 * TRACKING_BAND:  # a steady speed: the line nearest the estimate
        return candidates[0]
    for k in (0, -1, 1):
        try:
            candidates.append(_settled(signal, drivetrain, stage, rotor_hz * (1 + k * MAX_TRACKING_BAND / 2),
                                       MAX_TRACKING_BAND, passes))
        except SignalError as e:
            failure = failure or e
    if not candidates:
        raise failure
    return max(candidates, key=lambda c: _confirmation(signal, drivetrain, stage, c[0]))


def _confirmation(signal: Signal, drivetrain: Drivetrain, stage: str, angle: np.ndarray) -> float:
    """How coherent ``angle`` makes the lines it was not tracked on (a sum of :func:`mesh_coherence`).

    The lines: the other stages' mesh lines and the tracked one's 2nd and 3rd harmonics.

    Not the tracked line itself: an angle tracked on any line (a mode's ringing, a strong
    sideband) makes that line coherent. Lines above the order-domain Nyquist order of the
    angle's mean speed are left out.
    """
    mesh = characteristic_frequencies(drivetrain, 1.0).mesh_hz
    mean = angle_speed(angle, signal.sample_rate)[0]
    nyquist = signal.sample_rate / (2 * mean)
    orders = [o for st, o in mesh.items() if st != stage] + [h * mesh[stage] for h in (2, 3)]
    return sum(mesh_coherence(signal.samples, angle, o) for o in orders if o < 0.9 * nyquist)


def confirm_tracked(resampled: Signal, drivetrain: Drivetrain, rotor_hz: float, start: str,
                    confirmed_start: bool = False) -> str | None:
    """Refuse a record resampled to a tracked angle unless its mesh lines, now sharp, confirm that angle.

    ``resampled``: the record at constant steps of the tracked rotor angle, at the mean speed
    ``rotor_hz`` [Hz]; ``start``: where the tracking started (named in the error). Every mesh
    line of the record is sharp there if the angle is right: the speed read off them
    (:func:`geardiag.analysis.speed.estimate_rotor_speed` about ``rotor_hz``) must lie within
    TRACKING_BAND of ``rotor_hz``, else SignalError ("rotor speed", one line), and be
    confirmed by the other stages' lines
    (:attr:`~geardiag.analysis.speed.SpeedEstimate.consistent`). The tracked line alone
    proves nothing: the angle tracked on any line makes that line sharp. When they do not
    confirm it: SignalError if the start had no confirmation either (a stretch's estimate);
    else (``confirmed_start``: the other stages confirmed the speed the tracking started from,
    on the whole record) the reason is returned, for a warning: a far stage's line can be lost
    in a channel's noise, as :func:`geardiag.diagnose.run.speed_of` warns. None when confirmed.
    (Unchecked, the record of a +/- 20 % sine sweep under noise was tracked from a whole-record
    estimate at the sweep's edge to 0.252 Hz for a 0.300 Hz mean.)
    """
    ratios = characteristic_frequencies(drivetrain, 1.0).mesh_hz
    tracked = f"{rotor_hz:.6g} Hz (tracked from {start})"
    advice = "give the rotor speed (rotor_hz) or a tachometer"
    try:
        check = estimate_rotor_speed(resampled.samples, resampled.sample_rate, ratios, rotor_hz,
                                     top_hz=0.98 * resampled.sample_rate / 2)
    except SignalError as e:
        raise SignalError("rotor speed", tracked,
                          f"the record resampled to that angle shows no mesh line ({e.expected}); {advice}") from None
    if abs(check.rotor_hz / rotor_hz - 1) >= TRACKING_BAND:
        raise SignalError("rotor speed", tracked, f"the record resampled to that angle puts the mesh lines at "
                          f"{check.rotor_hz:.6g} Hz: the tracked line is not the first stage's mesh line; {advice}")
    if check.consistent:
        return None
    if not confirmed_start:  # one line alone confirms any angle tracked on it: the other stages must show
        raise SignalError("rotor speed", tracked, check.inconsistency())
    return f"rotor speed {tracked}: {check.inconsistency()}"


def check_speed_reference(conditioned: Conditioned, drivetrain: Drivetrain, nominal_hz: float,
                          tacho: Tacho | None = None) -> None:
    """Warn (SpeedWarning) when the mesh lines put the rotor at another speed than the record's speed reference.

    The reference (``conditioned.source``): a tachometer ``tacho``, a given rotor angle or constant speed. A
    wrong pulses per revolution or shaft scales a tachometer's speed by a constant factor, and the record
    resampled to its angle still shows the mesh lines where the true mean speed puts them. When no stage's
    mesh line stands where the reference puts it (a housing accelerometer of two-stage-planetary shows lines
    that make 0.248 Hz consistent for a right tachometer's 0.2017 Hz), the speed the lines give
    (:func:`geardiag.analysis.speed.estimate_rotor_speed` about the reference's, then about ``nominal_hz``),
    if the other stages confirm it, must agree with the reference's within two bins at the first stage's
    mesh line (0.2 % for 40 s of the reference drivetrain at 0.3 Hz; an off-by-one of 60 pulses is 1.7 %;
    a right tachometer agreed within 3e-6 on synthetic records of +/- 0 to 10 % speed). A warning: lines
    lost in noise prove nothing (then nothing is said).
    """
    if conditioned.rotor_hz is None:
        return
    ratios = characteristic_frequencies(drivetrain, 1.0).mesh_hz
    x, fs, claimed = conditioned.signal.samples, conditioned.signal.sample_rate, conditioned.rotor_hz
    spec = amplitude_spectrum(x, fs, window="hann")
    presence = peaks.detection_threshold_db(0.01 / max(spec.frequency.size, 1))  # as the speed estimate's
    if any(indicators.line_level(spec, r * claimed).snr_db >= presence for r in ratios.values()
           if r * claimed < 0.98 * fs / 2):
        return
    tolerance = min(TRACKING_BAND, 2 / (conditioned.signal.duration * claimed * min(ratios.values())))
    advice = ("the tachometer's pulses per revolution (tacho_ppr) and shaft (tacho_shaft)" if tacho is not None
              else "the rotor speed given (rotor_hz)" if math.isnan(conditioned.variation)  # a constant speed's
              else "the rotor angle given with the record")
    for about in (claimed, nominal_hz):
        try:
            lines = estimate_rotor_speed(x, fs, ratios, about, top_hz=0.98 * fs / 2)
        except SignalError:
            continue
        if abs(lines.rotor_hz / claimed - 1) < tolerance:
            return
        if lines.consistent:
            warnings.warn(f"rotor speed {claimed:.6g} Hz from the {conditioned.source}, but the mesh lines of every "
                          f"stage put it at {lines.rotor_hz:.6g} Hz ({claimed / lines.rotor_hz:.3g} times): check "
                          f"{advice}", SpeedWarning, stacklevel=3)
            return


def _settled(signal: Signal, drivetrain: Drivetrain, stage: str, centre: float, band: float,
             passes: int) -> tuple[np.ndarray, float]:
    """The angle tracked from (centre, band), re-centred and re-sized on its own range until it settles."""
    angle = tracked_rotor_angle(signal, drivetrain, centre, band, stage)
    for _ in range(passes):
        _, low, high = angle_speed_range(angle, signal.sample_rate)
        middle = 0.5 * (low + high)
        wanted = 0.75 * (high - low) / middle + TRACKING_BAND
        if band_clipped(low, high, centre, band):
            wanted = max(wanted, 1.5 * band)
        wanted = min(wanted, MAX_TRACKING_BAND)
        if abs(middle - centre) <= 0.1 * band * centre and 0.95 * band <= wanted <= 1.05 * band:
            break
        try:
            angle, centre, band = tracked_rotor_angle(signal, drivetrain, middle, wanted, stage), middle, wanted
        except SignalError:
            break
    return angle, band


def mesh_coherence(x, angle: np.ndarray, order: float) -> float:
    """|mean of x e^(-i 2 pi order theta)| over the samples of known angle theta [rev]: a line's coherent amplitude.

    Half the amplitude of the component of ``x`` locked to ``angle`` at ``order``: largest for
    the angle that component truly follows; an angle that drifts from it by a fraction of a
    cycle of the order spreads the component and lowers this.
    """
    x = np.asarray(x, dtype=float)
    known = np.isfinite(angle)
    return float(np.abs(np.mean((x[known] - x[known].mean()) * np.exp(-2j * math.pi * order * angle[known]))))


def band_clipped(low: float, high: float, centre: float, band: float) -> bool:
    """Whether a tracked speed range [low, high] reaches the outer fifth of the band centre (1 +/- band): its taper."""
    return max(high / centre - 1, 1 - low / centre) > 0.8 * band


def _cells(angle: np.ndarray, fs: float, revolutions_per_cell: float) -> tuple[np.ndarray, np.ndarray, float]:
    """Times [s from the first known sample] of equal angle cells' edges, each cell's speed [rev/s], the mean speed."""
    ok = np.isfinite(angle)
    theta, t = angle[ok], np.flatnonzero(ok) / fs
    t = t - t[0]
    cells = max(2, int((theta[-1] - theta[0]) / revolutions_per_cell))
    edges = np.linspace(theta[0], theta[-1], cells + 1)
    times = np.interp(edges, theta, t)
    return times, np.diff(edges) / np.diff(times), float((theta[-1] - theta[0]) / t[-1])


def angle_speed_range(angle: np.ndarray, fs: float, revolutions_per_cell: float = 0.25) -> tuple[float, float, float]:
    """Mean speed [rev/s] of ``angle`` [rev, at fs Hz; NaN unknown], and its lowest and highest over angle cells."""
    _, speed, mean = _cells(angle, fs, revolutions_per_cell)
    return mean, float(speed.min()), float(speed.max())


def speed_samples(angle: np.ndarray, fs: float, revolutions_per_cell: float = 0.25) -> tuple[np.ndarray, np.ndarray]:
    """The speed history of ``angle`` [rev, at fs Hz; NaN unknown]: times [s] and speeds [rev/s].

    Each cell of ``revolutions_per_cell`` gives its mean speed at its middle time (second order
    in the cell's duration); the speeds at the first and last known sample are extrapolated
    linearly from the two cells at each end (exact on a ramp), so the history spans the whole
    record (time 0 is the first sample with a known angle) and starts at the speed the record
    starts at, not at its first cell's mean (a model grid that follows it starts there:
    :func:`geardiag.diagnose.grid.record_profile`).
    """
    times, speed, _ = _cells(angle, fs, revolutions_per_cell)
    middle = 0.5 * (times[:-1] + times[1:])
    slope = np.diff(speed) / np.diff(middle)
    first = speed[0] - slope[0] * middle[0]
    last = speed[-1] + slope[-1] * (times[-1] - middle[-1])
    return np.concatenate([[0.0], middle, [times[-1]]]), np.concatenate([[first], speed, [last]])


def angle_speed(angle: np.ndarray, fs: float, revolutions_per_cell: float = 0.25) -> tuple[float, float]:
    """Mean speed [rev/s] of ``angle`` [rev, at fs Hz; NaN unknown], and its (max - min) / mean over angle cells."""
    mean, low, high = angle_speed_range(angle, fs, revolutions_per_cell)
    return mean, (high - low) / mean


def to_angle_domain(signal: Signal, angle: np.ndarray, rotor_hz: float) -> Signal:
    """``signal`` resampled at constant rotor-angle steps, with the sample rate it has at ``rotor_hz``.

    Samples per revolution: fs over the slowest speed, rounded up, so no frequency of the
    record is lost at the slowest speed. The first sample is at the first known angle (not
    the first whole revolution: a short record would lose up to a revolution); ``start`` is
    that angle over ``rotor_hz`` [s], the time it would have at the mean speed, so the rotor
    angle of sample k stays start x rotor_hz + k / samples_per_rev.
    """
    ok = np.isfinite(angle)
    slowest = float(np.min(np.diff(angle[ok]))) * signal.sample_rate  # [rev/s]
    per_rev = math.ceil(signal.sample_rate / slowest - 1e-9)
    first = float(angle[ok][0])
    shift = math.ceil(first) - first  # angular_resample starts at a whole revolution: put the first angle on one
    y = angular_resample(signal.samples, angle + shift, per_rev)
    return Signal(y, per_rev * rotor_hz, signal.name, signal.unit, signal.source, first / rotor_hz)


def channels_in_angle_domain(ds, signals: dict, rates: dict, tacho: str | None = None,
                             drivetrain: Drivetrain | None = None) -> tuple[dict, dict, dict, float]:
    """A simulation's ``signals`` (name -> (samples, channels)) at constant rotor angle, at the mean rotor speed.

    ``ds`` is a :func:`geardiag.pipeline.simulate` result at varying speed: its ``rotor_angle``
    [rev] (the profile's rigid rotation) on ``time``, interpolated onto ``sensor_time`` for
    ``acceleration``. Each channel is resampled by :func:`to_angle_domain`, as a record by its
    tachometer. ``tacho`` (a :attr:`Tacho.spec`, SHAFT/PPR[+rotor], with ``drivetrain``): the
    angle from the simulation's own tachometer ``tacho:SHAFT`` instead (its origin from
    ``tacho:rotor`` with ``+rotor``), as the record it is compared with was read: the angle then
    carries what the record's carries (the shaft's torsional deflection, the spline between
    pulses). ``rates``: each signal's sample rate [Hz]. Returns the signals, their sample rates
    [Hz] and starts [s] at the mean speed, and the mean rotor speed [Hz].
    """
    time = np.asarray(ds["time"].values, dtype=float)
    theta = np.asarray(ds["rotor_angle"].values, dtype=float)
    rotor = float((theta[-1] - theta[0]) / (time[-1] - time[0]))
    reference = None
    if tacho is not None:
        shaft, ppr, phase = parse_tacho_spec(tacho)
        reference = Tacho(dataset_channel(ds, f"tacho:{shaft}"), shaft, ppr,
                          dataset_channel(ds, "tacho:rotor") if phase else None)
    out, out_rates, starts, angles = {}, {}, {}, {}
    for name, values in signals.items():
        axis = "sensor_time" if name == "acceleration" else "time"
        t = np.asarray(ds[axis].values, dtype=float)
        if axis not in angles:  # once per time axis: the forces and the velocities share one
            angles[axis] = (np.interp(t, time, theta, left=math.nan, right=math.nan) if reference is None else
                            tacho_rotor_angle(Signal(values[:, 0], rates[name], name, start=float(t[0])), reference,
                                              drivetrain))
        angle = angles[axis]
        columns = [to_angle_domain(Signal(values[:, k], rates[name], name, start=float(t[0])), angle, rotor)
                   for k in range(values.shape[1])]
        out[name] = np.column_stack([c.samples for c in columns])
        out_rates[name], starts[name] = columns[0].sample_rate, columns[0].start
    return out, out_rates, starts, rotor


RING_MAX_VARIATION = 0.08
"""The most a record's speed may vary, (max - min) / mean, for a ring accelerometer's windowed averages to be judged
in the order domain. Measured (docs/operating.md, 10 dB, a fine tachometer with the rotor's mark): the +/- 3 % sine
and ramp (5.7-6.0 %) read right with no false alarm. Turbulent winds (17-36 %) did not: with the rotor-effective
wind the grid swept as the record was is monotone in the crack, but a TI 0.1 wind's 0.45 read 0.29 [0.17, 0.36]
and its 0.17 healthy [0, 0.07]. (On the point wind, before, the grid was no family and a healthy wind of 14.9 %
was called cracked.) The limit is on the speed, which is what the record shows, and does not make a wind
readable: on the point wind a 21 s stretch within it (5.8 %) read a crack of 0.45 as 0.000 [0, 0.023]."""


def check_ring_reading(conditioned: Conditioned, quantity: str, knows_origin: bool) -> None:
    """SignalError unless a ring accelerometer ``quantity``'s windowed averages may be read off ``conditioned``.

    In the order domain they need the rotor angle's origin (which planet is under the sensor:
    ``knows_origin``, :attr:`Tacho.knows_origin`) and a speed that varies by at most
    RING_MAX_VARIATION. Said before any grid is simulated.
    """
    if conditioned.domain != "order":
        return
    if not knows_origin:
        raise SignalError("tacho", conditioned.source, f"gives no origin of the rotor angle, which {quantity}'s "
                          "windowed averages need at a varying speed (which planet is under the sensor): add the "
                          "rotor's once-per-revolution mark (--phase-tacho, Tacho(phase=...)) or use that mark alone")
    if conditioned.variation > RING_MAX_VARIATION:
        raise SignalError("record", f"speed varying {100 * conditioned.variation:.3g} %",
                          f"is beyond the {100 * RING_MAX_VARIATION:g} % up to which {quantity}'s windowed averages "
                          "are judged at a varying speed (docs/operating.md: a turbulent wind's crack read low there, "
                          "and a steady stretch cut from one did not read right either); diagnose a record of "
                          "a slow drift, or a model channel")


def condition(signal: Signal, drivetrain: Drivetrain, *, resolution_hz: float, top_hz: float,
              tacho: Tacho | None = None, rotor_hz: float | None = None, tracked: np.ndarray | None = None,
              tracked_source: str = "", rotor_angle: np.ndarray | None = None) -> Conditioned:
    """The record the spectrum is read from (module docstring).

    ``resolution_hz`` and ``top_hz``: the finest line spacing the diagnosis resolves and its
    highest line, at the nominal speed; their ratio is the variation threshold
    (:func:`geardiag.analysis.order.order_domain_threshold`, a ratio of frequencies, so the
    same at any speed). ``tacho``: the preferred speed reference; ``rotor_angle``: the rotor
    angle [rev] at each sample, known (an encoder's, or a simulation's), read as a
    tachometer's; ``rotor_hz``: a given constant speed (time domain); ``tracked``: a rotor
    angle [rev] at each sample found from the signal (``tracked_source`` says how). With none
    of them the record stays as it is.
    """
    threshold = resolution_hz / top_hz
    if tacho is not None:
        angle, source = tacho_rotor_angle(signal, tacho, drivetrain), tacho.label
    elif rotor_angle is not None:
        angle, source = np.asarray(rotor_angle, dtype=float), "the rotor angle given with the record"
    elif rotor_hz is not None:
        return Conditioned(signal, float(rotor_hz), "time", math.nan, threshold, "given constant rotor speed")
    elif tracked is not None:
        angle, source = np.asarray(tracked, dtype=float), tracked_source
    else:
        return Conditioned(signal, None, "time", math.nan, threshold, "no speed reference")
    if angle.shape != signal.samples.shape:
        raise SignalError("angle.size", angle.size, f"must match the signal's {signal.samples.size} samples")
    known = np.isfinite(angle)
    if np.count_nonzero(known) < 4 or np.any(np.diff(angle[known]) <= 0):
        raise SignalError(f"{signal.name}: rotor angle", source, "does not increase throughout the record")
    mean, low, high = angle_speed_range(angle, signal.sample_rate)
    variation = (high - low) / mean
    if variation <= threshold:  # a measured angle's mean speed is kept; a tracked one leaves the caller's estimate
        measured = tacho is not None or rotor_angle is not None
        return Conditioned(signal, mean if measured else None, "time", variation, threshold, source)
    return Conditioned(to_angle_domain(signal, angle, mean), mean, "order", variation, threshold, source,
                       (min(low / mean, 1.0), max(high / mean, 1.0)), speed_samples(angle, signal.sample_rate))
