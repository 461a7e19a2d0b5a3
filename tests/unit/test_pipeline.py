"""geardiag.pipeline.simulate and geardiag.io.store on the reference drivetrain (short runs)."""

import dataclasses
import math
import warnings

import numpy as np
import pytest

from geardiag import __version__, pipeline, solve
from geardiag.errors import ParameterError
from geardiag.io import store
from geardiag.io.config import load_case
from geardiag.model.torsional import rigid_speeds, torsional_model
from geardiag.params import Damping, Fault


@pytest.fixture(scope="module")
def base():
    return load_case("kumar-roy-2022")


def with_sim(case, **changes):
    return dataclasses.replace(case, simulation=dataclasses.replace(case.simulation, **changes))


ALL = ("displacement", "velocity", "contact_force", "mesh_stiffness")


@pytest.fixture(scope="module")
def short(base):
    # the state itself at the sample instants (no anti-alias filter): the identities below hold exactly
    case = with_sim(base, duration=0.05, discard=0.01, output_rate=5000.0, keep=ALL, anti_alias=False)
    return case, pipeline.simulate(case)


def test_dataset_layout(short):
    case, ds = short
    model = torsional_model(case.drivetrain, case.operating)
    assert list(ds.dof.values) == list(model.dofs) and list(ds.mesh.values) == list(model.meshes)
    assert ds.displacement.dims == ("time", "dof") and ds.contact_force.dims == ("time", "mesh")
    assert ds.time.values[0] == pytest.approx(0.01) and ds.time.values[-1] == pytest.approx(0.05)
    assert np.allclose(np.diff(ds.time.values), 1 / 5000.0)
    units = {name: ds[name].attrs["units"] for name in ALL}
    assert units == {"displacement": "rad", "velocity": "rad/s", "contact_force": "N", "mesh_stiffness": "N/m"}
    assert ds.time.attrs["units"] == "s" and ds.nominal_speed.attrs["units"] == "rad/s"
    assert np.allclose(ds.nominal_speed, rigid_speeds(model) * 2 * math.pi * case.operating.rotor_speed)
    assert ds.attrs["geardiag_version"] == __version__ and ds.attrs["method"] == case.simulation.method


def test_the_result_follows_the_cf_conventions_it_declares(base):
    """CF-1.10: the global Conventions, time coordinates with standard_name and axis, units on every variable."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the 0.06 s run is shorter than the slowest comb
        ds = pipeline.simulate(with_sim(base, duration=0.06, keep=ALL + ("acceleration", "tacho")))
    assert ds.attrs["Conventions"] == "CF-1.10"
    times = [n for n in ds.coords if n.endswith("time")]
    assert times == ["time", "sensor_time"] or sorted(times) == ["sensor_time", "time"]
    for name in times:
        assert ds[name].attrs["standard_name"] == "time" and ds[name].attrs["axis"] == "T"
        assert ds[name].attrs["units"] == "s"
    for name in ds.data_vars:
        assert ds[name].attrs.get("units"), name
        assert ds[name].attrs.get("long_name") or ds[name].attrs.get("description"), name


def test_a_result_says_its_source_references_and_history_and_is_written_compressed(short, tmp_path):
    from geardiag.io import store  # noqa: PLC0415
    from geardiag.published import REFERENCE  # noqa: PLC0415

    case, ds = short
    assert ds.attrs["source"].startswith(f"geardiag {__version__}") and case.simulation.method in ds.attrs["source"]
    assert ds.attrs["references"] == REFERENCE and "pipeline.simulate" in ds.attrs["history"]
    back = store.read(store.write(ds, tmp_path / "a.nc"))
    enc = back.contact_force.encoding
    assert enc.get("zlib") and enc.get("shuffle") and enc.get("complevel") == store.COMPRESSION_LEVEL, enc
    assert back.identical(ds)


def test_contact_force_is_stiffness_times_mesh_deflection_plus_damping(short):
    case, ds = short
    model, system = pipeline.equations(case)
    deflection = ds.displacement.values @ model.B.T
    rate = ds.velocity.values @ model.B.T
    assert np.all(system.term_damping > 0)  # the configuration's mesh damping
    assert np.allclose(ds.contact_force.values, ds.mesh_stiffness.values * deflection + system.term_damping * rate,
                       rtol=1e-12, atol=1e-6)


def test_store_round_trip_reproduces_the_case(short, tmp_path):
    case, ds = short
    path = store.write(ds, tmp_path / "run.nc")
    back = store.read(path)
    assert back.identical(ds)
    assert store.case_of(back) == case
    again = pipeline.simulate(store.case_of(back))
    assert np.array_equal(again.contact_force.values, ds.contact_force.values)


def test_keep_chooses_variables(base):
    ds = pipeline.simulate(with_sim(base, duration=0.05, keep=("contact_force",)))
    assert set(ds.data_vars) == {"contact_force"}


def test_static_initial_condition_starts_at_mean_static_deflection(base):
    case = with_sim(base, duration=0.05, initial="static", keep=("displacement",), anti_alias=False)
    ds = pipeline.simulate(case)
    _, system = pipeline.equations(case)
    assert np.allclose(ds.displacement.values[0], solve.static_state(system), rtol=0, atol=1e-15)


def linear(case):
    """``case`` with linear meshes (no contact loss), the paper's model."""
    return dataclasses.replace(case, stiffness=dataclasses.replace(case.stiffness, contact_loss=False))


def test_damping_options(base):
    base = linear(base)  # the damping's effect on the linear model; undamped, contact loss bounds the rattle
    case = with_sim(base, duration=0.2, damping=Damping(mass_proportional=0.5, stiffness_proportional=1e-6,
                                                        mesh_ratio=0.03))
    model, system = pipeline.equations(case)
    k = np.array([t.mean for t in system.tables])
    m_eq = 1 / np.einsum("jn,nj->j", model.B, np.linalg.solve(model.M, model.B.T))
    assert np.allclose(system.term_damping, 2 * 0.03 * np.sqrt(k * m_eq))
    assert np.allclose(system.C, 0.5 * model.M + 1e-6 * system.mean_stiffness)
    with pytest.warns(pipeline.UndampedWarning):
        undamped = pipeline.simulate(with_sim(base, duration=0.2, damping=None))
    damped = pipeline.simulate(case)
    late = slice(-500, None)
    assert damped.contact_force[late].std("time").max() < 0.5 * undamped.contact_force[late].std("time").max()


def test_guard_errors_and_warnings(base):
    with pytest.raises(ParameterError) as info:
        pipeline.simulate(with_sim(base, duration=0.02))
    assert info.value.field == "simulation.duration_s" and "one mesh period of stage1" in str(info.value)
    with pytest.warns(solve.TimeStepWarning, match="highest natural frequency"), warnings.catch_warnings():
        warnings.simplefilter("ignore", solve.InstabilityWarning)
        pipeline.simulate(with_sim(base, duration=0.05, dt=2e-5, output_rate=1000.0))


def test_progress_and_summary(base):
    calls = []
    # 2 s at the default step are 4e5 steps: two chunks of 2**18 steps, two calls
    ds = pipeline.simulate(with_sim(base, duration=2.0), progress=lambda done, total: calls.append((done, total)))
    assert calls[-1] == pytest.approx((2.0, 2.0)) and len(calls) >= 2
    s = pipeline.summary(ds)
    f = ds.contact_force.sel(mesh="gear1-gear2").values
    assert s["contact_force"]["gear1-gear2"]["mean"] == pytest.approx(f.mean())
    assert s["contact_force"]["gear1-gear2"]["range"] == pytest.approx(np.ptp(f))
    gen = s["speed"]["generator"]
    assert gen["mean"] == pytest.approx(float(ds.nominal_speed.sel(dof="generator")), rel=1e-2)
    assert set(s["speed"]) == set(ds.dof.values)


def test_gear_stage_mean_forces_do_not_depend_on_the_crack(base):
    """Fixed load, linear model: the time-mean torque through the chain is set by the load."""
    means = {}
    for level in (0.0, 0.3):
        case = dataclasses.replace(
            with_sim(base, duration=0.9, dt=1e-6, initial="static", damping=Damping(mesh_ratio=0.02),
                     keep=("contact_force",)),
            faults=(Fault("sun", "crack", level),) if level else ())
        means[level] = pipeline.simulate(case).contact_force.mean("time")
    for mesh in ("gear1-gear2", "gear3-gear4"):
        healthy, cracked = float(means[0.0].sel(mesh=mesh)), float(means[0.3].sel(mesh=mesh))
        assert cracked == pytest.approx(healthy, rel=1e-4), mesh
    assert float(means[0.3].sel(mesh="sun-planet_1")) < float(means[0.0].sel(mesh="sun-planet_1"))


def test_anti_alias_filter_removes_folded_content_and_keeps_the_band(base):
    """At a 2 kHz output rate the kHz planetary modes fold into the analysed band unless filtered.

    The truth for the 1-300 Hz band is a 20 kHz record of the same run (its Nyquist
    frequency lies above the highest mode but one): the anti-aliased 2 kHz record matches
    it there, the point-sampled one does not.
    """
    from geardiag.analysis.spectra import amplitude_spectrum

    # undamped linear meshes (the paper's model), so that the kHz modes ring through the whole record
    case = with_sim(linear(base), duration=1.0, output_rate=2000.0, keep=("contact_force",), dt=1e-6, damping=None)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", pipeline.UndampedWarning)
        records = {name: pipeline.simulate(with_sim(case, **changes)) for name, changes in
                   {"filtered": {}, "sampled": {"anti_alias": False}, "truth": {"output_rate": 20000.0}}.items()}
    assert np.array_equal(records["filtered"].time.values, records["sampled"].time.values)

    def band(name, lo=1.0, hi=300.0):
        ds = records[name]
        sp = amplitude_spectrum(ds.contact_force.sel(mesh="sun-planet_1").values, ds.attrs["output_rate_hz"])
        keep = (sp.frequency >= lo) & (sp.frequency <= hi)
        return sp.amplitude[keep]

    truth = band("truth")
    assert np.max(np.abs(band("filtered") - truth)) < 0.02 * np.max(truth)
    assert np.max(np.abs(band("sampled") - truth)) > 0.3 * np.max(truth)


@pytest.mark.parametrize("operating", ["constant", "profile"])
def test_the_anti_aliased_record_ends_as_a_longer_run_has_the_same_instants(base, operating, tmp_path):
    """The decimation's filter reaches past the record's ends: the record's first and last samples are not pulled off.

    The truth is a run recorded 0.1 s earlier and longer (the same instants well inside it).
    Padded by scipy instead of integrated, the first contact-force sample was 37 % below the
    force (zeros) and the last speed sample 2.7 times the channel's RMS off (end values). At
    constant speed the two runs are the same integration, so the record is the longer run's
    exactly. On a speed profile that ends with the record, the clock runs past its end for the
    margin at the profile's last state, where the longer run's ramp goes on: its last samples
    agree to 1e-7 of the channel's RMS (measured), the rest to 1e-11. Without discarded time
    before it, the first samples are padded and only the end is checked.
    """
    case = with_sim(base, duration=1.5, discard=0.5, keep=("contact_force", "velocity"), initial="static")
    longer = {"duration": 1.6, "discard": 0.4}
    tolerance = 1e-9
    if operating == "profile":
        def ramp(name, end):
            path = tmp_path / name
            path.write_text(f"time_s,rotor_speed_hz,input_torque_nm\n0,0.3,250000\n{end},{0.3 + 0.002 * end},250000\n")
            return dataclasses.replace(case.operating, speed_profile=str(path))
        longer["operating"] = ramp("long.csv", 1.6)
        case = dataclasses.replace(case, operating=ramp("short.csv", 1.5))
        tolerance = 1e-6
    short = pipeline.simulate(case)
    assert short.sizes["time"] == round(1.0 * case.simulation.output_rate) + 1
    operating = longer.pop("operating", case.operating)
    long = pipeline.simulate(dataclasses.replace(with_sim(case, **longer), operating=operating))
    unpadded = pipeline.simulate(with_sim(case, discard=0.0, duration=1.5))
    for name in ("contact_force", "velocity"):
        truth = long[name].sel(time=short.time, method="nearest")
        np.testing.assert_allclose(truth.time.values, short.time.values)
        size = float(np.sqrt(np.mean(truth.values ** 2)))
        np.testing.assert_allclose(short[name].values, truth.values, rtol=0, atol=tolerance * size, err_msg=name)
        end = unpadded[name].values[-20:]
        np.testing.assert_allclose(end, truth.values[-20:], rtol=0, atol=tolerance * size, err_msg=name)


def test_the_configuration_is_damped_and_an_undamped_case_says_so(base):
    """One damping default (the built-in configuration's), and the paper's undamped model announced."""
    assert base.simulation.damping is not None and base.simulation.damping.mesh_ratio == 0.02
    with warnings.catch_warnings():
        warnings.simplefilter("error", pipeline.UndampedWarning)
        pipeline.simulate(with_sim(base, duration=0.05, keep=("contact_force",)))
    with pytest.warns(pipeline.UndampedWarning, match=r"simulation\.damping is not set.*paper's undamped model.*"
                                                      r"grow without bound.*mesh_ratio"):
        pipeline.simulate(with_sim(base, duration=0.05, keep=("contact_force",), damping=None))


def test_an_anti_alias_filter_that_cannot_be_applied_is_announced(base):
    """10 integration steps per output sample cannot be recorded at 4 x the output rate: said, not hidden."""
    with pytest.warns(solve.TimeStepWarning, match="without the anti-alias low-pass"):
        ds = pipeline.simulate(with_sim(base, duration=0.05, dt=1e-5, keep=("contact_force",)))
    assert ds.attrs["anti_alias"] == 1 and ds.sizes["time"] == 501


def test_a_result_is_written_whatever_dask_scheduler_was_left_behind(tmp_path):
    """A client closed out of order elsewhere leaves "dask.distributed" as the global scheduler with no client."""
    import dask
    import xarray as xr

    ds = xr.Dataset({"a": ("x", np.arange(3.0))})
    with dask.config.set(scheduler="dask.distributed"):
        store.write(ds, tmp_path / "r.nc")
    np.testing.assert_array_equal(store.read(tmp_path / "r.nc").a.values, [0.0, 1.0, 2.0])
