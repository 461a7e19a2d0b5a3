"""The integrators on the reference drivetrain (11 DOF): modes, an independent integrator, statics.

The equations come from :func:`geardiag.pipeline.equations`; "constant stiffness" means
each mesh at its mean (Table 2 of Kumar & Roy 2022, via ``mean_mesh_stiffness``).
"""

import dataclasses

import numpy as np
import pytest
import scipy.integrate
import scipy.signal

from geardiag import pipeline, solve
from geardiag.io.config import load_case
from geardiag.model.torsional import mean_mesh_stiffness, modes, torsional_model
from geardiag.solve import LinearSystem, PeriodicTable, houbolt
from geardiag.solve.structure import pattern, structure


@pytest.fixture(scope="module")
def case():
    return load_case("kumar-roy-2022")


@pytest.fixture(scope="module")
def tvms_system(case):
    return pipeline.equations(case)[1]


def constant(case, n_planets=None):
    """The drivetrain with every mesh at its mean stiffness (one-sample tables)."""
    if n_planets is not None:
        stage = case.drivetrain.planetary[0]
        if n_planets > 4:  # 22/31/84 has room for 4 planets (2 a sin(pi/n) > tip diameter); 60/20/100 for 7
            teeth = {"sun": 60, "planet": 20, "ring": 100}
            stage = dataclasses.replace(stage, **{k: dataclasses.replace(getattr(stage, k), teeth=z, base_radius=None)
                                                  for k, z in teeth.items()})  # the involute base radii
        planetary = dataclasses.replace(stage, n_planets=n_planets)
        case = dataclasses.replace(case, drivetrain=dataclasses.replace(case.drivetrain, planetary=(planetary,)))
    model = torsional_model(case.drivetrain, case.operating)
    k, _ = mean_mesh_stiffness(case)
    tables = tuple(PeriodicTable(np.array([kj]), 0.0) for kj in k)
    return model, k, LinearSystem(model.M, model.K0, model.B, tables, model.load)


def test_spectrum_peaks_at_the_natural_frequencies(case):
    """Free vibration from a random displacement: every mode shows, and only modes show."""
    model, k, system = constant(case)
    natural = modes(model, k).frequencies_hz
    x0 = np.random.default_rng(0).normal(size=system.n) * 1e-5
    free = LinearSystem(system.M, system.K0, system.B, system.tables, np.zeros(system.n))
    dt, every, duration = 2e-6, 25, 10.0
    sol = solve.integrate(free, dt, round(duration / dt), method="newmark", x0=x0, output_every=every,
                          keep=("velocity",))
    v = sol.velocity - sol.velocity.mean(axis=0)
    window = np.hanning(v.shape[0])[:, None]
    power = np.abs(np.fft.rfft(v * window, axis=0)) ** 2
    spectrum = np.sum(power / power.max(axis=0), axis=1)
    freq = np.fft.rfftfreq(v.shape[0], dt * every)
    bin_hz = freq[1]
    level = np.log10(spectrum + 1e-30)
    peaks, _ = scipy.signal.find_peaks(level, prominence=3.0)
    found = freq[peaks]
    tolerance = lambda f: max(0.003 * f, 3 * bin_hz)  # noqa: E731
    for f in natural:
        assert np.min(np.abs(found - f)) <= tolerance(f), f"no peak near the {f:.4g} Hz mode; peaks {found}"
    for f in found:
        assert np.min(np.abs(natural - f)) <= tolerance(f), f"peak at {f:.4g} Hz is no natural frequency"


@pytest.fixture(scope="module")
def ivp_reference(tvms_system):
    """20 ms from rest with the TVMS and mesh damping of the healthy reference, by DOP853 at rtol 1e-10."""
    system, duration = tvms_system, 0.02
    Minv = np.linalg.inv(system.M)
    C = system.damping()

    def rhs(t, y):
        n = system.n
        return np.concatenate([y[n:], Minv @ (system.load - C @ y[n:] - system.stiffness_at(t) @ y[:n])])

    times = np.linspace(0, duration, 201)
    ivp = scipy.integrate.solve_ivp(rhs, (0, duration), np.zeros(2 * system.n), method="DOP853", t_eval=times,
                                    rtol=1e-10, atol=1e-16)
    x, v = ivp.y[:system.n], ivp.y[system.n:]
    k = np.array([[tab(t) for tab in system.tables] for t in times])
    return duration, (system.B @ x).T * k + (system.B @ v).T * system.term_damping


def test_fox_goodwin_drivetrain_agrees_with_solve_ivp(tvms_system, ivp_reference):
    """The raw state at the default step within 0.5 % on every mesh, and 20 times closer at a tenth of it.

    Each mesh's force on its own scale (``solve.column_errors``), sampled every 0.1 ms without
    the anti-alias filter. The tables' kinks (linear interpolation between samples 8.5 us
    apart at stage 3) keep the fourth-order scheme from a clean order on the drivetrain.
    """
    duration, reference = ivp_reference
    errors = []
    for dt in (5e-6, 5e-7):
        every = round(duration / 200 / dt)
        sol = solve.integrate(tvms_system, dt, 200 * every, method="fox-goodwin", output_every=every,
                              keep=("force",))
        errors.append(float(np.max(solve.column_errors(sol.force[1:], reference[1:])[0])))
    assert errors[0] < 5e-3 and errors[1] < errors[0] / 20, f"worst mesh {errors} at 5e-6 and 5e-7 s"


@pytest.mark.parametrize("method", ["houbolt", "newmark"])
def test_time_varying_drivetrain_agrees_with_solve_ivp(tvms_system, ivp_reference, method):
    """Contact forces converge to the independent solution at second order; 1e-7 s is within 0.1 %."""
    duration, reference = ivp_reference
    errors = []
    for dt in (4e-7, 2e-7, 1e-7):
        every = round(duration / 200 / dt)
        sol = solve.integrate(tvms_system, dt, 200 * every, method=method, output_every=every, keep=("force",))
        errors.append(np.max(np.abs(sol.force - reference)) / np.max(np.abs(reference)))
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    assert np.all((ratios > 3.0) & (ratios < 5.0)), f"{method}: errors {errors}, ratios {ratios}"
    assert errors[-1] < 1e-3, f"{method}: max |F - F_ivp| / max |F_ivp| = {errors[-1]:.2e} at dt = 1e-7 s"


def test_static_initial_condition_stays_at_rest(case):
    model, k, system = constant(case)
    x_static = solve.static_state(system)
    for method in ("houbolt", "newmark", "fox-goodwin"):
        sol = solve.integrate(system, 1e-6, 50_000, method=method, x0=x_static, output_every=500)
        drift = np.max(np.abs(sol.displacement - x_static)) / np.max(np.abs(x_static))
        assert drift < 1e-12, f"{method}: drifts {drift:.1e} from the static state"
        assert np.allclose(sol.force, k * (model.B @ x_static), rtol=1e-11, atol=0)


def test_static_torque_balance_with_grounded_bearings(case):
    """T_in = k_bc theta_c + sum_i (R_s F_sp,i + R_r F_rp,i): part of it goes to ground (Eq. 9)."""
    model, k, system = constant(case)
    x = solve.static_state(system)
    F = k * (model.B @ x)
    n = case.drivetrain.planetary[0].n_planets
    i_c = model.index("carrier")
    bearing = {on: kb * x[i] for on, i, kb in model.bearings}
    r_s, r_r = model.B[0, i_c], model.B[n, i_c]  # lever arms of the sun-planet and ring-planet rows at the carrier
    through_meshes = np.sum(r_s * F[:n] + r_r * F[n:2 * n])
    T = case.operating.input_torque
    assert bearing["carrier"] + through_meshes == pytest.approx(T, rel=1e-10)
    assert np.allclose(F[:n], F[n:2 * n], rtol=1e-10)  # each planet: sun and ring forces balance
    assert 0.001 < bearing["carrier"] / T < 0.2  # the carrier bearing takes a share of the input torque


@pytest.mark.parametrize("n_planets", [1, 2, 3, 4, 5, 6])
def test_any_planet_count_is_eliminated_without_fill(case, n_planets):
    _, _, system = constant(case, n_planets)
    st = structure(system)
    assert st.fill == 0
    assert st.size == system.n + int(np.count_nonzero(np.tril(pattern(system), -1)))  # L has A's pattern


def test_four_planets_kernel_matches_numpy(case):
    model, k, system = constant(case, 4)
    x = np.arange(256) / 256
    tables = tuple(PeriodicTable(kj * (1 + 0.2 * (x < 0.6)), 25.0 + 5 * j, 0.1 * j) for j, kj in enumerate(k))
    varying = LinearSystem(system.M, system.K0, system.B, tables, system.load)
    sol = solve.integrate(varying, 1e-6, 500)
    ref = houbolt.reference(varying, 1e-6, 500)
    assert np.max(np.abs(sol.force - ref.force)) <= 1e-10 * np.max(np.abs(ref.force))
