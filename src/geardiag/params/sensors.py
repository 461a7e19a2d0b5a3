"""Sensors: what a measurement of the drivetrain records (computed in :mod:`geardiag.measurement`).

An :class:`Accelerometer` sits on the housing, at one of the drivetrain's
:func:`sensor_locations`:

- over a ring (``location`` the ring's name: ``ring``, or ``ring1``, ``ring2``, ... with
  several planetary stages), reached by each planet's meshes through the planet-pass
  path (:class:`PlanetPass`);
- on the bearing housing of a gear stage (``location`` the stage key ``stage1``,
  ``stage2``, ... in chain order), reached through a fixed path from the stage's mesh
  force: a parallel stage's one mesh, a planetary stage's sun-planet meshes summed.

A :class:`Tachometer` sits on any DOF (``rotor``, ``sun``, ``gear2``, ``generator``, ...).
All names come from :meth:`geardiag.params.Drivetrain.layout`; :func:`check_sensors`
checks a case's sensors against them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

from geardiag.errors import ParameterError
from geardiag.params.drivetrain import Drivetrain, StageParts
from geardiag.params.fields import DEG, _check, _finite, _key, _non_negative, _positive, _summary

__all__ = ["Resonance", "PlanetPass", "Accelerometer", "Tachometer", "Sensor", "SensorLocation", "sensor_locations",
           "check_sensors", "SENSOR_KINDS", "G0"]

G0 = 9.80665
"""Standard gravity [m/s^2]: sensitivities are quoted in mV/g and noise in ug/sqrt(Hz) at the edges."""
SENSOR_KINDS = ("accelerometer", "tachometer")
MV_PER_G = 1e-3 / G0  # [V per m/s^2] in one mV/g
UG = 1e-6 * G0  # [m/s^2] in one micro-g


def _integer(x: object) -> bool:
    return isinstance(x, int) and not isinstance(x, bool)


@dataclass(frozen=True, slots=True)
class Resonance:
    """One mode of the housing as an accelerometer sees it.

    Its accelerance (acceleration per transmitted force) peaks at ``frequency`` with
    magnitude ``gain`` [m/s^2 per N]; :func:`geardiag.measurement.housing.resonance_accelerance`
    gives the whole curve.
    """

    frequency: float = field(metadata=_key("frequency", "frequency_hz", unit="Hz"))
    damping_ratio: float = field(metadata=_key("damping_ratio"))
    gain: float = field(metadata=_key("gain", "gain_m_s2_per_n", unit="m/s^2 per N, at resonance"))

    def __post_init__(self):
        _positive(self, "frequency", unit=" Hz")
        _check(self, "damping_ratio", _finite(self.damping_ratio) and 0 < self.damping_ratio < 1,
               "must be a damping ratio between 0 and 1 (0.02 = 2 %)")
        _positive(self, "gain", unit=" m/s^2 per N")


@dataclass(frozen=True, slots=True)
class PlanetPass:
    """The planet-pass transfer path from a planet's meshes to an accelerometer over the ring.

    A planet's mesh forces reach the sensor with gain w(d), d the planet's angular
    distance from the sensor: a raised-cosine lobe ``width`` wide (full width, where it
    falls to ``floor``) on top of ``floor``, the gain for a planet far from the sensor as
    a fraction of the gain under it. ``sun_gain`` weighs the sun-planet force against
    the ring-planet force (both pass through the planet's window). The values are
    assumptions to fit to a machine, not published ones
    (:mod:`geardiag.measurement.paths`).
    """

    width: float = field(default=120 * DEG, metadata=_key("width", "width_deg", DEG, "deg"))
    floor: float = field(default=0.0, metadata=_key("floor"))
    sun_gain: float = field(default=0.5, metadata=_key("sun_gain"))

    def __post_init__(self):
        _check(self, "width", _finite(self.width) and 0 < self.width <= 2 * math.pi,
               "must be a full width between 0 and 360 degrees")
        _check(self, "floor", _finite(self.floor) and 0 <= self.floor < 1,
               "must be in [0, 1): the gain far from the sensor as a fraction of the gain under it")
        _check(self, "sun_gain", _finite(self.sun_gain), "must be a finite number (sun-planet over ring-planet gain)")


@dataclass(frozen=True, slots=True, kw_only=True)
class Accelerometer:
    """A housing accelerometer: transfer path, housing response, sensor and acquisition.

    ``location`` is one of the drivetrain's :func:`sensor_locations`: a ring (``ring``,
    or ``ring1``, ``ring2``, ... with several planetary stages), the sensor sitting on the
    housing over it at ``angle`` (measured from the top, in the sense the carrier turns;
    planet 1 is at the top at t = 0), or a stage key (``stage1``, ``stage2``, ...), the
    sensor on that stage's bearing housing, reached from the stage's mesh force (a
    planetary stage: its sun-planet forces summed) with the fixed ``path_gain``. Over a
    ring, ``path_gain`` scales the planet-pass path (``planet_pass``, default
    :class:`PlanetPass`). The housing responds with ``resonances`` or with the measured
    accelerance of ``frf_file`` (CSV: frequency_hz, magnitude [m/s^2 per N], phase_deg);
    give exactly one.

    The sensor has ``sensitivity`` [V per m/s^2] and an electrical noise floor
    ``noise_density`` [(m/s^2)/sqrt(Hz)], white up to the Nyquist frequency (RMS over the
    band: noise_density sqrt(sample_rate / 2)), seeded by ``noise_seed`` and the sensor's
    name. The acquisition low-passes (anti-aliasing), samples at ``sample_rate`` [Hz] and
    converts with an ADC of +-``adc_range`` [V] and ``adc_bits`` bits (clipping,
    quantisation). The channel is ``acceleration:NAME`` [m/s^2].
    """

    kind: Literal["accelerometer"] = field(default="accelerometer", metadata=_key("kind"))
    name: str = field(metadata=_key("name"))
    location: str = field(metadata=_key("location"))
    angle: float = field(default=0.0, metadata=_key("angle", "angle_deg", DEG, "deg"))
    path_gain: float = field(default=1.0, metadata=_key("path_gain"))
    planet_pass: PlanetPass | None = field(default=None, metadata=_key("planet_pass"))
    resonances: tuple[Resonance, ...] = field(default=(), metadata=_key("resonances"))
    frf_file: str | None = field(default=None, metadata=_key("frf_file"))
    sensitivity: float = field(default=100.0 * MV_PER_G, metadata=_key("sensitivity", "sensitivity_mv_per_g", MV_PER_G,
                                                                        "mV/g"))
    noise_density: float = field(default=10.0 * UG, metadata=_key("noise_density", "noise_density_ug_per_rthz", UG,
                                                                 "ug/sqrt(Hz)"))
    sample_rate: float = field(default=25_600.0, metadata=_key("sample_rate", "sample_rate_hz", unit="Hz"))
    adc_range: float = field(default=10.0, metadata=_key("adc_range", "adc_range_v", unit="V"))
    adc_bits: int = field(default=24, metadata=_key("adc_bits"))
    noise_seed: int = field(default=0, metadata=_key("noise_seed"))

    def __post_init__(self):
        _check(self, "kind", self.kind == "accelerometer", "must be 'accelerometer'")
        for name in ("name", "location"):
            _check(self, name, isinstance(getattr(self, name), str) and getattr(self, name).strip() != ""
                   and ":" not in getattr(self, name), "must be a non-empty name without ':'")
        _check(self, "angle", _finite(self.angle), "must be a finite angle in degrees")
        _check(self, "path_gain", _finite(self.path_gain) and self.path_gain != 0, "must be a finite number, not 0")
        _check(self, "resonances", isinstance(self.resonances, tuple)
               and all(isinstance(r, Resonance) for r in self.resonances), "must be a list of resonance tables")
        _check(self, "frf_file", self.frf_file is None or (isinstance(self.frf_file, str) and self.frf_file.strip()),
               "must be omitted or the path of a CSV file")
        if (len(self.resonances) > 0) == (self.frf_file is not None):
            raise ParameterError("resonances", [r.frequency for r in self.resonances],
                                 "give the housing response either as [[...resonances]] (frequency_hz, damping_ratio, "
                                 "gain_m_s2_per_n) or as frf_file, exactly one of them"
                                 + (f" (frf_file = {self.frf_file!r} is given too)" if self.frf_file else ""))
        _positive(self, "sensitivity", unit=" mV/g")
        _non_negative(self, "noise_density")
        _positive(self, "sample_rate", "adc_range")
        _check(self, "adc_bits", _integer(self.adc_bits) and 2 <= self.adc_bits <= 32, "must be an integer from 2 to 32")
        _check(self, "noise_seed", _integer(self.noise_seed) and self.noise_seed >= 0, "must be an integer >= 0")


@dataclass(frozen=True, slots=True, kw_only=True)
class Tachometer:
    """A once-per-mark pickup on a shaft: ``pulses_per_rev`` pulses per revolution.

    ``shaft`` is a DOF name (``rotor``, ``generator``, ``sun``, ``gear2``, ...; a planet's
    rotation is relative to the carrier, as the model's coordinate). The channel
    ``tacho:SHAFT`` is a pulse train sampled at ``sample_rate`` [Hz]: ``high_level`` [V]
    while a mark passes (``duty_cycle`` of each pulse period), 0 V otherwise
    (:func:`geardiag.measurement.tacho.pulse_train`).
    """

    kind: Literal["tachometer"] = field(default="tachometer", metadata=_key("kind"))
    shaft: str = field(metadata=_key("shaft"))
    pulses_per_rev: int = field(default=1, metadata=_key("pulses_per_rev"))
    duty_cycle: float = field(default=0.5, metadata=_key("duty_cycle"))
    high_level: float = field(default=5.0, metadata=_key("high_level", "high_level_v", unit="V"))
    sample_rate: float = field(default=25_600.0, metadata=_key("sample_rate", "sample_rate_hz", unit="Hz"))

    def __post_init__(self):
        _check(self, "kind", self.kind == "tachometer", "must be 'tachometer'")
        _check(self, "shaft", isinstance(self.shaft, str) and self.shaft.strip() != "", "must name a DOF, e.g. 'rotor'")
        _check(self, "pulses_per_rev", _integer(self.pulses_per_rev) and 1 <= self.pulses_per_rev <= 10_000,
               "must be an integer from 1 to 10000")
        _check(self, "duty_cycle", _finite(self.duty_cycle) and 0 < self.duty_cycle < 1, "must be in (0, 1)")
        _positive(self, "high_level", "sample_rate")


Sensor = Accelerometer | Tachometer


@dataclass(frozen=True, slots=True)
class SensorLocation:
    """Where an accelerometer can sit: ``name`` (its ``location``), over the ring or on the bearing housing of ``stage``.

    ``over_ring``: the housing over the stage's ring (planet-pass path); otherwise the
    stage's bearing housing (fixed path from the stage's mesh forces).
    """

    name: str
    over_ring: bool
    stage: StageParts


def sensor_locations(drivetrain: Drivetrain) -> dict[str, SensorLocation]:
    """Every accelerometer location of ``drivetrain`` by name, in chain order (module docstring).

    Per planetary stage its ring (the second gear of its ring-planet meshes: ``ring``,
    ``ring1``, ...) and its key; per parallel stage its key.
    """
    out = {}
    for parts in drivetrain.layout():
        if parts.planetary:
            ring = next(m.second for m in parts.meshes if m.kind == "ring-planet")
            out[ring] = SensorLocation(ring, True, parts)
        out[parts.key] = SensorLocation(parts.key, False, parts)
    return out


def check_sensors(sensors: tuple, drivetrain: Drivetrain) -> None:
    """Each sensor against the drivetrain's names; names unique; one acquisition rate for all."""
    if not (isinstance(sensors, tuple) and all(isinstance(s, (Accelerometer, Tachometer)) for s in sensors)):
        raise ParameterError("sensors", _summary(sensors), "must be a list of sensor tables (kind = 'accelerometer' or "
                                                 "'tachometer')")
    places = sensor_locations(drivetrain)
    dofs = drivetrain.dof_names()
    names: dict[str, int] = {}
    shafts: dict[str, int] = {}
    for i, s in enumerate(sensors):
        where = f"sensors[{i}]"
        if isinstance(s, Accelerometer):
            if s.location not in places:
                rings = [p.name for p in places.values() if p.over_ring]
                stages = [p.name for p in places.values() if not p.over_ring]
                raise ParameterError(f"{where}.location", s.location,
                                     f"must be a ring ({', '.join(rings) or 'none in this drivetrain'}) or a "
                                     f"stage's key ({', '.join(stages)}) of {drivetrain.name}")
            if not places[s.location].over_ring and (s.angle != 0.0 or s.planet_pass is not None):
                key = "angle_deg" if s.angle != 0.0 else "planet_pass"
                raise ParameterError(f"{where}.{key}", s.angle / DEG if key == "angle_deg" else "(table)",
                                     f"applies to a sensor over a ring; {s.location} is a stage's bearing housing, "
                                     "reached through the fixed path_gain")
            if s.name in names:
                raise ParameterError(f"{where}.name", s.name, f"is the name of sensors[{names[s.name]}] too; "
                                                              "accelerometer names must be unique")
            names[s.name] = i
        else:
            if s.shaft not in dofs:
                raise ParameterError(f"{where}.shaft", s.shaft, f"must be a DOF of {drivetrain.name}: "
                                                                f"one of {', '.join(dofs)}")
            if s.shaft in shafts:
                raise ParameterError(f"{where}.shaft", s.shaft, f"already has a tachometer (sensors[{shafts[s.shaft]}]); "
                                                                "at most one per shaft (the channel is tacho:SHAFT)")
            shafts[s.shaft] = i
        if s.sample_rate != sensors[0].sample_rate:
            raise ParameterError(f"{where}.sample_rate_hz", s.sample_rate,
                                 f"all sensors share one acquisition rate: sensors[0] has {sensors[0].sample_rate:g} Hz")
