"""Commands that run the model: simulate, study, sweep."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path
from typing import Annotated, Optional

import typer
from rich.table import Table

from geardiag.cli.common import (
    ConfigOption,
    FaultOption,
    app,
    check_output_file,
    check_output_folder,
    check_workers,
    console,
    err,
    fail,
    load,
    parse_gears,
    parse_levels,
    plain,
    progress_bar,
    with_crack,
)
from geardiag.errors import ParameterError
from geardiag.io.config import DEFAULT
from geardiag.params import Damping

# -- simulate -------------------------------------------------------------------------


def with_operation(case, speed_profile: Path | None, wind_speed: float | None, turbulence: float | None):
    """``case`` with ``--speed-profile FILE`` or a wind of ``--wind-speed`` and ``--turbulence`` (not both)."""
    from geardiag.params import Wind

    if speed_profile is None and wind_speed is None and turbulence is None:
        return case
    if speed_profile is not None and (wind_speed is not None or turbulence is not None):
        fail(f"--speed-profile = {str(speed_profile)!r}: cannot be given with --wind-speed / --turbulence; the "
             "operation follows one of them")
    op = case.operating
    if speed_profile is not None:
        if not speed_profile.is_file():
            fail(f"--speed-profile = {str(speed_profile)!r}: does not exist or is not a file")
        return replace(case, operating=replace(op, wind=None, speed_profile=str(speed_profile)))
    wind = op.wind or Wind.scaled_to(op.rotor_speed, op.input_torque)  # the config's own rotor size
    for option, name, value in (("--wind-speed", "mean_speed", wind_speed),
                                ("--turbulence", "turbulence_intensity", turbulence)):
        if value is None:
            continue
        try:
            wind = replace(wind, **{name: value})
        except ParameterError as exc:
            fail(f"{option} = {value!r}: {exc.expected}")
    if wind_speed is None and op.wind is None:
        fail(f"--turbulence = {turbulence!r}: needs --wind-speed M_PER_S, the mean wind speed (the config has no "
             "[operating.wind] table to take it from)")
    try:
        return replace(case, operating=replace(op, speed_profile=None, wind=wind))
    except ParameterError as exc:
        fail(f"--wind-speed: {exc}")


def _operation_option(exc: ParameterError, speed_profile, wind_speed, turbulence) -> str:
    """The error of a simulation, naming the option that gave the operation when it is about it."""
    if speed_profile is not None and exc.field.startswith("operating.speed_profile"):
        return f"--speed-profile: {exc}"
    if (wind_speed is not None or turbulence is not None) and exc.field.startswith("operating.wind"):
        option = "--turbulence" if exc.field.endswith("turbulence_intensity") else "--wind-speed"
        return f"{option}: {exc}"
    return str(exc)


@app.command()
def simulate(
    out: Annotated[Path, typer.Option("--out", "-o", help="Result file (NetCDF, .nc).")],
    config: ConfigOption = DEFAULT,
    crack: Annotated[Optional[float], typer.Option("--crack", help="Sun crack level, 0-1; default: the config's.")
                     ] = None,
    fault: FaultOption = None,
    duration: Annotated[Optional[float], typer.Option("--duration", help="Simulated time [s].")] = None,
    dt: Annotated[Optional[float], typer.Option("--dt", help="Integration time step [s].")] = None,
    method: Annotated[Optional[str], typer.Option(
        "--method", help="fox-goodwin (default of the built-in configs), houbolt (the paper's) or newmark.")] = None,
    discard: Annotated[Optional[float], typer.Option("--discard", help="Seconds at the start not recorded.")
                       ] = None,
    initial: Annotated[Optional[str], typer.Option("--initial", help="rest (the paper's) or static.")] = None,
    mesh_damping: Annotated[Optional[float], typer.Option(
        "--mesh-damping", help="Mesh damping ratio (the paper's model has none; the built-in configs assume "
                               "0.02, an unsourced value: docs/simulation.md).")] = None,
    speed_profile: Annotated[Optional[Path], typer.Option(
        "--speed-profile", help="Operating profile CSV (time_s, rotor_speed_hz, input_torque_nm): variable speed.")
                             ] = None,
    wind_speed: Annotated[Optional[float], typer.Option(
        "--wind-speed", help="Mean wind speed [m/s] of a synthetic turbulent wind (region 2): variable speed.")
                          ] = None,
    turbulence: Annotated[Optional[float], typer.Option(
        "--turbulence", help="Turbulence intensity of the wind, 0-0.5 (with --wind-speed; default 0.15).")] = None,
):
    """Simulate the drivetrain: contact forces, mesh stiffness and shaft speeds, written as NetCDF."""
    import time

    if out.suffix != ".nc":
        fail(f"--out = {str(out)!r}: the result is NetCDF; give a file name ending in .nc")
    check_output_file(out, "--out")

    from geardiag.io import store
    from geardiag.limits import check_resources
    from geardiag.pipeline import summary
    from geardiag.pipeline import simulate as run_simulation

    base = with_crack(load(config), crack, fault or ())
    case = with_operation(base, speed_profile, wind_speed, turbulence)
    changes = {k: v for k, v in {"duration": duration, "dt": dt, "method": method, "discard": discard,
                                 "initial": initial}.items() if v is not None}
    try:
        if mesh_damping is not None:
            damping = case.simulation.damping or Damping()
            changes["damping"] = replace(damping, mesh_ratio=mesh_damping)
        case = replace(case, simulation=replace(case.simulation, **changes))
    except ParameterError as exc:
        option = {"duration_s": "--duration", "dt_s": "--dt", "discard_s": "--discard",
                  "mesh_ratio": "--mesh-damping"}.get(exc.field, f"the config's simulation.{exc.field}")
        fail(f"{option}: {exc}")
    try:
        cost = check_resources(case)
    except ParameterError as exc:
        fail(str(exc))
    sim = case.simulation
    crack_text = "healthy" if not case.faults else ", ".join(f.label for f in case.faults)
    start = time.perf_counter()
    bar, jobs = progress_bar(), []

    def tell(done, total):  # what runs, and the bar, appear with the first step done, after every check has passed
        if not jobs:
            console.print(f"simulating {plain(case.drivetrain.name)}, {crack_text}: {sim.duration:g} s at dt = "
                          f"{sim.dt:g} s ({sim.method}, from {sim.initial}), output {sim.output_rate:g} Hz; "
                          f"{cost.steps:,.0f} steps, about {cost.bytes / 2**20:,.0f} MB held", soft_wrap=True)
            if base.operating.wind is None and case.operating.wind is not None:
                w = case.operating.wind
                console.print(f"wind {w.mean_speed:g} m/s, turbulence intensity {w.turbulence_intensity:g}, on a rotor "
                              f"scaled to the config's nominal point (it has no operating.wind table): radius "
                              f"{w.rotor_radius:.3g} m, hub {w.hub_height:.3g} m, rated {w.rated_power / 1e3:.4g} kW",
                              soft_wrap=True)
            bar.start()
            jobs.append(bar.add_task("simulate", total=sim.duration))
        bar.update(jobs[0], completed=done)

    try:
        ds = run_simulation(case, progress=tell)
    except ParameterError as exc:
        if jobs:
            bar.stop()
        fail(_operation_option(exc, speed_profile, wind_speed, turbulence))
    tell(sim.duration, sim.duration)
    bar.stop()
    seconds = time.perf_counter() - start
    store.write(ds, out)
    stats = summary(ds)
    forces = Table("mesh", "mean [kN]", "min [kN]", "max [kN]", title="contact force")
    for mesh, st in stats["contact_force"].items():
        forces.add_row(mesh, f"{st['mean'] / 1e3:.4g}", f"{st['min'] / 1e3:.4g}", f"{st['max'] / 1e3:.4g}")
    if stats["contact_force"]:
        console.print(forces)
    speeds = Table("shaft", "nominal [rpm]", "mean [rpm]", "range [rpm]", title="shaft speed")
    rpm = 60 / (2 * math.pi)
    for dof, st in stats["speed"].items():
        speeds.add_row(dof, f"{st['nominal'] * rpm:.5g}", f"{st['mean'] * rpm:.5g}", f"{st['range'] * rpm:.3g}")
    console.print(speeds)
    steps = round(sim.duration / sim.dt)
    console.print(f"{steps:,} steps in {seconds:.1f} s ({steps / seconds / 1e6:.3g} M steps/s, "
                  f"{sim.duration / seconds:.3g} simulated s per s); written to {out} "
                  f"({out.stat().st_size / 1e6:.1f} MB)")


# -- study ----------------------------------------------------------------------------

@app.command()
def study(
    config: ConfigOption = DEFAULT,
    crack_levels: Annotated[str, typer.Option("--crack-levels", help="Sun crack levels, comma-separated "
                                                                     "(0 = healthy).")] = "0,0.1,0.3",
    duration: Annotated[float, typer.Option("--duration", help="Simulated time per case [s] (10 s resolves "
                                                               "f1m +/- f1n and the fault lines).")] = 10.0,
    out: Annotated[Path, typer.Option("--out", "-o", help="Output folder: report.html, figures/, cases/.")
                   ] = Path("study"),
    workers: Annotated[Optional[int], typer.Option("--workers", "-w", help="Parallel simulations.")] = None,
    no_diagnosis: Annotated[bool, typer.Option("--no-diagnosis", help="Skip the model-based diagnosis.")] = False,
    gears: Annotated[Optional[str], typer.Option(
        "--gears", help="Gears each case's diagnosis judges, comma separated (e.g. sun); default every "
                        "gear.")] = None,
    mesh_damping: Annotated[float, typer.Option("--mesh-damping", help="Mesh damping ratio for a config without "
                                                                       "damping; 0 = the paper's undamped model.")
                            ] = 0.02,
    speed_swing: Annotated[float, typer.Option(
        "--speed-swing", help="The most cracked case again at a rotor speed swinging +/- this fraction (a sine over "
                              "the record), diagnosed in the order domain; 0 = no variable-speed case.")] = 0.03,
):
    """The paper's comparison, healthy vs cracked sun, as a self-contained HTML report."""
    import time

    check_workers(workers)
    check_output_folder(out, "--out")
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from geardiag.study import check_study, run_study

    case = load(config)
    levels = parse_levels(crack_levels, "--crack-levels")
    judged = parse_gears(gears, case)
    if not (math.isfinite(mesh_damping) and 0 <= mesh_damping < 1):
        fail(f"--mesh-damping = {mesh_damping}: must be a damping ratio in [0, 1)")
    if not (math.isfinite(duration) and duration > 0):
        fail(f"--duration = {duration}: must be a finite number of seconds > 0")
    if not (math.isfinite(speed_swing) and 0 <= speed_swing <= 0.1):
        fail(f"--speed-swing = {speed_swing}: must be a fraction in [0, 0.1] (0: no variable-speed case)")
    try:
        check_study(case, levels, duration, speed_swing)
    except ParameterError as exc:
        fail(str(exc) if exc.field == "config" else f"{config}: {exc}")
    console.print(f"study of {plain(case.drivetrain.name)}: crack levels {', '.join(f'{x:g}' for x in levels)}, "
                  f"{duration:g} s each, output in {plain(out)}")
    start = time.perf_counter()
    tasks = {}
    try:
        with Progress(TextColumn("{task.description:<10}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                      console=err) as bar:
            def tell(step, done, total):
                if step not in tasks:
                    tasks[step] = bar.add_task(step, total=total)
                bar.update(tasks[step], completed=done, total=total)

            result = run_study(case, out, levels=levels, duration=duration, workers=workers, progress=tell,
                               diagnose=not no_diagnosis, mesh_damping=mesh_damping, gears=judged,
                               speed_swing=speed_swing)
    except ParameterError as exc:
        fail(str(exc))
    table = Table("step", "wall time [s]", title="time taken")
    for step, seconds in result.timings.items():
        table.add_row(step, f"{seconds:.1f}")
    console.print(table)
    for case_, d in zip(result.cases, result.diagnoses):
        level = case_.severity("sun", "crack")
        est = d.get("severity_estimate")
        varying = f" at a speed swinging +/- {speed_swing:.0%}" if case_.operating.speed_profile else ""
        console.print(f"  true crack {level:.0%}{varying}: {d['verdict']}"
                      + ("" if est is None else f", estimated {est:.0%}"))
    console.print(f"report: {result.report}  (total {time.perf_counter() - start:.1f} s)")


# -- sweep ----------------------------------------------------------------------------

@app.command("sweep")
def sweep_command(
    spec: Annotated[str, typer.Argument(help="Sweep description (TOML): base config, axes, options.")],
    out: Annotated[str, typer.Option("--out", "-o", help="Output folder: cases/ per case, sweep.nc combined.")],
    scheduler: Annotated[
        Optional[str], typer.Option("--scheduler", help="Address of a running Dask scheduler (tcp://host:8786).")
    ] = None,
    workers: Annotated[
        Optional[int], typer.Option("--workers", "-w", help="Worker processes of the local cluster.")
    ] = None,
):
    """Run many cases on Dask: a local cluster by default, or the scheduler at --scheduler."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn, TimeRemainingColumn

    from geardiag import sweep as sweeping

    check_workers(workers)
    check_output_folder(Path(out), "--out")
    try:
        parsed = sweeping.read_sweep(spec)
    except ParameterError as exc:
        fail(f"{spec}: {exc}")
    where = f"scheduler {scheduler}" if scheduler else f"local cluster ({workers or 'all'} worker processes)"
    try:
        sweeping.expand(parsed)  # every case built and checked before anything runs, or said
    except ParameterError as exc:
        fail(f"{spec}: {exc}")
    console.print(f"{parsed.n_cases} cases from {plain(spec)} on {plain(where)}; results in {plain(out)}")
    try:
        with sweeping.dask_client(scheduler=scheduler, workers=workers) as client:
            with Progress("[progress.description]{task.description}", BarColumn(), MofNCompleteColumn(),
                          TimeElapsedColumn(), TimeRemainingColumn(), console=err) as bar:
                job = bar.add_task("cases", total=parsed.n_cases)
                result = sweeping.sweep(parsed, out, client=client,
                                        progress=lambda done, total: bar.update(job, completed=done))
    except ParameterError as exc:
        fail(f"{spec}: {exc}")
    console.print(result.attrs["report"])
    failed = [(int(c), str(e)) for c, e in zip(result.case.values, result.error.values) if e]
    for case, message in failed:
        console.print(f"[red]case {case} failed:[/] {plain(message)}")
    console.print(f"combined results: {plain(Path(out) / 'sweep.nc')}")
    if failed:
        fail(f"{len(failed)} of {parsed.n_cases} cases failed (each one's traceback: "
             f"{Path(out) / 'cases'}/KEY.error.txt); the combined results hold them as NaN", code=1)
