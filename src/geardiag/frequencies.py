"""Characteristic frequencies of a drivetrain: shafts, meshes, local tooth faults.

All from tooth numbers and the rotor speed, for any topology (zero to three planetary
stages with fixed rings, then parallel stages; :class:`geardiag.params.Drivetrain`).
Keys follow the agreed names: with one planetary stage ``carrier``, ``planet``, ``sun``,
``ring``; with several the stage number follows the part (``carrier1``, ``sun2``);
parallel gears ``gear1``, ``gear2``, ...; meshes by stage (``stage1``, ...).

References
----------
[1] Kumar R, Roy SK (2022) Model based diagnostic tool for detection of gear tooth
    crack in a wind turbine gearbox under constant load. Int J Syst Assur Eng Manag
    13:1337-1352, Eqs. (11)-(20).
[2] Lei Y, Lin J, Zuo MJ, He Z (2014) Condition monitoring and fault diagnosis of
    planetary gearboxes: a review. Measurement 48:292-305, Table 2.
[3] Feng Z, Zuo MJ (2012) Vibration signal models for fault diagnosis of planetary
    gearboxes. J Sound Vib 331:4919-4939, Eqs. (3)-(5).
[4] Parker RG, Lin J (2004) Mesh phasing relationships in planetary and epicyclic
    gears. J Mech Des 126:365-370 (assembly condition of equally spaced planets).
[5] Randall RB (2011) Vibration-based Condition Monitoring. Wiley, ch. 2 (a local fault on a
    fixed-axis gear modulates its mesh once per revolution of that gear; the chapter is cited
    from its contents, its text was not at hand here).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from geardiag.errors import ParameterError, SignalError
from geardiag.params import Drivetrain, PlanetaryStage

__all__ = ["Frequencies", "characteristic_frequencies", "Assembly", "StageAssembly", "assembly", "stage_assembly",
           "stage_names", "fault_key", "check_mesh_lines"]


@dataclass(frozen=True, slots=True)
class Frequencies:
    """Characteristic frequencies [Hz] at one rotor speed.

    ``shaft_hz`` are rotation frequencies (magnitudes) by part name, ``direction``
    their sense of rotation relative to the rotor (+1 or -1); ``planet_relative`` and
    ``sun_relative`` (f_sc = f_s - f_c) are rotations relative to the carrier. ``mesh_hz`` by
    stage (``stage1``, ...), ``fault_hz`` the characteristic frequency of a local fault on
    one tooth of each gear (:func:`fault_key` maps a gear name to its key: every planet of
    a stage shares ``planet``). ``ratio`` is the overall speed ratio, generator speed over
    rotor speed (magnitudes).
    """

    rotor_hz: float
    shaft_hz: dict[str, float]
    direction: dict[str, int]
    mesh_hz: dict[str, float]
    fault_hz: dict[str, float]
    ratio: float = math.nan

    def as_dict(self) -> dict:
        return {
            "rotor_hz": self.rotor_hz,
            "ratio": self.ratio,
            "shaft_hz": dict(self.shaft_hz),
            "direction": dict(self.direction),
            "mesh_hz": dict(self.mesh_hz),
            "fault_hz": dict(self.fault_hz),
        }


def stage_names(drivetrain: Drivetrain) -> tuple[str, ...]:
    """``stage1``, ``stage2``, ... one per gear stage, planetary stages first."""
    return tuple(parts.key for parts in drivetrain.layout())


def fault_key(gear: str) -> str:
    """The :attr:`Frequencies.fault_hz` key of a gear name: ``planet_2`` -> ``planet``, ``planet1_3`` -> ``planet1``."""
    return gear.rsplit("_", 1)[0] if gear.startswith("planet") else gear


def _planetary(stage: PlanetaryStage, tag: str, f_c: float, signed: dict, fault: dict) -> tuple[float, float]:
    """Shaft and fault frequencies of one planetary stage driven at f_c [Hz]; returns (mesh, sun) [Hz]."""
    z_s, z_p, z_r, n = stage.sun.teeth, stage.planet.teeth, stage.ring.teeth, stage.n_planets
    f_p = f_c * (1 - z_r / z_p)  # [1] Eq. (11), negative: planets turn against the carrier
    f_cp = f_p - f_c  # [1] Eq. (12)
    f_s = f_c * (1 + z_r / z_s)  # [1] Eq. (13)
    f_m = abs(f_s * z_r * z_s / (z_r + z_s))  # [1] Eq. (17), equal to |f_c| Z_r
    f_sc = f_m / z_s  # sun relative to the carrier, |f_s - f_c|: the rate one sun tooth meets one planet
    signed.update({f"carrier{tag}": f_c, f"planet{tag}": f_p, f"planet{tag}_relative": f_cp, f"sun{tag}": f_s,
                   f"sun{tag}_relative": math.copysign(f_sc, f_c)})
    fault.update({
        f"sun{tag}": n * f_sc,  # [1] Eq. (20), [3] Eq. (3): n f_m / Z_s, the tooth meets n planets per turn
        f"planet{tag}": f_m / z_p,  # [3] Eq. (4): once per planet revolution relative to the carrier (one flank)
        f"planet{tag}_both_flanks": 2 * f_m / z_p,  # [2] Table 2: the tooth meets the sun and the ring
        f"ring{tag}": n * f_m / z_r,  # [3] Eq. (5): n planets pass the ring tooth per carrier turn
    })
    return f_m, f_s


def characteristic_frequencies(drivetrain: Drivetrain, rotor_hz: float) -> Frequencies:
    """Shaft, mesh and fault frequencies of ``drivetrain`` at rotor speed ``rotor_hz`` [Hz].

    Each planetary stage, its carrier turning at f_c (the rotor, or the previous sun):

    .. math::
        f_p = f_c (1 - Z_r/Z_p),\\quad f_{cp} = f_p - f_c,\\quad f_s = f_c (1 + Z_r/Z_s),
        \\quad f^m = f_c Z_r = (f_s - f_c) Z_s

    ([1] Eqs. (11)-(13), (17)); parallel stages f_{2k} = f_{2k-1} Z_{2k-1}/Z_{2k},
    f^m = f Z ([1] Eqs. (14), (15), (18), (19)). Local faults: sun n f^m / Z_s
    ([1] Eq. (20), [3] Eq. (3)), planet f^m / Z_p (one flank, [3] Eq. (4); a tooth whose
    fault meets both the sun and the ring shows 2 f^m / Z_p, [2] Table 2), ring n f^m / Z_r
    ([3] Eq. (5), [2] Table 2); a parallel-stage gear its own rotation frequency f^m / Z
    ([5]).

    Parameters
    ----------
    drivetrain : Drivetrain
        Tooth numbers and topology (a kinematics-only config is enough).
    rotor_hz : float
        Rotor (input shaft) speed [Hz], > 0.

    Returns
    -------
    Frequencies
        ``shaft_hz``, ``mesh_hz`` (by stage), ``fault_hz`` (by gear) [Hz], the senses of
        rotation and the overall ratio.
    """
    if not (isinstance(rotor_hz, (int, float)) and math.isfinite(rotor_hz) and rotor_hz > 0):
        raise ParameterError("rotor_hz", rotor_hz, "must be a finite number > 0 Hz")
    signed: dict[str, float] = {}
    mesh: dict[str, float] = {}
    fault: dict[str, float] = {}
    f_in = rotor_hz
    tagged = len(drivetrain.planetary) > 1
    for i, stage in enumerate(drivetrain.planetary):
        mesh[f"stage{i + 1}"], f_in = _planetary(stage, str(i + 1) if tagged else "", f_in, signed, fault)
    first = len(drivetrain.planetary)
    for k, stage in enumerate(drivetrain.parallel):
        wheel, pinion = f"gear{2 * k + 1}", f"gear{2 * k + 2}"
        signed[wheel] = f_in
        signed[pinion] = -f_in * stage.wheel.teeth / stage.pinion.teeth  # [1] Eqs. (14), (15)
        mesh[f"stage{first + k + 1}"] = abs(f_in) * stage.wheel.teeth  # [1] Eqs. (18), (19)
        fault[wheel], fault[pinion] = abs(signed[wheel]), abs(signed[pinion])  # [5]: once per revolution
        f_in = signed[pinion]
    signed["generator"] = f_in
    if not all(math.isfinite(v) for v in (*signed.values(), *mesh.values(), *fault.values())):
        fastest = max(map(abs, signed.values()))
        raise ParameterError("rotor_hz", rotor_hz, f"gives shaft or mesh frequencies beyond the float range (the "
                             f"fastest shaft turns {fastest:.3g} Hz); give the rotor speed in Hz")
    return Frequencies(
        rotor_hz=rotor_hz,
        shaft_hz={k: abs(v) for k, v in signed.items()},
        direction={k: (1 if v > 0 else -1) for k, v in signed.items()},
        mesh_hz=mesh,
        fault_hz=fault,
        ratio=abs(f_in) / rotor_hz,
    )


def check_mesh_lines(drivetrain: Drivetrain, rotor_hz: float, spacing_hz: float, sample_rate_hz: float) -> None:
    """Refuse a rotor speed whose mesh lines a spectrum of ``spacing_hz`` [Hz] and ``sample_rate_hz`` cannot hold.

    A line catalogue (:func:`line_catalogue`) lists every mesh harmonic up to the band's top: a
    first mesh line below the spacing is a comb that cannot be told apart (at a speed given in rpm,
    or far too low, millions of lines), and one above fs/2 leaves no mesh line in the record.
    """
    lowest = min(characteristic_frequencies(drivetrain, rotor_hz).mesh_hz.values())
    if not lowest >= spacing_hz:
        raise SignalError("rotor_hz", rotor_hz, f"puts the lowest mesh line at {lowest:.3g} Hz, below the spectrum's "
                          f"{spacing_hz:.3g} Hz spacing, where no comb of its lines can be told apart; give the rotor "
                          "speed in Hz")
    if not lowest < sample_rate_hz / 2:
        raise SignalError("rotor_hz", rotor_hz, f"puts every mesh line above the record's Nyquist frequency "
                          f"{sample_rate_hz / 2:.4g} Hz (the lowest at {lowest:.3g} Hz); give the rotor speed in Hz")


@dataclass(frozen=True, slots=True)
class StageAssembly:
    """Whether one planetary stage's planets can be assembled at their positions, and their mesh phases.

    ``sun_phase`` and ``ring_phase`` are Z psi_i / 2 pi for each planet ([1] Eqs. (23),
    (24) without sign); their fractional parts are the planets' mesh phases as a fraction
    of a mesh cycle.
    """

    assemblable: bool
    condition: str
    sun_phase: tuple[float, ...]
    ring_phase: tuple[float, ...]

    @property
    def sun_phase_fraction(self) -> tuple[float, ...]:
        return tuple(round(x - math.floor(x + 1e-9), 9) for x in self.sun_phase)

    @property
    def ring_phase_fraction(self) -> tuple[float, ...]:
        return tuple(round(x - math.floor(x + 1e-9), 9) for x in self.ring_phase)

    def as_dict(self) -> dict:
        return {
            "assemblable": self.assemblable,
            "condition": self.condition,
            "sun_phase": list(self.sun_phase),
            "ring_phase": list(self.ring_phase),
            "sun_phase_fraction": list(self.sun_phase_fraction),
            "ring_phase_fraction": list(self.ring_phase_fraction),
        }


@dataclass(frozen=True, slots=True)
class Assembly:
    """The assembly condition of every planetary stage (``stages`` by stage key) and of all of them."""

    assemblable: bool
    condition: str
    stages: dict[str, StageAssembly]

    def as_dict(self) -> dict:
        return {"assemblable": self.assemblable, "condition": self.condition,
                "stages": {k: v.as_dict() for k, v in self.stages.items()}}


def stage_assembly(stage: PlanetaryStage) -> StageAssembly:
    """Assembly condition of one planetary stage ([4]).

    A planet at angle psi fits between a fixed ring and the sun when
    (Z_s + Z_r) psi / 2 pi is an integer; for equally spaced planets that is
    (Z_s + Z_r) / n integer.
    """
    z_s, z_r = stage.sun.teeth, stage.ring.teeth
    turns = [(z_s + z_r) * psi / (2 * math.pi) for psi in stage.angles]
    ok = all(abs(t - round(t)) < 1e-6 for t in turns)
    if stage.planet_angles is None:
        cond = f"(Z_s + Z_r) / n = ({z_s} + {z_r}) / {stage.n_planets} = {(z_s + z_r) / stage.n_planets:.4g}"
        cond += " is an integer" if ok else " is not an integer: equally spaced planets cannot be assembled"
    else:
        cond = "(Z_s + Z_r) psi_i / 2 pi = " + ", ".join(f"{t:.4g}" for t in turns)
        cond += " are all integers" if ok else ": not all integers, these positions cannot be assembled"
    return StageAssembly(
        assemblable=ok,
        condition=cond,
        sun_phase=tuple(z_s * psi / (2 * math.pi) for psi in stage.angles),
        ring_phase=tuple(z_r * psi / (2 * math.pi) for psi in stage.angles),
    )


def assembly(drivetrain: Drivetrain) -> Assembly:
    """Assembly condition of each planetary stage of ``drivetrain`` ([4]); true with none."""
    stages = {parts.key: stage_assembly(parts.stage) for parts in drivetrain.layout() if parts.planetary}
    if not stages:
        return Assembly(True, "no planetary stage", {})
    if len(stages) == 1:
        (only,) = stages.values()
        return Assembly(only.assemblable, only.condition, stages)
    return Assembly(all(a.assemblable for a in stages.values()),
                    "; ".join(f"{k}: {a.condition}" for k, a in stages.items()), stages)


# Candidate spectral lines of a drivetrain, for labelling the peaks of a spectrum.

NATURAL_SYMBOL = re.compile(r"f\d+n")
"""How a natural frequency is named in a line's terms: f1n, f2n, ... (ascending)."""

LINE_KINDS = ("shaft", "mesh", "natural", "fault", "natural sideband", "fault sideband", "combination sideband")


@dataclass(frozen=True, slots=True)
class Line:
    """One candidate spectral line: where it is [Hz], what it is called, and what it is made of.

    ``terms`` writes the line as integer multiples of named base frequencies, e.g.
    ``(("f1m", 1), ("f_s^d", -1))`` for f1m - f_s^d; ``label`` is the same as text;
    ``kind`` is one of :data:`LINE_KINDS`. ``unlocked_hz``: the part of ``frequency_hz`` that
    does not turn with the shafts (the natural frequencies' terms), 0 for a shaft, mesh or
    fault line.
    """

    frequency_hz: float
    label: str
    kind: str
    terms: tuple[tuple[str, int], ...]
    unlocked_hz: float = 0.0

    def swept(self, speed_range: tuple[float, float] = (1.0, 1.0)) -> tuple[float, float]:
        """The band [Hz] the line covers in a record resampled to constant rotor angle, read at its mean speed.

        A line locked to the rotation stays where it is. A natural frequency stays put in
        time, so at a rotor speed s times the mean it appears at f_n / s on the angle
        domain's axis: over a record whose speed spans ``speed_range`` (its lowest and
        highest over the mean) the line sweeps f_locked + f_n / max .. f_locked + f_n / min.
        """
        low, high = speed_range
        if not (0 < low <= 1 <= high):
            raise ValueError(f"speed_range = {speed_range!r}: must be (lowest, highest) speed over the mean, "
                             "0 < lowest <= 1 <= highest")
        locked = self.frequency_hz - self.unlocked_hz
        ends = (locked + self.unlocked_hz / high, locked + self.unlocked_hz / low)
        return (min(ends), max(ends))

    @property
    def complexity(self) -> tuple[int, int]:
        """(sum of |multiples|, number of terms): "f1m" (1, 1) < "2 f1m" (2, 1) < "f1m - f_s^d" (2, 2)."""
        return (sum(abs(k) for _, k in self.terms), len(self.terms))

    def as_dict(self) -> dict:
        return {"frequency_hz": self.frequency_hz, "label": self.label, "kind": self.kind,
                "terms": [list(t) for t in self.terms]}


def _line(kind: str, terms: tuple[tuple[str, int], ...], base: dict[str, float]) -> Line:
    parts = []
    for i, (symbol, k) in enumerate(terms):
        text = symbol if abs(k) == 1 else f"{abs(k)} {symbol}"
        parts.append((text if k > 0 else f"-{text}") if i == 0 else ("+ " if k > 0 else "- ") + text)
    unlocked = sum(k * base[s] for s, k in terms if NATURAL_SYMBOL.fullmatch(s))
    return Line(sum(k * base[s] for s, k in terms), " ".join(parts), kind, terms, unlocked)


def line_catalogue(
    drivetrain: Drivetrain,
    rotor_hz: float,
    *,
    natural_hz=(),
    include_fault: bool = True,
    max_hz: float | None = None,
    mesh_harmonics: int | None = None,
    shaft_harmonics: int = 3,
    sidebands: int = 3,
    fault_harmonics: int = 10,
) -> tuple[Line, ...]:
    """Every line a spectrum of ``drivetrain`` at ``rotor_hz`` may show, labelled, up to ``max_hz``.

    Families (symbols as in [1]; h a mesh harmonic, k = 1..``sidebands``):

    - ``shaft``: f_c (carrier = rotor), f_p (planet, absolute), f_cp (planet relative to
      the carrier, [1] Eq. (12)), f_s (sun and gear 1), f_g2 (gear 2 and gear 3), f_g4
      (gear 4 and generator), ...; harmonics 1..``shaft_harmonics``.
    - ``mesh``: h f_l^m, labels "f1m", "2 f1m", "f2m", ... ([1] Eqs. (17)-(19)), every
      harmonic up to ``max_hz`` unless ``mesh_harmonics`` caps them.
    - ``natural``: the given natural frequencies, ascending, "f1n", "f2n", ...
    - ``natural sideband``: h f_l^m +/- k f_i^n ([1] Sec. 4).
    - with ``include_fault`` (a sun tooth fault, [1] Eq. (20), f_s^d = n f_1^m / Z_s):
      ``fault``: j f_s^d, j = 1..``fault_harmonics``, and j f_sc for j not a multiple of
      n, where f_sc = f_s - f_c = f_s^d / n is the sun's rotation relative to the
      carrier, the rate at which the cracked tooth meets one given planet (it shows in
      a single sun-planet mesh force; summed over equally phased planets only the
      multiples of n remain, which is f_s^d); ``fault sideband``: h f_l^m +/- k f_s^d
      and h f_l^m +/- k f_sc (k not a multiple of n); ``combination sideband``:
      h f_l^m +/- f_i^n +/- f_s^d ([1] Sec. 4).

    Lines at or below 0 Hz or above ``max_hz`` (default twice the highest mesh
    frequency) are left out; lines that coincide (within 1e-9 relative) keep the
    simplest label (:attr:`Line.complexity`). Planet and ring faults are not listed. With
    several planetary stages the symbols carry the stage number (f_c1, f_s2, ...) and the
    fault lines are those of the first stage's sun; with none there are no fault lines.
    Returned sorted by frequency.
    """
    freq = characteristic_frequencies(drivetrain, rotor_hz)
    highest_mesh = max(freq.mesh_hz.values())
    if max_hz is None:
        max_hz = 2 * highest_mesh
    if not (isinstance(max_hz, (int, float)) and math.isfinite(max_hz) and max_hz > 0):
        raise ValueError(f"max_hz = {max_hz!r}: must be a finite frequency > 0 Hz")
    for name, value, low in (("shaft_harmonics", shaft_harmonics, 0), ("sidebands", sidebands, 0),
                             ("fault_harmonics", fault_harmonics, 1)):
        if not (isinstance(value, int) and not isinstance(value, bool) and value >= low):
            raise ValueError(f"{name} = {value!r}: must be an integer >= {low}")
    if mesh_harmonics is not None and not (isinstance(mesh_harmonics, int) and mesh_harmonics >= 1):
        raise ValueError(f"mesh_harmonics = {mesh_harmonics!r}: must be an integer >= 1 or omitted")
    naturals = sorted(float(f) for f in natural_hz)
    if any(not (math.isfinite(f) and f > 0) for f in naturals):
        raise ValueError(f"natural_hz = {list(natural_hz)!r}: must be finite frequencies > 0 Hz")

    tags = [""] if len(drivetrain.planetary) == 1 else [str(i + 1) for i in range(len(drivetrain.planetary))]
    shaft_symbols = {}
    for tag in tags:
        shaft_symbols.update({f"f_c{tag}": freq.shaft_hz[f"carrier{tag}"], f"f_p{tag}": freq.shaft_hz[f"planet{tag}"],
                              f"f_cp{tag}": freq.shaft_hz[f"planet{tag}_relative"],
                              f"f_s{tag}": freq.shaft_hz[f"sun{tag}"]})
    if not drivetrain.planetary and drivetrain.parallel:
        shaft_symbols["f_g1"] = freq.shaft_hz["gear1"]  # the input shaft
    for k in range(len(drivetrain.parallel)):
        shaft_symbols[f"f_g{2 * k + 2}"] = freq.shaft_hz[f"gear{2 * k + 2}"]  # its shaft carries the next wheel
    mesh_symbols = {f"f{stage[5:]}m": f for stage, f in freq.mesh_hz.items()}
    natural_symbols = {f"f{i + 1}n": f for i, f in enumerate(naturals)}  # NATURAL_SYMBOL
    include_fault = include_fault and bool(drivetrain.planetary)  # the sun of the first planetary stage
    n = drivetrain.planetary[0].n_planets if drivetrain.planetary else 1
    sun = f"sun{tags[0]}" if drivetrain.planetary else None
    fault_symbols = {"f_s^d": freq.fault_hz[sun], "f_sc": freq.shaft_hz[f"{sun}_relative"]} if sun else {}
    base = {**shaft_symbols, **mesh_symbols, **natural_symbols, **fault_symbols}

    lines: list[Line] = []
    for symbol in shaft_symbols:
        lines += [_line("shaft", ((symbol, j),), base) for j in range(1, shaft_harmonics + 1)]
    lines += [_line("natural", ((symbol, 1),), base) for symbol in natural_symbols]
    if include_fault:
        lines += [_line("fault", (("f_s^d", j),), base) for j in range(1, fault_harmonics + 1)]
        lines += [_line("fault", (("f_sc", j),), base) for j in range(1, n * fault_harmonics) if j % n]
    reach = sidebands * max([*natural_symbols.values(), base["f_s^d"] if include_fault else 0.0, 0.0]) + sum(
        natural_symbols.values()) + base.get("f_s^d", 0.0)
    signs = (1, -1)
    for symbol, f_mesh in mesh_symbols.items():
        top = int((max_hz + reach) // f_mesh)
        if mesh_harmonics is not None:
            top = min(top, mesh_harmonics)
        for h in range(1, top + 1):
            mesh = (symbol, h)
            lines.append(_line("mesh", (mesh,), base))
            for nat in natural_symbols:
                lines += [_line("natural sideband", (mesh, (nat, s * k)), base)
                          for k in range(1, sidebands + 1) for s in signs]
            if not include_fault:
                continue
            lines += [_line("fault sideband", (mesh, ("f_s^d", s * k)), base)
                      for k in range(1, sidebands + 1) for s in signs]
            lines += [_line("fault sideband", (mesh, ("f_sc", s * k)), base)
                      for k in range(1, sidebands + 1) if k % n for s in signs]
            lines += [_line("combination sideband", (mesh, (nat, s1), ("f_s^d", s2)), base)
                      for nat in natural_symbols for s1 in signs for s2 in signs]

    kept: list[Line] = []
    for line in sorted((ln for ln in lines if 0 < ln.frequency_hz <= max_hz),
                       key=lambda ln: (ln.frequency_hz, ln.complexity, ln.label)):
        if kept and abs(line.frequency_hz - kept[-1].frequency_hz) <= 1e-9 * line.frequency_hz:
            if line.complexity < kept[-1].complexity:
                kept[-1] = line
            continue
        kept.append(line)
    return tuple(kept)


__all__ += ["LINE_KINDS", "Line", "line_catalogue"]
