"""A clock for the periodic tables and a load that varies in time: variable-speed operation.

Without a clock, table j is read at the period fraction phase_j + rate_j t and the load is
constant (:class:`geardiag.solve.system.PeriodicTable`). With a :class:`Clock` the tables are
read at

.. math::
    \\varphi_j(t) = \\text{phase}_j + \\text{rate}_j\\, \\tau(t), \\qquad
    \\tau(t) = \\int_0^t r(t')\\, dt'

where r is the speed ratio (actual over nominal speed, so tau is the *nominal-equivalent
time*: tau = t at the nominal speed), and the load is

.. math:: f(t) = f_0 + \\sum_q g_q(t)\\, e_q

with a few constant load vectors e_q and their gains g_q(t). Nothing here knows about gears:
r is any clock rate, e_q any load pattern.

Both are given as samples on a uniform knot grid t_k = k h, k = 0..K, coarse against the
integration step (h = 1 ms against dt = 1e-6 s), so the memory does not grow with the number
of steps. Between knots r and g_q are linear; tau is the exact integral of that
piecewise-linear r, a quadratic on each interval:

.. math::
    \\tau(t_k + s) = \\tau_k + s \\Big(r_k + \\frac{r_{k+1} - r_k}{2h} s\\Big), \\qquad
    \\tau_{k+1} = \\tau_k + \\frac{h}{2} (r_k + r_{k+1}),\\ \\tau_0 = 0

(the trapezoidal sums are the exact integrals, so tau is continuous and its derivative is r).
The compiled kernels (:mod:`geardiag.solve.kernels`) evaluate the same formulas per step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from geardiag.errors import ParameterError

__all__ = ["Clock"]


@dataclass(frozen=True, slots=True, eq=False)
class Clock:
    """Speed ratio r and load gains g_q on a uniform knot grid (module docstring).

    Parameters
    ----------
    step : float
        Knot spacing h [s], > 0; knot k sits at t = k h.
    rate : array_like, shape (K + 1,)
        r_k = d tau / dt at the knots [-], finite and >= 0 (the clock never runs backwards), K >= 1.
    gains : array_like, shape (Q, K + 1)
        g_q at the knots [the unit of the load per unit of e_q], finite; Q >= 0.
    vectors : array_like, shape (Q, n)
        The load vectors e_q [any unit: N m, per unit gain].
    """

    step: float
    rate: np.ndarray
    gains: np.ndarray
    vectors: np.ndarray
    tau: np.ndarray = field(init=False)

    def __post_init__(self):
        if not (isinstance(self.step, (int, float, np.floating)) and math.isfinite(self.step) and self.step > 0):
            raise ParameterError("clock.step", self.step, "must be a finite number > 0 s")
        rate = np.array(self.rate, dtype=float)
        if rate.ndim != 1 or rate.size < 2:
            raise ParameterError("clock.rate", rate.shape, "must be one-dimensional with at least 2 knots")
        bad = np.flatnonzero(~np.isfinite(rate) | (rate < 0))
        if bad.size:
            raise ParameterError(f"clock.rate[{bad[0]}]", float(rate[bad[0]]), "must be finite and >= 0")
        gains = np.array(self.gains, dtype=float)
        vectors = np.array(self.vectors, dtype=float)
        if gains.ndim != 2 or gains.shape[1] != rate.size:
            raise ParameterError("clock.gains", gains.shape, f"must have shape (Q, {rate.size}): one row per load vector")
        if vectors.ndim != 2 or vectors.shape[0] != gains.shape[0]:
            raise ParameterError("clock.vectors", vectors.shape, f"must have shape ({gains.shape[0]}, n)")
        for name, a in (("clock.gains", gains), ("clock.vectors", vectors)):
            if not np.all(np.isfinite(a)):
                raise ParameterError(name, "(array)", "must be finite")
        tau = np.concatenate([[0.0], np.cumsum(0.5 * float(self.step) * (rate[:-1] + rate[1:]))])
        for a in (rate, gains, vectors, tau):
            a.setflags(write=False)
        object.__setattr__(self, "step", float(self.step))
        for name, a in (("rate", rate), ("gains", gains), ("vectors", vectors), ("tau", tau)):
            object.__setattr__(self, name, a)

    @property
    def knots(self) -> int:
        """K, the number of knot intervals."""
        return self.rate.size - 1

    @property
    def end(self) -> float:
        """K h [s], the last knot: the clock covers 0 to end."""
        return self.knots * self.step

    def _where(self, t):
        t = np.asarray(t, dtype=float)
        k = np.minimum((t * (1.0 / self.step)).astype(np.int64), self.knots - 1)  # as the kernels: int() truncates
        return k, t - k * self.step

    def time(self, t) -> np.ndarray:
        """tau(t) [s], the nominal-equivalent time (module docstring), the kernels' formula."""
        k, s = self._where(t)
        r0 = self.rate[k]
        return self.tau[k] + s * (r0 + (self.rate[k + 1] - r0) * s * (0.5 * (1.0 / self.step)))

    def gain(self, t) -> np.ndarray:
        """g_q(t), shape ``(Q,) + shape(t)``: linear between knots."""
        k, s = self._where(t)
        w = s * (1.0 / self.step)
        lo = self.gains[:, k]
        return lo + w * (self.gains[:, k + 1] - lo)

    def load(self, t: float) -> np.ndarray:
        """sum_q g_q(t) e_q at one instant ``t`` [s], shape (n,)."""
        if self.gains.shape[0] == 0:
            return np.zeros(self.vectors.shape[1])
        return self.gain(float(t)) @ self.vectors

    def check_covers(self, duration: float, slack: float = 0.0) -> None:
        """ParameterError unless the knots reach ``duration`` [s] (the integrated time), to ``slack`` [s]."""
        if duration - slack > self.end * (1 + 1e-12):
            raise ParameterError("clock", f"{self.end:g} s", f"must cover the integrated time {duration:g} s")
