"""Stage 1 of a baseline comparison (:mod:`geardiag.baseline`): each record's rotor angle."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from geardiag.analysis.order import demodulated_angle
from geardiag.analysis.speed import SpeedEstimate, estimate_rotor_speed, estimate_rotor_speed_in_parts
from geardiag.condition import (
    TRACKING_BAND,
    Tacho,
    angle_speed,
    angle_speed_range,
    band_clipped,
    confirm_tracked,
    follow_mesh_line,
    tacho_rotor_angle,
    to_angle_domain,
)
from geardiag.errors import SignalError
from geardiag.frequencies import characteristic_frequencies
from geardiag.io.signals import Signal
from geardiag.params import Case
from geardiag.baseline.plans import READ_BAND, TRACKING_ORDERS


# -- 1. angle --------------------------------------------------------------------------------

def rotor_angle(signal: Signal, case: Case, rotor_hz: float | None = None,
                tacho: Tacho | None = None) -> tuple[np.ndarray, SpeedEstimate, str]:
    """The rotor angle [rev] at each sample of ``signal``, the speed and how the angle was found.

    ``tacho`` given: the angle from its pulses (:func:`geardiag.condition.tacho_rotor_angle`,
    NaN outside them), the speed its mean. ``rotor_hz`` given: a constant speed (refused where it puts
    the lowest mesh line beyond :data:`READ_BAND` fs, before anything is resampled). Otherwise
    the speed is read off the mesh lines
    (:func:`geardiag.analysis.speed.estimate_rotor_speed`, searched around the case's
    nominal speed; an estimate the other stages do not confirm is refused; on a record whose
    whole spectrum shows no mesh line, its middle 1/2 ... 1/32:
    :func:`geardiag.analysis.speed.estimate_rotor_speed_in_parts`) and the angle
    tracked from the phase of the strongest mesh line. A confirmed estimate whose line's phase,
    in +/- TRACKING_BAND and smoothed to :data:`TRACKING_ORDERS` orders, keeps inside that
    band's taper is a steady speed and is kept as it is. Otherwise the speed varies more than
    that band holds, and the line is tracked as the model-based diagnosis tracks it
    (:func:`geardiag.condition.follow_mesh_line`: a band settled on the speed's excursion,
    smoothed to :data:`geardiag.condition.TRACKING_ORDERS` orders), refused unless the record
    resampled to that angle shows every stage's line where it puts them
    (:func:`geardiag.condition.confirm_tracked`); the speed is then the tracked angle's mean.
    """
    x, fs = signal.samples, signal.sample_rate
    t = np.arange(x.size) / fs
    ratios = characteristic_frequencies(case.drivetrain, 1.0).mesh_hz
    if tacho is not None and rotor_hz is not None:
        raise SignalError("rotor_hz", rotor_hz, "give a constant rotor speed or a tachometer, not both")
    if tacho is not None:
        angle = tacho_rotor_angle(signal, tacho, case.drivetrain)
        mean = angle_speed(angle, fs)[0]
        return angle, SpeedEstimate(mean, tacho.label, mean * ratios["stage1"], math.nan, math.nan), tacho.label
    if rotor_hz is not None:
        if not (isinstance(rotor_hz, (int, float)) and math.isfinite(rotor_hz) and rotor_hz > 0):
            raise SignalError("rotor_hz", rotor_hz, "must be a finite number > 0 Hz")
        if rotor_hz * (lowest := min(ratios.values())) >= READ_BAND * fs:
            raise SignalError("rotor_hz", rotor_hz, f"puts the lowest mesh line (order {lowest:.6g}) beyond the "
                              f"band read ({READ_BAND:g} fs): at most {READ_BAND * fs / lowest:.6g} Hz")
        f1m = rotor_hz * ratios["stage1"]
        return rotor_hz * t, SpeedEstimate(float(rotor_hz), "given", f1m, math.nan, math.nan), "constant, given"
    nominal = case.operating.rotor_speed
    try:
        speed = estimate_rotor_speed(x, fs, ratios, nominal, top_hz=0.98 * fs / 2)
    except SignalError as whole:  # no line stands out: a swept record smears them; a shorter middle stretch
        if whole.field != "rotor speed":
            raise
        speed = estimate_rotor_speed_in_parts(x, fs, ratios, nominal, unchecked=True)
        if speed is None:
            raise SignalError(f"{signal.name}: rotor speed", "not found", "no mesh line stands out in the record "
                              "or its middle stretches; give the rotor speed (rotor_hz) or a tachometer") from None
    else:
        if not speed.consistent:  # a line the other stages do not confirm: perhaps another machine's (refused)
            raise SignalError(f"{signal.name}: rotor speed", f"{speed.rotor_hz:.6g} Hz (estimated)",
                              speed.inconsistency())
    stage, centre, _ = max(speed.stage_lines, key=lambda line: line[2])
    order = ratios[stage]
    if speed.consistent:  # a steady speed: the strongest line's phase in +/- TRACKING_BAND, smoothed to TRACKING_ORDERS
        try:
            angle = demodulated_angle(x, fs, order, (centre * (1 - TRACKING_BAND), centre * (1 + TRACKING_BAND)),
                                      bandwidth_orders=TRACKING_ORDERS)
        except SignalError:
            angle = None
        if angle is not None:
            _, low, high = angle_speed_range(angle, fs)
            if not band_clipped(low, high, centre / order, TRACKING_BAND):  # the tracked speed stays inside its taper
                return angle, speed, f"tracked from the phase of the {stage} mesh line (order {order:.6g})"
    angle, band = follow_mesh_line(signal, case.drivetrain, speed.rotor_hz, stage)
    mean = angle_speed(angle, fs)[0]
    try:  # every stage's line checked where the tracked angle has sharpened them
        confirm_tracked(to_angle_domain(signal, angle, mean), case.drivetrain, mean,
                        f"{speed.source}, {speed.rotor_hz:.6g} Hz")
    except SignalError as e:
        raise SignalError(f"{signal.name}: rotor speed", e.value, e.expected) from None
    speed = replace(speed, rotor_hz=mean, source=f"{speed.source}; mean of the tracked mesh line's phase")
    return angle, speed, (f"tracked from the phase of the {stage} mesh line (order {order:.6g}, "
                          f"+/- {100 * band:.3g} % band)")
