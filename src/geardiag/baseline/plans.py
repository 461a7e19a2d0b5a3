"""The gears and combs a baseline comparison reads (:mod:`geardiag.baseline`, stage 3), and its constants."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from geardiag.analysis.gear_combs import exclusive_lines
from geardiag.analysis.spectra import window_properties
from geardiag.errors import SignalError
from geardiag.frequencies import characteristic_frequencies
from geardiag.params import Drivetrain

DEFAULT_SEGMENTS = 8
"""Reference segments K: seven degrees of freedom for the spread, each segment an eighth of the record."""
OPERATING_TOLERANCE = 0.10
"""Relative load (or gain) difference between two records of one operating point that is no change."""
TRACKING_ORDERS = 0.1
"""At a steady speed the tracked line's phase is smoothed to this many rotor orders (speed changes slower than one
cycle per 10 revolutions); a varying speed is tracked as the model-based diagnosis tracks it (0.5 order)."""
MESH_HARMONICS = 4
"""A gear's comb is read up to this many harmonics of its stage's mesh order (the model-based band, 4 f1m)."""
SIDEBANDS = 6
"""Sideband pairs of the sideband energy ratio (Hanna et al. 2011)."""
READ_BAND = 0.45
"""The band read in the angle domain: below this fraction of the samples per revolution (0.9 of Nyquist)."""
DB_OF = {"kurtosis": 10, "fm4": 10, "na4": 10, "fm0": 20, "ser": 20}
"""Ratio features compared in dB: 20 log10 of an amplitude ratio, 10 log10 of a moment ratio."""


@dataclass(frozen=True, slots=True)
class GearPlan:
    """One gear as the baseline reads it: orders per rotor revolution.

    ``rotation``: its rotation relative to its mesh (the frame of its synchronous average);
    ``repetition``: its fault comb's spacing; ``mesh``: its stage's first mesh order.
    """

    gear: str
    stage: str
    teeth: int
    rotation: float
    repetition: float
    mesh: float


@dataclass(frozen=True, slots=True)
class CombPlan:
    """The comb of one or more gears with the same repetition (``gears``), its top and its own lines."""

    name: str
    gears: tuple[str, ...]
    repetition: float
    top: float
    harmonics: tuple[int, ...]


def gear_plans(drivetrain: Drivetrain, *, summed: bool = False) -> tuple[GearPlan, ...]:
    """Every gear of ``drivetrain`` with its rotation, comb spacing and mesh order per rotor revolution.

    The planets of a stage are one gear (``planet``, ``planet1``, ...): they share their
    rotation and comb. ``summed``: the signal sums all planets (:mod:`geardiag.baseline`).
    """
    freq = characteristic_frequencies(drivetrain, 1.0)
    out = []
    for parts in drivetrain.layout():
        mesh = freq.mesh_hz[parts.key]
        if parts.planetary:
            stage, tag = parts.stage, parts.output[3:]
            n = 1 if not summed else stage.n_planets
            sun_rel, carrier = freq.shaft_hz[f"sun{tag}_relative"], freq.shaft_hz[f"carrier{tag}"]
            out += [GearPlan(f"sun{tag}", parts.key, stage.sun.teeth, sun_rel, n * sun_rel, mesh),
                    GearPlan(f"planet{tag}", parts.key, stage.planet.teeth, freq.shaft_hz[f"planet{tag}_relative"],
                             freq.fault_hz[f"planet{tag}"], mesh),
                    GearPlan(f"ring{tag}", parts.key, stage.ring.teeth, carrier, n * carrier, mesh)]
        else:
            for gear, teeth in ((parts.input, parts.stage.wheel.teeth), (parts.output, parts.stage.pinion.teeth)):
                out.append(GearPlan(gear, parts.key, teeth, freq.shaft_hz[gear], freq.fault_hz[gear], mesh))
    return tuple(out)


def judged_gears(plans: tuple[GearPlan, ...], drivetrain: Drivetrain, names: Sequence[str] | None) -> set[str]:
    """The plans' gears ``names`` names: the drivetrain's gear names (``planet_2`` is its stage's ``planet``)."""
    alias = {g.gear: g.gear for g in plans} | {n: f"planet{p.output[3:]}" for p in drivetrain.layout() if p.planetary
                                               for n in p.gears if n.startswith("planet")}
    unknown = [n for n in names or () if n not in alias]
    if names is not None and (unknown or not names):
        raise SignalError("gears", ",".join(unknown), f"must name gears of {drivetrain.name}: {', '.join(alias)}")
    return set(alias.values()) if names is None else {alias[n] for n in names}


def comb_plans(gears: tuple[GearPlan, ...], mesh_orders: dict[str, float], top: float, segment_revs: int
               ) -> tuple[CombPlan, ...]:
    """Combs of ``gears`` (gears of equal repetition merged), each read up to :data:`MESH_HARMONICS` of its
    stage's mesh order or ``top``, keeping the lines at least a Hann main lobe (2 bins of the spectrum of the
    whole periods of that comb within ``segment_revs`` revolutions) from every other comb's line, every mesh
    harmonic of ``mesh_orders`` and 0."""
    groups: dict[float, list[GearPlan]] = {}
    for g in gears:
        key = next((k for k in groups if math.isclose(k, g.repetition, rel_tol=1e-9)), g.repetition)
        groups.setdefault(key, []).append(g)
    names = {rep: "+".join(g.gear for g in members) for rep, members in groups.items()}
    tops = {names[rep]: min(top, MESH_HARMONICS * members[0].mesh) for rep, members in groups.items()}
    highest = max(tops.values())
    mesh_lines = [0.0] + [h * m for m in mesh_orders.values() for h in range(1, int(highest // m) + 2)]
    lobe = window_properties("hann").main_lobe  # [bins]
    tolerance = {names[rep]: lobe * rep / math.floor(segment_revs * rep + 1e-9) for rep in groups}
    own = exclusive_lines({names[rep]: rep for rep in groups}, tops, mesh_lines, tolerance)
    return tuple(CombPlan(names[rep], tuple(g.gear for g in members), rep, tops[names[rep]],
                          tuple(int(j) for j in own[names[rep]])) for rep, members in groups.items())
