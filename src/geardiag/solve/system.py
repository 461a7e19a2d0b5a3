"""The linear time-varying system the integrators solve, and what they return.

.. math::
    M \\ddot x + \\Big(C + \\sum_j c_j b_j b_j^T\\Big) \\dot x
    + \\Big(K_0 + \\sum_j k_j(t)\\, b_j b_j^T\\Big) x = f

``B`` holds the vectors b_j as rows; each k_j(t) is a :class:`PeriodicTable`. Nothing
here knows about gears: a row of ``B`` is any rank-1 spring, a table any periodic
stiffness. The per-term "force" is the spring-damper force along b_j,
``k_j(t) b_j . x + c_j b_j . v``.

A term may be *unilateral* (``LinearSystem.unilateral``): it acts only in contact, that is
while its deflection s_j = b_j . x is positive and its spring-damper force is compressive,
and carries nothing otherwise (the two bodies separate):

.. math::
    F_j = g_j \\,(k_j s_j + c_j \\dot s_j),\\qquad
    g_j = [\\, s_j > 0 \\ \\text{and}\\ k_j s_j + c_j \\dot s_j > 0 \\,]

so the force is never negative and the damper acts only in contact. The system is then
piecewise linear: every integrator finds, at each step, the contact states g_j that its
own solution of that step reproduces (:func:`settle`).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from geardiag.errors import ParameterError
from geardiag.solve.clock import Clock

__all__ = ["PeriodicTable", "LinearSystem", "Solution", "VARIABLES", "static_state", "natural_frequencies",
           "check_time_step", "TimeStepWarning", "recording", "check_growth", "InstabilityWarning", "solve_dense",
           "term_forces", "contact", "settle", "contact_iterations", "gated_matrices", "table_time",
           "term_stiffness", "load_at", "check_clock"]

VARIABLES = ("displacement", "velocity", "force", "stiffness")


class TimeStepWarning(UserWarning):
    """The time step is too coarse for the frequencies the result should resolve."""


def _finite_array(name: str, a, shape: tuple | None = None) -> np.ndarray:
    arr = np.asarray(a, dtype=float)
    if shape is not None and arr.shape != shape:
        raise ParameterError(name, arr.shape, f"must have shape {shape}")
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))[0]
        raise ParameterError(f"{name}[{', '.join(map(str, bad))}]", arr[tuple(bad)], "must be finite")
    return arr


@dataclass(frozen=True, slots=True)
class PeriodicTable:
    """A periodic function of time given by equally spaced samples over one period.

    ``values[i]`` sits at period fraction ``i / len(values)``; the sample at fraction 1
    is ``values[0]`` again (not repeated). Between samples the function is linear:

    .. math::
        k(t) = v_{i_0} + w (v_{i_0 + 1} - v_{i_0}),\\quad
        p = \\operatorname{frac}(r t + \\varphi) N,\\ i_0 = \\lfloor p \\rfloor,\\ w = p - i_0

    Parameters
    ----------
    values : array_like, shape (N,)
        Samples over one period [any unit, N/m for a mesh], N >= 1.
    rate : float
        Periods per second [1/s], >= 0 (0: constant at ``values`` at ``phase``).
    phase : float
        Period fraction at t = 0 [-].
    """

    values: np.ndarray
    rate: float
    phase: float = 0.0

    def __post_init__(self):
        v = _finite_array("values", self.values)
        if v.ndim != 1 or v.size < 1:
            raise ParameterError("values", v.shape, "must be a non-empty one-dimensional array")
        v = v.copy()
        v.setflags(write=False)
        object.__setattr__(self, "values", v)
        if not (isinstance(self.rate, (int, float)) and math.isfinite(self.rate) and self.rate >= 0):
            raise ParameterError("rate", self.rate, "must be a finite number >= 0 periods/s")
        if not (isinstance(self.phase, (int, float)) and math.isfinite(self.phase)):
            raise ParameterError("phase", self.phase, "must be a finite number (period fraction)")

    @property
    def mean(self) -> float:
        """Time average of the interpolated function (the mean of the samples)."""
        return float(np.mean(self.values))

    def __call__(self, t) -> np.ndarray:
        """Evaluate at times ``t`` [s] (numpy; the kernels do the same in compiled code)."""
        t = np.asarray(t)
        n = self.values.size
        x = self.phase + self.rate * t
        pos = (x - np.floor(x)) * n
        i0 = np.minimum(np.floor(pos).astype(np.int64), n - 1)
        w = pos - i0
        v = self.values.astype(np.result_type(t, float))
        return v[i0] + w * (v[(i0 + 1) % n] - v[i0])


@dataclass(frozen=True, slots=True)
class LinearSystem:
    """M x'' + (C + sum_j c_j b_j b_j^T) x' + (K0 + sum_j k_j(t) b_j b_j^T) x = load.

    Parameters
    ----------
    M : ndarray, shape (n, n)
        Mass matrix, symmetric positive definite [kg, kg m^2].
    K0 : ndarray, shape (n, n)
        Constant stiffness, symmetric positive semi-definite [N/m, N m/rad].
    B : ndarray, shape (m, n)
        One row b_j per time-varying rank-1 term.
    tables : tuple of PeriodicTable, length m
        k_j(t) for each row of B.
    load : ndarray, shape (n,)
        Constant load vector f.
    C : ndarray, shape (n, n), optional
        Constant damping (not along the terms) [N s/m]; zero when omitted.
    term_damping : ndarray, shape (m,), optional
        c_j, viscous damping along each b_j; zero when omitted.
    unilateral : array_like of bool, shape (m,), optional
        Which terms act only in contact (module docstring); none when omitted.
    clock : Clock, optional
        Variable-speed operation (:mod:`geardiag.solve.clock`): the tables are read at
        phase_j + rate_j tau(t) and the load is ``load + sum_q g_q(t) e_q``; without it the
        tables are read at phase_j + rate_j t and the load is constant.
    """

    M: np.ndarray
    K0: np.ndarray
    B: np.ndarray
    tables: tuple[PeriodicTable, ...]
    load: np.ndarray
    C: np.ndarray | None = None
    term_damping: np.ndarray | None = None
    unilateral: np.ndarray | None = None
    clock: Clock | None = None
    n: int = field(init=False)
    m: int = field(init=False)

    def __post_init__(self):
        M = _finite_array("M", self.M)
        if M.ndim != 2 or M.shape[0] != M.shape[1] or M.shape[0] < 1:
            raise ParameterError("M", M.shape, "must be a square matrix")
        n = M.shape[0]
        K0 = _finite_array("K0", self.K0, (n, n))
        B = _finite_array("B", np.atleast_2d(self.B))
        if B.ndim != 2 or B.shape[1] != n:
            raise ParameterError("B", B.shape, f"must have shape (m, {n}): one row per rank-1 term")
        m = B.shape[0]
        tables = tuple(self.tables)
        if len(tables) != m or not all(isinstance(t, PeriodicTable) for t in tables):
            raise ParameterError("tables", len(tables), f"needs one PeriodicTable per row of B ({m})")
        load = _finite_array("load", self.load, (n,))
        C = np.zeros((n, n)) if self.C is None else _finite_array("C", self.C, (n, n))
        c = np.zeros(m) if self.term_damping is None else _finite_array("term_damping", self.term_damping, (m,))
        if np.any(c < 0):
            raise ParameterError("term_damping", c.tolist(), "must be >= 0")
        u = np.zeros(m, dtype=bool) if self.unilateral is None else np.asarray(self.unilateral)
        if u.shape != (m,) or u.dtype != bool:
            raise ParameterError("unilateral", np.asarray(self.unilateral).tolist(),
                                 f"must be {m} booleans, one per row of B")
        if self.clock is not None:
            if not isinstance(self.clock, Clock):
                raise ParameterError("clock", type(self.clock).__name__, "must be a geardiag.solve.clock.Clock or None")
            if self.clock.vectors.shape[1] != n:
                raise ParameterError("clock.vectors", self.clock.vectors.shape,
                                     f"must have one entry per DOF ({n}) in each load vector")
        for name, a in (("M", M), ("K0", K0), ("C", C)):
            if not np.allclose(a, a.T, rtol=1e-12, atol=0):
                raise ParameterError(name, "(matrix)", "must be symmetric")
        try:
            np.linalg.cholesky(M)
        except np.linalg.LinAlgError:
            raise ParameterError("M", "(matrix)", "must be positive definite") from None
        for name, a in (("M", M), ("K0", K0), ("B", B), ("load", load), ("C", C), ("term_damping", c),
                        ("unilateral", u.copy())):
            a.setflags(write=False)
            object.__setattr__(self, name, a)
        object.__setattr__(self, "tables", tables)
        object.__setattr__(self, "n", n)
        object.__setattr__(self, "m", m)

    def stiffness(self, k) -> np.ndarray:
        """K0 + B^T diag(k) B for term stiffnesses ``k``."""
        k = np.asarray(k)
        return self.K0 + self.B.T @ (k[:, None] * self.B)

    def damping(self, gate=None) -> np.ndarray:
        """The damping matrix C + B^T diag(gate c) B; ``gate`` (0/1 per term) defaults to all in contact."""
        c = self.term_damping if gate is None else self.term_damping * np.asarray(gate)
        return self.C + self.B.T @ (c[:, None] * self.B)

    def constant_damping(self) -> np.ndarray:
        """The part of the damping that never changes: C + B^T diag(c) B over the bilateral terms."""
        return self.damping(~self.unilateral)

    def stiffness_at(self, t: float) -> np.ndarray:
        return self.stiffness(term_stiffness(self, t))

    @property
    def mean_stiffness(self) -> np.ndarray:
        """K0 + B^T diag(mean k_j) B, the time-averaged stiffness matrix."""
        return self.stiffness(np.array([t.mean for t in self.tables]))


@dataclass(frozen=True, slots=True)
class Solution:
    """Recorded response: samples at ``time``; a variable not asked for is None.

    ``displacement``, ``velocity``: shape (samples, n); ``force``, ``stiffness``:
    shape (samples, m); a batch adds a leading scenario axis. ``step`` is the
    integration step of each sample. ``separated``, shape (m,) (a batch: (scenarios, m)):
    of the ``steps`` steps integrated, how many ended with the term out of contact (0 for
    a bilateral term); ``separated / steps`` is the fraction of time without contact.
    ``ambiguous``: steps in which a contact state flipped back and forth and was taken
    open (:func:`settle`): a separation inside the step, under damping.
    """

    time: np.ndarray
    step: np.ndarray
    displacement: np.ndarray | None
    velocity: np.ndarray | None
    force: np.ndarray | None
    stiffness: np.ndarray | None
    method: str
    dt: float
    steps: int = 0
    separated: np.ndarray | None = None
    ambiguous: np.ndarray | None = None


def recording(steps: int, every: int, start: int) -> np.ndarray:
    """Steps at which a sample is taken: start, start + every, ... <= steps."""
    for name, value, low in (("steps", steps, 1), ("output_every", every, 1), ("output_start", start, 0)):
        if not (isinstance(value, (int, np.integer)) and value >= low):
            raise ParameterError(name, value, f"must be an integer >= {low}")
    if start > steps:
        raise ParameterError("output_start", start, f"must not exceed the number of steps ({steps})")
    return np.arange(start, steps + 1, every, dtype=np.int64)


def solve_dense(A, b):
    """Dense solve in A's precision (numpy's LAPACK for float64, elimination otherwise)."""
    if A.dtype == np.float64:
        return np.linalg.solve(A, b)
    A = A.copy()
    b = b.copy()
    n = A.shape[0]
    for k in range(n):  # Gaussian elimination with partial pivoting, any float dtype
        p = k + int(np.argmax(np.abs(A[k:, k])))
        if p != k:
            A[[k, p]] = A[[p, k]]
            b[[k, p]] = b[[p, k]]
        f = A[k + 1:, k] / A[k, k]
        A[k + 1:, k:] -= f[:, None] * A[k, k:]
        b[k + 1:] -= f * b[k]
    x = np.empty_like(b)
    for k in range(n - 1, -1, -1):
        x[k] = (b[k] - A[k, k + 1:] @ x[k + 1:]) / A[k, k]
    return x


def table_time(system: LinearSystem, t):
    """The time the tables are read at: ``t`` [s], or the clock's tau(t) (:mod:`geardiag.solve.clock`)."""
    return t if system.clock is None else system.clock.time(t)


def term_stiffness(system: LinearSystem, t: float, dtype=np.float64) -> np.ndarray:
    """k_j at one instant ``t`` [s]: each table at ``table_time(system, t)``."""
    tt = table_time(system, t)
    return np.array([tab(tt) for tab in system.tables], dtype=dtype)


def load_at(system: LinearSystem, t: float, dtype=np.float64) -> np.ndarray:
    """f(t): the constant ``load``, plus the clock's sum_q g_q(t) e_q when there is one."""
    f = np.asarray(system.load, dtype=dtype)
    return f if system.clock is None else f + np.asarray(system.clock.load(float(t)), dtype=dtype)


def check_clock(systems, dt: float, steps: int) -> None:
    """ParameterError unless every system has a clock or none, and each clock covers steps x dt to half a step.

    A duration rounded to whole steps (:func:`geardiag.pipeline.simulate`: round(duration / dt))
    may end up to half a step past the clock built for that duration; the clock's last interval
    is extended that far, linearly (:meth:`~geardiag.solve.clock.Clock.time`: the knot index is
    clamped to the last interval). Before, a grid case
    of 61.9977 s, not a whole number of 5 us steps, was refused: "must cover the integrated time".
    """
    clocks = [s.clock for s in systems]
    if any(c is None for c in clocks) and not all(c is None for c in clocks):
        raise ParameterError("clock", [c is not None for c in clocks], "must be given for every system or none")
    for c in clocks:
        if c is not None:
            c.check_covers(steps * dt, slack=0.5 * dt)
    if clocks[0] is not None:
        shapes = {(c.rate.size, c.gains.shape[0]) for c in clocks}
        if len(shapes) > 1:
            raise ParameterError("clock", sorted(shapes), "every scenario of a batch needs clocks of the same knots "
                                                          "and load vectors")


def term_forces(system: LinearSystem, x, v, t: float, gate=None) -> tuple[np.ndarray, np.ndarray]:
    """Per-term force g_j (k_j(t) b_j.x + c_j b_j.v) and the stiffnesses k_j(t) at one instant.

    ``gate`` g_j: the contact states (all in contact when omitted).
    """
    k = term_stiffness(system, t)
    force = k * (system.B @ x) + system.term_damping * (system.B @ v)
    return (force if gate is None else np.asarray(gate) * force), k


def gated_matrices(system: LinearSystem, dtype=np.float64):
    """M, B, f in ``dtype`` and the functions K(k, gate), C(gate) of the numpy reference schemes.

    K(k, gate) = K0 + B^T diag(gate k) B and C(gate) = C + B^T diag(gate c) B: the terms out
    of contact (gate 0) removed.
    """
    M, C, K0, B, f = (np.asarray(a, dtype=dtype) for a in (system.M, system.C, system.K0, system.B, system.load))
    c = np.asarray(system.term_damping, dtype=dtype)

    def K(k, gate):
        return K0 + B.T @ ((k * gate)[:, None] * B)

    def Cg(gate):
        return C + B.T @ ((c * gate)[:, None] * B)

    return M, B, f, K, Cg


def contact_iterations(unilateral: int) -> int:
    """Solves per step at most while the contact states of ``unilateral`` terms settle (:func:`settle`)."""
    return 3 * unilateral + 2


def contact(system: LinearSystem, s, sdot, k) -> np.ndarray:
    """Contact states g_j (1.0 or 0.0) from deflections s_j, their rates and stiffnesses k_j.

    A bilateral term is always in contact; a unilateral one while s_j > 0 and
    k_j s_j + c_j sdot_j > 0 (module docstring).
    """
    s, sdot, k = (np.asarray(a) for a in (s, sdot, k))
    touching = (s > 0) & (k * s + system.term_damping * sdot > 0)
    return np.where(system.unilateral, touching, True).astype(s.dtype if s.dtype.kind == "f" else float)


def settle(solve_with, gate):
    """The contact states a step reproduces: solve with ``gate``, re-solve with what it gives, ...

    ``solve_with(gate)`` returns ``(result, states)``: the step solved with contact states
    ``gate`` and the contact states of that solution. Stops when they agree: the usual
    first solve, or one more where a contact opens or closes (a semi-smooth Newton
    iteration on the piecewise-linear step; for one undamped term it settles after at most
    one change, since the term's deflection at the end of the step has the same sign with
    and without its spring). A term whose state has changed twice within the step is
    ambiguous: the event lies inside the step, where with damping neither state reproduces
    itself (closed, the force at the end of the step would pull; open, the would-be force
    pushes). It is taken open, so no force is ever tensile, and it closes again at a later
    step if it has to. Each term changes at most three times, so this ends within
    :func:`contact_iterations` solves. Returns ``(result, gate, ambiguous)``: the last solve,
    the states it used, and whether any term was taken open that way.
    """
    gate = np.asarray(gate)
    changes = np.zeros(gate.shape, dtype=int)
    for _ in range(contact_iterations(gate.size)):
        result, states = solve_with(gate)
        states = np.where(changes >= 2, 0, states).astype(gate.dtype)
        changed = states != gate
        if not changed.any():
            break
        changes += changed
        gate = states
    return result, gate, bool(np.any(changes >= 2))


SCALE_SPREAD = 1e12
"""Largest ratio of K_mean's diagonal terms read as one drivetrain's: with double precision's 2.2e-16, a
solve then keeps the softest terms to about 1e-4 of themselves."""


def static_state(system: LinearSystem) -> np.ndarray:
    """Solution of K_mean x = f (mean of each table); minimum-norm if K_mean is singular.

    For a singular K_mean (a free rigid-body motion) the load must have no component
    along the null space, otherwise no static state exists.
    """
    K = system.mean_stiffness
    x, *_ = scipy.linalg.lstsq(K, system.load)
    residual = np.linalg.norm(K @ x - system.load)
    if residual > 1e-9 * max(np.linalg.norm(system.load), 1e-300):
        diagonal = np.abs(np.diag(K))
        spread = diagonal.max() / diagonal[diagonal > 0].min() if np.any(diagonal > 0) else 0.0
        if spread > SCALE_SPREAD:  # not a free motion: terms so far apart that double precision loses the soft ones
            raise ParameterError("drivetrain", f"K_mean's diagonal spans {spread:.3g}",
                                 f"more than the {SCALE_SPREAD:g} double precision holds apart, so K_mean is "
                                 "numerically singular: a stiffness, base radius or bearing stiffness is out of scale "
                                 "(the built-in drivetrains' span 4e2 to 2e4)")
        raise ParameterError("load", system.load.tolist(),
                             "has a component along a free rigid-body motion of K_mean: no static state exists")
    return x


def natural_frequencies(system: LinearSystem) -> np.ndarray:
    """Undamped natural frequencies [Hz] with the mean stiffness: K_mean phi = w^2 M phi."""
    w2 = scipy.linalg.eigh(system.mean_stiffness, system.M, eigvals_only=True)
    return np.sqrt(np.clip(w2, 0.0, None)) / (2 * np.pi)


STEPS_PER_PERIOD = {"houbolt": 20, "newmark": 20, "fox-goodwin": 10}
"""Fewest integration steps per period a scheme needs to represent a frequency (see check_time_step)."""


def check_time_step(dt: float, duration: float, highest_hz: float, bandwidth_hz: float | None = None,
                    shortest_duration: tuple[float, str] | None = None, field_prefix: str = "",
                    method: str = "houbolt") -> None:
    """Errors for unusable time settings, warnings for ones too coarse to trust.

    Errors (ParameterError naming field, value, valid range): ``dt`` or ``duration``
    not finite or <= 0, ``dt`` >= ``duration``, ``duration`` below
    ``shortest_duration = (seconds, what)``.

    Warnings (:class:`TimeStepWarning`): fewer than ``STEPS_PER_PERIOD[method]`` steps per
    period of the highest natural frequency ``highest_hz`` or of the output bandwidth
    ``bandwidth_hz``. At 20 steps per period Houbolt lengthens the period by 3.9 % and
    loses 7 % of the amplitude per period, at 128 (7.8 kHz at dt = 1e-6 s) 0.11 % and
    0.04 % (roots of its characteristic polynomial (2 + W^2) z^3 - 5 z^2 + 4 z - 1 = 0,
    W = omega dt; :func:`geardiag.solve.houbolt.spectral_error`); below 20 a mode is
    no longer represented, only damped away. The Newmark schemes (gamma = 1/2) lose no
    amplitude and have cos(Omega dt) = 1 - W^2 / (2 (1 + beta W^2)): average
    acceleration (beta = 1/4) lengthens the period by 0.82 % at 20 steps, Fox-Goodwin
    (beta = 1/12, fourth order) shortens it by 0.033 % at 10 steps, less than Houbolt's
    error at 128.
    """
    p = field_prefix
    for name, value in (("dt_s", dt), ("duration_s", duration)):
        if not (isinstance(value, (int, float, np.floating)) and math.isfinite(value) and value > 0):
            raise ParameterError(p + name, value, "must be a finite number > 0 s")
    if dt >= duration:
        raise ParameterError(p + "dt_s", dt, f"must be shorter than the duration ({duration} s)")
    if shortest_duration is not None:
        seconds, what = shortest_duration
        if duration < seconds:
            raise ParameterError(p + "duration_s", duration, f"must be at least {what} ({seconds:.6g} s)")
    least = STEPS_PER_PERIOD.get(method, max(STEPS_PER_PERIOD.values()))
    for hz, what in ((highest_hz, "of the highest natural frequency"), (bandwidth_hz, "at the output bandwidth")):
        if hz and hz > 0 and dt * hz * least > 1.0 + 1e-12:
            warnings.warn(
                f"{p}dt_s = {dt:g} s gives {1 / (dt * hz):.1f} steps per period {what} ({hz:.6g} Hz); "
                f"{method} needs at least {least} (dt <= {1 / (least * hz):.3g} s) to resolve it",
                TimeStepWarning, stacklevel=2)


class InstabilityWarning(RuntimeWarning):
    """The response grows: the time-varying system is (parametrically) unstable."""


GROWTH_LIMIT = 3.0


def check_growth(values: np.ndarray, what: str = "response") -> float:
    """Warn when the fluctuation of ``values`` (samples along axis 0) grows through the record.

    Splits the record into tenths and compares the standard deviation about the mean of
    the last tenth with the largest of the first five, per column; above ``GROWTH_LIMIT``
    = 3 it warns with :class:`InstabilityWarning` (a start-up transient is largest early,
    so it does not trigger). An undamped linear system with periodic stiffness is unstable
    near its parametric (combination) resonances, f_i + f_j = k f_mesh, which the many
    harmonics of a TVMS nearly always hit; damping beyond the tongues' threshold removes the
    growth. Returns the largest ratio (NaN for fewer than 1000 samples). Non-finite values
    raise FloatingPointError.
    """
    values = np.asarray(values)
    if not np.all(np.isfinite(values)):
        raise FloatingPointError(f"the {what} overflowed: the time-varying system is unstable; add damping "
                                 "(simulation.damping) or check the stiffness and time step")
    if values.shape[0] < 1000:
        return float("nan")
    tenth = values.shape[0] // 10
    spread = np.array([np.std(values[i * tenth:(i + 1) * tenth], axis=0) for i in range(10)])
    floor = 1e-12 * np.max(np.abs(values)) + 1e-300
    ratio = float(np.max(spread[9] / np.maximum(spread[:5].max(axis=0), floor)))
    if ratio > GROWTH_LIMIT:
        warnings.warn(f"the {what} grows {ratio:.3g}-fold from the first half to the last tenth of the record: "
                      "the undamped time-varying system is parametrically unstable; add damping "
                      "(simulation.damping, e.g. mesh_ratio = 0.02 as the built-in configurations)",
                      InstabilityWarning, stacklevel=3)
    return ratio
