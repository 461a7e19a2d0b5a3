"""The integrators on problems with known answers (no gears): closed forms, order, precision.

Houbolt and Newmark are checked against the exact response of a one-DOF oscillator, for
their order of convergence, the compiled kernels against the plain numpy versions of the
same schemes, the batch kernel against the single one, the increment form against an
extended-precision run, the elimination order for fill-in, and bad input for errors that
name field, value and what is valid.
"""

import os
import subprocess
import sys
import textwrap
import warnings
from pathlib import Path

import numpy as np
import pytest

from geardiag import solve
from geardiag.errors import ParameterError
from geardiag.solve import LinearSystem, PeriodicTable, fox_goodwin, houbolt
from geardiag.solve.structure import elimination_order, structure

METHODS = ("houbolt", "newmark", "fox-goodwin")


def oscillator(m=2.0, k=50.0, f=1.0, c=0.0, term_damping=False):
    """m x'' + c x' + k x = f as a one-term system: K0 = 0, b = 1, constant table k."""
    table = PeriodicTable(np.array([k]), 0.0)
    if term_damping:
        return LinearSystem(M=[[m]], K0=[[0.0]], B=[[1.0]], tables=(table,), load=[f], term_damping=[c])
    return LinearSystem(M=[[m]], K0=[[0.0]], B=[[1.0]], tables=(table,), load=[f], C=[[c]])


def step_response(t, m, k, f, c=0.0):
    """Exact response from rest to a step load f (underdamped)."""
    wn = np.sqrt(k / m)
    zeta = c / (2 * np.sqrt(k * m))
    wd = wn * np.sqrt(1 - zeta**2)
    return f / k * (1 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta / np.sqrt(1 - zeta**2) * np.sin(wd * t)))


def chain(n_masses=4, tables=None, rng=None):
    """A grounded spring chain with time-varying springs between neighbours."""
    rng = rng or np.random.default_rng(1)
    n = n_masses
    M = np.diag(rng.uniform(1.0, 3.0, n))
    K0 = np.zeros((n, n))
    K0[0, 0] = 40.0
    B = np.zeros((n - 1, n))
    for j in range(n - 1):
        B[j, j], B[j, j + 1] = 1.0, -1.0
    if tables is None:
        x = np.arange(64) / 64
        tables = tuple(PeriodicTable(100.0 * (1 + 0.3 * np.sin(2 * np.pi * x) + 0.1 * (x < 0.5)), 3.0 + j,
                                     0.25 * j) for j in range(n - 1))
    load = np.zeros(n)
    load[-1] = 5.0
    return LinearSystem(M=M, K0=K0, B=B, tables=tables, load=load)


# -- Houbolt's formulas --------------------------------------------------------------

def test_houbolt_difference_weights_sum_to_zero():
    assert houbolt.VELOCITY_WEIGHTS.sum() == pytest.approx(0.0, abs=1e-15)
    assert houbolt.ACCELERATION_WEIGHTS.sum() == 0.0


@pytest.mark.parametrize("p", [0, 1, 2, 3])
def test_houbolt_differences_are_exact_for_cubics(p):
    """Eqs. (27), (28) at t_{i+1} from x at t_{i+1}, t_i, t_{i-1}, t_{i-2} (cubic interpolation)."""
    dt, t1 = 0.1, 1.0
    t = t1 - dt * np.arange(4)
    x = t**p
    v_exact = p * t1 ** (p - 1) if p else 0.0
    a_exact = p * (p - 1) * t1 ** (p - 2) if p > 1 else 0.0
    assert houbolt.VELOCITY_WEIGHTS @ x / dt == pytest.approx(v_exact, abs=1e-12)
    assert houbolt.ACCELERATION_WEIGHTS @ x / dt**2 == pytest.approx(a_exact, abs=1e-10)


def test_increment_coefficients_are_the_partial_sums():
    assert np.allclose(houbolt.INCREMENT_ACCELERATION, [2, -3, 1])
    assert np.allclose(houbolt.INCREMENT_VELOCITY * 6, [11, -7, 2])


def test_houbolt_spectral_error_shrinks_with_steps_per_period():
    coarse, fine = houbolt.spectral_error(20), houbolt.spectral_error(128)
    assert 0 < fine[0] < coarse[0] and 0 < fine[1] < coarse[1]
    assert fine[0] < 2e-3 and fine[1] < 1e-3


# -- closed forms and order ------------------------------------------------------------

@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("c", [0.0, 1.0], ids=["undamped", "damped"])
def test_one_dof_step_load_matches_closed_form(method, c):
    """Error within the scheme's own period error: 2 pi (periods) (elongation), plus slack."""
    m, k, f = 2.0, 50.0, 1.0
    period, per_period, periods = 2 * np.pi / np.sqrt(k / m), 400, 5
    dt = period / per_period
    sol = solve.integrate(oscillator(m, k, f, c), dt, per_period * periods, method=method)
    exact = step_response(sol.time, m, k, f, c)
    error = np.max(np.abs(sol.displacement[:, 0] - exact)) / (f / k)
    W = 2 * np.pi / per_period
    elongation = {"houbolt": houbolt.spectral_error(per_period)[0], "newmark": W**2 / 12,  # trapezoidal rule
                  "fox-goodwin": abs(fox_goodwin.period_elongation(per_period))}[method]
    predicted = 2 * np.pi * periods * elongation
    assert error < 1.5 * predicted + 1e-5, f"{method}: {error:.2e} of the static deflection, {predicted:.2e} expected"


def test_term_damping_equals_the_same_damping_in_C():
    a = solve.integrate(oscillator(c=1.0), 1e-3, 3000)
    b = solve.integrate(oscillator(c=1.0, term_damping=True), 1e-3, 3000)
    assert np.allclose(a.displacement, b.displacement, rtol=0, atol=1e-14)
    # the damping force is part of the term force: k x + c v
    assert np.allclose(b.force[:, 0], 50.0 * b.displacement[:, 0] + 1.0 * b.velocity[:, 0], atol=1e-12)


@pytest.mark.parametrize("method", METHODS)
def test_observed_order_of_convergence_is_two(method):
    m, k, f, c = 2.0, 50.0, 1.0, 0.5
    period = 2 * np.pi / np.sqrt(k / m)
    errors = []
    for per_period in (100, 200, 400):
        dt = period / per_period
        sol = solve.integrate(oscillator(m, k, f, c), dt, 3 * per_period, method=method)
        errors.append(np.max(np.abs(sol.displacement[:, 0] - step_response(sol.time, m, k, f, c))))
    order = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(np.abs(order - 2.0) < 0.15), f"{method}: observed orders {order}"


def test_fox_goodwin_converges_at_fourth_order_undamped():
    """Numerov's formula: positions of an undamped oscillator at O(dt^4) (with damping: O(dt^2), above)."""
    m, k, f = 2.0, 50.0, 1.0
    period = 2 * np.pi / np.sqrt(k / m)
    errors = []
    for per_period in (20, 40, 80):
        dt = period / per_period
        sol = solve.integrate(oscillator(m, k, f), dt, 3 * per_period, method="fox-goodwin")
        errors.append(np.max(np.abs(sol.displacement[:, 0] - step_response(sol.time, m, k, f))))
    order = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(np.abs(order - 4.0) < 0.15), f"observed orders {order}"


def test_fox_goodwin_period_error_is_fourth_order_and_matches_a_long_run():
    """The period comes out short by (omega dt)^4 / 480 (the trapezoidal rule: long by (omega dt)^2 / 12)."""
    assert fox_goodwin.period_elongation(64) == pytest.approx(-((2 * np.pi / 64) ** 4) / 480, rel=0.02)
    m, k = 1.0, (2 * np.pi) ** 2  # period 1 s
    per_period, periods = 16, 400
    sol = solve.integrate(oscillator(m, k, 0.0), 1 / per_period, per_period * periods, method="fox-goodwin",
                          x0=[1.0], keep=("displacement",))
    x = sol.displacement[:, 0]
    i = np.flatnonzero((x[:-1] > 0) & (x[1:] <= 0))
    crossings = (i + x[i] / (x[i] - x[i + 1])) / per_period  # downward zero crossings [s], interpolated
    measured = (crossings[-1] - crossings[0]) / (len(crossings) - 1)  # the scheme's period [s]
    assert measured - 1 == pytest.approx(fox_goodwin.period_elongation(per_period), rel=0.05, abs=2e-5)


def test_fox_goodwin_stability_limit_is_sqrt_6():
    """Stable for omega dt < sqrt(6), growing just above; the integrator refuses a step beyond it."""
    def amplitude(omega_dt):
        system = oscillator(1.0, 1.0, 0.0)
        sol = newmark_family(system, omega_dt, fox_goodwin.BETA)
        return np.max(np.abs(sol))

    assert amplitude(0.99 * np.sqrt(6)) < 1.01 and amplitude(1.01 * np.sqrt(6)) > 10
    with pytest.raises(ParameterError, match=r"dt.*must be below .* sqrt\(6\)"):
        solve.integrate(oscillator(1.0, 1.0, 0.0), 1.01 * np.sqrt(6), 10, method="fox-goodwin")


def newmark_family(system, dt, beta, steps=2000):
    """x of the numpy Newmark (gamma = 1/2, ``beta``) from x0 = 1: the scheme without the kernel's guard."""
    from geardiag.solve import newmark

    return newmark.reference(system, dt, steps, x0=[1.0], beta=beta).displacement[:, 0]


# -- compiled kernels against numpy, batch against single ---------------------------------

@pytest.mark.parametrize("method", METHODS)
def test_kernel_agrees_with_numpy_reference(method):
    system = chain()
    sol = solve.integrate(system, 2e-3, 400, method=method)
    ref = solve.scheme(method).reference(system, 2e-3, 400)
    for name in ("displacement", "velocity", "force", "stiffness"):
        a, b = getattr(sol, name), getattr(ref, name)
        assert np.max(np.abs(a - b)) <= 1e-11 * np.max(np.abs(b)), name


@pytest.mark.parametrize("method", METHODS)
def test_batch_agrees_with_single_runs(method):
    rng = np.random.default_rng(3)
    base = chain()
    systems = []
    for q in range(5):
        tables = tuple(PeriodicTable(t.values * rng.uniform(0.8, 1.2), t.rate * rng.uniform(0.5, 1.5), t.phase)
                       for t in base.tables)
        systems.append(LinearSystem(M=base.M, K0=base.K0, B=base.B, tables=tables, load=base.load * (q + 1)))
    batch = solve.integrate_batch(systems, 2e-3, 300, method=method, output_every=7, output_start=10)
    for q, system in enumerate(systems):
        single = solve.integrate(system, 2e-3, 300, method=method, output_every=7, output_start=10)
        for name in ("displacement", "velocity", "force", "stiffness"):
            a, b = getattr(batch, name)[q], getattr(single, name)
            assert np.max(np.abs(a - b)) <= 1e-14 * np.max(np.abs(b)), (q, name)


def test_output_sampling_and_keep():
    system = chain()
    full = solve.integrate(system, 2e-3, 100)
    part = solve.integrate(system, 2e-3, 100, output_every=10, output_start=15, keep=("force",))
    assert part.step.tolist() == list(range(15, 101, 10))
    assert part.displacement is None and part.velocity is None and part.stiffness is None
    assert np.array_equal(part.force, full.force[15::10])
    assert np.allclose(part.time, part.step * 2e-3)


def test_progress_is_reported_to_the_end():
    calls = []
    solve.integrate(chain(), 1e-3, 1000, keep=("force",), output_every=100,
                    progress=lambda done, total: calls.append((done, total)))
    assert calls and calls[-1] == (1000, 1000)


# -- precision of the increment form --------------------------------------------------------

def stiff_system():
    """A heavy, stiffly coupled chain: M/dt^2 x far above the load, as the rotor of a drivetrain."""
    M = np.diag([4.18e6, 57.7, 0.86])
    K0 = np.array([[7.19e7, -7.19e7, 0], [-7.19e7, 7.19e7 + 1.4e7, 0], [0, 0, 1.4e7]])
    B = np.array([[0.0, 0.43, -0.11]])
    x = np.arange(360) / 360
    table = PeriodicTable(5e9 * np.where(x < 0.6, 1.12, 0.82), 25.2)
    return LinearSystem(M=M, K0=K0, B=B, tables=(table,), load=[2.5e5, 0.0, -1e4])


def test_increment_form_agrees_with_extended_precision_textbook_form_does_not():
    system, dt, steps = stiff_system(), 1e-6, 3000
    exact = houbolt.reference(system, dt, steps, dtype=np.longdouble)
    increment = houbolt.reference(system, dt, steps)
    textbook = houbolt.reference(system, dt, steps, textbook=True)
    kernel = solve.integrate(system, dt, steps)
    scale = np.max(np.abs(exact.force.astype(float)))

    def err(sol):
        return np.max(np.abs(sol.force - exact.force.astype(float))) / scale

    assert err(increment) <= 1e-10 and err(kernel) <= 1e-10
    assert err(textbook) > 100 * err(increment)


# -- structure ---------------------------------------------------------------------------

def test_chain_with_a_group_is_eliminated_without_fill():
    # carrier 0 - planets 1..3 - sun 4 (each planet coupled to carrier and sun, carrier-sun too), chain 4-5-6-7
    n = 8
    A = np.eye(n, dtype=bool)
    for a, b in [(0, 1), (0, 2), (0, 3), (1, 4), (2, 4), (3, 4), (0, 4), (4, 5), (5, 6), (6, 7)]:
        A[a, b] = A[b, a] = True
    order, fill = elimination_order(A)
    assert fill == 0 and sorted(order.tolist()) == list(range(n))


def test_a_cycle_needs_fill_and_the_factor_stays_exact():
    n = 5
    A = np.eye(n, dtype=bool)
    for a in range(n):
        A[a, (a + 1) % n] = A[(a + 1) % n, a] = True
    _, fill = elimination_order(A)
    assert fill > 0
    B = np.zeros((n, n))
    for j in range(n):
        B[j, j], B[j, (j + 1) % n] = 1.0, -1.0
    tables = tuple(PeriodicTable(np.array([10.0, 30.0, 20.0]), 2.0 + j) for j in range(n))
    system = LinearSystem(M=np.diag(np.arange(1.0, n + 1)), K0=np.eye(n), B=B, tables=tables,
                          load=np.arange(n, dtype=float))
    assert structure(system).fill == fill
    sol = solve.integrate(system, 1e-2, 200)
    ref = houbolt.reference(system, 1e-2, 200)
    assert np.max(np.abs(sol.displacement - ref.displacement)) < 1e-12 * np.max(np.abs(ref.displacement))


# -- errors ------------------------------------------------------------------------------

def test_unknown_method_is_rejected():
    with pytest.raises(ParameterError, match="method.*'leapfrog'.*houbolt, newmark"):
        solve.integrate(oscillator(), 1e-3, 10, method="leapfrog")


@pytest.mark.parametrize("kwargs, field", [
    (dict(values=np.array([1.0, np.nan]), rate=1.0), "values"),
    (dict(values=np.array([1.0]), rate=-1.0), "rate"),
    (dict(values=np.array([1.0]), rate=1.0, phase=np.inf), "phase"),
])
def test_bad_table_names_the_field(kwargs, field):
    with pytest.raises(ParameterError) as info:
        PeriodicTable(**kwargs)
    assert info.value.field.startswith(field)


def test_non_finite_matrix_and_wrong_shapes_are_rejected():
    with pytest.raises(ParameterError, match=r"K0\[0, 0\]"):
        LinearSystem(M=[[1.0]], K0=[[np.inf]], B=[[1.0]], tables=(PeriodicTable(np.ones(1), 0.0),), load=[0.0])
    with pytest.raises(ParameterError, match="tables"):
        LinearSystem(M=[[1.0]], K0=[[0.0]], B=[[1.0]], tables=(), load=[0.0])
    with pytest.raises(ParameterError, match="M.*positive definite"):
        LinearSystem(M=[[-1.0]], K0=[[0.0]], B=[[1.0]], tables=(PeriodicTable(np.ones(1), 0.0),), load=[0.0])


@pytest.mark.parametrize("dt, duration, field", [(0.0, 1.0, "dt_s"), (-1e-6, 1.0, "dt_s"), (np.nan, 1.0, "dt_s"),
                                                 (1e-3, np.inf, "duration_s"), (2.0, 1.0, "dt_s")])
def test_time_step_guard_errors(dt, duration, field):
    with pytest.raises(ParameterError) as info:
        solve.check_time_step(dt, duration, highest_hz=10.0, field_prefix="simulation.")
    assert info.value.field == f"simulation.{field}"


def test_time_step_guard_duration_and_warnings():
    with pytest.raises(ParameterError, match=r"duration_s = 0.01: must be at least one mesh period"):
        solve.check_time_step(1e-6, 0.01, 100.0, shortest_duration=(0.04, "one mesh period"))
    with pytest.warns(solve.TimeStepWarning, match="highest natural frequency"):
        solve.check_time_step(1e-5, 1.0, highest_hz=8000.0)
    with pytest.warns(solve.TimeStepWarning, match="output bandwidth"):
        solve.check_time_step(1e-5, 1.0, highest_hz=10.0, bandwidth_hz=20000.0)


def test_time_step_rule_follows_the_scheme():
    """15.6 steps per period of 12.8 kHz: too few for Houbolt (20), enough for Fox-Goodwin (10)."""
    with pytest.warns(solve.TimeStepWarning, match="houbolt needs at least 20"):
        solve.check_time_step(5e-6, 1.0, highest_hz=10.0, bandwidth_hz=12_800.0, method="houbolt")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        solve.check_time_step(5e-6, 1.0, highest_hz=10.0, bandwidth_hz=12_800.0, method="fox-goodwin")
    with pytest.warns(solve.TimeStepWarning, match="fox-goodwin needs at least 10"):
        solve.check_time_step(5e-6, 1.0, highest_hz=10.0, bandwidth_hz=25_600.0, method="fox-goodwin")


def test_growth_check_warns_on_growth_only():
    t = np.linspace(0, 10, 1000)
    with pytest.warns(solve.InstabilityWarning):
        solve.check_growth(np.exp(t) * np.sin(50 * t))
    assert solve.check_growth(np.sin(50 * t) + 3.0) < 1.5
    assert solve.check_growth(1 - np.exp(-t) * np.cos(50 * t)) < 1.0  # a decaying start-up transient
    with pytest.raises(FloatingPointError, match="overflowed"):
        solve.check_growth(np.array([1.0, np.inf]))


@pytest.mark.parametrize("method", METHODS)
def test_mathieu_principal_resonance_grows_at_its_rate(method):
    """x'' + w0^2 (1 + eps cos 2 w0 t) x = 0 grows like exp(eps w0 t / 4) (first-order theory)."""
    w0, eps = 2 * np.pi * 10.0, 0.05
    x = np.arange(512) / 512
    table = PeriodicTable(w0**2 * (1 + eps * np.cos(2 * np.pi * x)), 2 * w0 / (2 * np.pi))
    system = LinearSystem(M=[[1.0]], K0=[[0.0]], B=[[1.0]], tables=(table,), load=[0.0])
    dt, duration = 1e-4, 20.0
    with pytest.warns(solve.InstabilityWarning):
        sol = solve.integrate(system, dt, round(duration / dt), method=method, x0=[1e-3], output_every=10,
                              keep=("displacement",))
        solve.check_growth(sol.displacement)
    x = sol.displacement[:, 0]
    tenth = x.size // 10
    amplitude = [np.max(np.abs(x[i * tenth:(i + 1) * tenth])) for i in (2, 9)]
    rate = np.log(amplitude[1] / amplitude[0]) / (7 * tenth * 10 * dt)
    assert rate == pytest.approx(eps * w0 / 4, rel=0.1)


def test_static_state_solves_mean_stiffness():
    system = chain()
    x = solve.static_state(system)
    assert np.allclose(system.mean_stiffness @ x, system.load, rtol=0, atol=1e-12 * np.abs(system.load).max())


# -- compiled code cache --------------------------------------------------------------------

def test_kernels_are_cached_outside_the_package_and_not_recompiled(tmp_path):
    import geardiag

    package = Path(geardiag.__file__).parent
    assert not Path(os.environ["NUMBA_CACHE_DIR"]).resolve().is_relative_to(package.resolve())
    script = textwrap.dedent("""
        import numpy as np
        from geardiag import solve
        from geardiag.solve import LinearSystem, PeriodicTable, kernels
        s = LinearSystem(M=[[1.0, 0.1], [0.1, 2.0]], K0=[[3.0, 0], [0, 0]], B=[[1.0, -1.0]],
                         tables=(PeriodicTable(np.array([5.0, 7.0, 6.0]), 3.0),), load=[1.0, 0.0])
        solve.integrate(s, 1e-3, 50)
        mod = next(iter(kernels._loaded.values()))
        print(sum(mod.run_single.stats.cache_misses.values()), sum(mod.run_single.stats.cache_hits.values()))
    """)
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    runs = [subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True, check=True)
            for _ in range(2)]
    misses, hits = map(int, runs[1].stdout.split())
    assert misses == 0 and hits >= 1, runs[1].stdout
    assert any((tmp_path / "numba").rglob("*.nbi"))
    assert not list(package.rglob("*.nbi"))


def test_one_kernel_serves_tables_of_any_length(tmp_path):
    """A fault's stiffness table is as long as its gear's period, so a grid of faults on several
    gears has tables of several lengths: they run on one compiled kernel (a compile takes seconds),
    and each still reads its own table."""
    script = textwrap.dedent("""
        import sys
        import numpy as np
        from geardiag import solve
        from geardiag.solve import LinearSystem, PeriodicTable, kernels
        values = np.array([float(v) for v in sys.argv[1:]])
        s = LinearSystem(M=[[1.0, 0.1], [0.1, 2.0]], K0=[[3.0, 0], [0, 0]], B=[[1.0, -1.0]],
                         tables=(PeriodicTable(values, 3.0),), load=[1.0, 0.0])
        out = solve.integrate(s, 1e-3, 400, keep=("stiffness",))
        mod = next(iter(kernels._loaded.values()))
        print(sum(mod.run_single.stats.cache_misses.values()), sum(mod.run_single.stats.cache_hits.values()),
              *out.stiffness[:, 0])
    """)
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    tables = ([5.0, 7.0, 6.0], [5.0, 9.0, 6.0, 8.0, 4.0, 7.0, 5.5])
    runs = [subprocess.run([sys.executable, "-c", script, *map(str, v)], env=env, capture_output=True, text=True,
                           check=True).stdout.split() for v in tables]
    assert int(runs[1][0]) == 0 and int(runs[1][1]) >= 1, runs[1][:2]  # the second length: no new compile
    assert len(list((tmp_path / "numba" / "geardiag-kernels").glob("*.py"))) == 1
    for values, run in zip(tables, runs):  # k(t) is each table's own, linearly interpolated over its period
        t = 1e-3 * np.arange(0, 401)  # the initial sample and the 400 steps
        expected = np.interp((3.0 * t) % 1.0 * len(values), np.arange(len(values) + 1), values + values[:1])
        np.testing.assert_allclose(np.array(run[2:], dtype=float), expected, rtol=1e-12)
