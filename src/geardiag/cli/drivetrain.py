"""Commands that describe a drivetrain: config, frequencies, modes, stiffness."""

from __future__ import annotations

import math
import sys
from dataclasses import replace
from pathlib import Path
from typing import Annotated, Optional

import numpy as np
import typer
from rich.table import Table

from geardiag.cli.common import (
    ConfigOption,
    FaultOption,
    JsonOption,
    app,
    check_figure_file,
    check_output_file,
    config_app,
    console,
    fail,
    load,
    print_json,
    with_crack,
)
from geardiag.errors import ParameterError
from geardiag.frequencies import assembly, characteristic_frequencies
from geardiag.io.config import DEFAULT, builtin_names, builtin_text, dumps_case, load_case
from geardiag.model.torsional import mean_mesh_stiffness, torsional_model
from geardiag.model.torsional import modes as solve_modes

# -- config ---------------------------------------------------------------------------

@config_app.command("list")
def config_list():
    """List the built-in configurations."""
    table = Table("name", "description", title="built-in configurations")
    for name in builtin_names():
        table.add_row(name, load_case(name).drivetrain.description)
    console.print(table)


@config_app.command("show")
def config_show(name: Annotated[str, typer.Argument(help="Built-in name or TOML path.")] = DEFAULT):
    """Print a configuration as TOML you can copy, edit and pass to --config."""
    if name in builtin_names():
        sys.stdout.write(builtin_text(name))
        return
    sys.stdout.write(dumps_case(load(name)))


# -- frequencies ----------------------------------------------------------------------

@app.command()
def frequencies(
    config: ConfigOption = DEFAULT,
    rotor_hz: Annotated[
        Optional[float], typer.Option("--rotor-hz", help="Rotor speed [Hz]; default: the config's operating point.")
    ] = None,
    as_json: JsonOption = False,
):
    """Shaft, mesh and fault characteristic frequencies, and each planetary stage's assembly condition."""
    case = load(config)
    f_rot = case.operating.rotor_speed if rotor_hz is None else rotor_hz
    if not (math.isfinite(f_rot) and f_rot > 0):
        fail(f"--rotor-hz = {f_rot}: must be a finite number > 0 Hz")
    freqs = characteristic_frequencies(case.drivetrain, f_rot)
    asm = assembly(case.drivetrain)
    if as_json:
        print_json({"config": case.drivetrain.name, **freqs.as_dict(), "assembly": asm.as_dict()})
        return
    console.print(f"[bold]{case.drivetrain.name}[/] at rotor speed {f_rot:g} Hz ({f_rot * 60:g} rpm), "
                  f"overall ratio {freqs.ratio:.5g}")
    shafts = Table("shaft", "frequency [Hz]", "rpm", "sense", title="shaft rotation")
    for name, f in freqs.shaft_hz.items():
        label = name.replace("_relative", " (relative to carrier)")
        shafts.add_row(label, f"{f:.5g}", f"{f * 60:.5g}", "+" if freqs.direction[name] > 0 else "-")
    console.print(shafts)
    mesh = Table("stage", "mesh frequency [Hz]", title="gear mesh")
    for name, f in freqs.mesh_hz.items():
        mesh.add_row(name, f"{f:.5g}")
    console.print(mesh)
    fault = Table("local fault on", "characteristic frequency [Hz]", title="fault frequencies")
    for name, f in freqs.fault_hz.items():
        fault.add_row(name.replace("_", " "), f"{f:.5g}")
    console.print(fault)
    console.print(f"planetary assembly: {asm.condition}")
    for key, stage in asm.stages.items():
        console.print(f"{key} planet mesh phases (fraction of a mesh cycle): sun "
                      + ", ".join(f"{x:.3f}" for x in stage.sun_phase_fraction)
                      + "; ring " + ", ".join(f"{x:.3f}" for x in stage.ring_phase_fraction))


# -- modes ----------------------------------------------------------------------------

@app.command()
def modes(config: ConfigOption = DEFAULT, as_json: JsonOption = False):
    """Natural frequencies and mode shapes with the mean mesh stiffnesses."""
    case = load(config)
    model = torsional_model(case.drivetrain, case.operating)
    k_mean, sources = mean_mesh_stiffness(case)
    result = solve_modes(model, k_mean)
    if as_json:
        print_json({
            "config": case.drivetrain.name,
            "natural_frequencies_hz": result.frequencies_hz,
            "eigenvalues_rad2_per_s2": result.eigenvalues,
            "dofs": list(model.dofs),
            "mode_shapes": result.shapes.T,
            "kinetic_energy_fraction": result.energy.T,
            "mean_mesh_stiffness_n_per_m": dict(zip(model.meshes, k_mean)),
            "mean_mesh_stiffness_source": dict(zip(model.meshes, sources)),
        })
        return
    table = Table("mode", "frequency [Hz]", "eigenvalue [rad^2/s^2]", "moves mostly (kinetic energy share)",
                  title=f"natural frequencies of {case.drivetrain.name}")
    for i, (f, lam) in enumerate(zip(result.frequencies_hz, result.eigenvalues)):
        share = result.energy[:, i]
        top = np.argsort(share)[::-1][:3]
        table.add_row(str(i + 1), f"{f:.4g}", f"{lam:.3g}",
                      ", ".join(f"{model.dofs[j]} {share[j]:.0%}" for j in top if share[j] >= 0.05))
    console.print(table)
    stiff = Table("mesh", "mean stiffness [N/m]", "from", title="mean mesh stiffness used")
    for name, k, src in zip(model.meshes, k_mean, sources):
        stiff.add_row(name, f"{k:.5g}", src)
    console.print(stiff)


# -- stiffness ------------------------------------------------------------------------

@app.command()
def stiffness(
    config: ConfigOption = DEFAULT,
    mesh: Annotated[str, typer.Option("--mesh", help="One mesh (e.g. sun-planet_1, gear3-gear4) or 'all'.")] = "all",
    crack: Annotated[
        Optional[float], typer.Option("--crack", help="Sun crack level, 0-1 (0.1 = 10 % of the depth to the "
                                                      "tooth centre line); default: the config's crack, if any.")
    ] = None,
    fault: FaultOption = None,
    fillet: Annotated[bool, typer.Option("--fillet", help="Add the Sainsot (2004) fillet-foundation compliance "
                                                          "(needs bore_radius_mm on external gears).")] = False,
    as_json: JsonOption = False,
    csv: Annotated[Optional[Path], typer.Option("--csv", help="Write the curves (one row per point) to this CSV.")
                   ] = None,
    plot: Annotated[Optional[Path], typer.Option("--plot", help="Draw the curves as the paper's Figs. 3-6 (PNG).")
                    ] = None,
):
    """Time-varying mesh stiffness of every mesh by the potential energy method."""
    from geardiag.report.plots import plot_mesh_stiffness
    from geardiag.stiffness.mesh import mesh_curves, mesh_stiffness, mesh_summary

    case = with_crack(load(config), crack, fault or ())
    for path, option in ((csv, "--csv"), (plot, "--plot")):
        if path is not None:
            (check_figure_file if path is plot else check_output_file)(path, option, parents=False)
    if fillet:
        case = replace(case, stiffness=replace(case.stiffness, fillet_foundation=True))
    try:
        tables = mesh_stiffness(case)
        healthy = tables if not case.faults else mesh_stiffness(replace(case, faults=()))
    except ParameterError as exc:
        fail(f"{config}: {exc}")
    names = [t.name for t in tables]
    if mesh != "all" and mesh not in names:
        fail(f"--mesh = {mesh!r}: must be 'all' or one of {', '.join(names)}")
    chosen = names if mesh == "all" else [mesh]
    rows = [r for r in mesh_summary(tables, case.drivetrain) if r.name in chosen]
    base = {r.name: r for r in mesh_summary(healthy, case.drivetrain)}
    curves = {k: v for k, v in mesh_curves(case, tables).items() if k in chosen}
    if csv is not None:
        with open(csv, "w", encoding="utf-8") as fh:
            fh.write("mesh,reference_gear,angle_deg,stiffness_n_per_m\n")
            for name, (ref, angle, k) in curves.items():
                for a, v in zip(np.degrees(angle), k):
                    fh.write(f"{name},{ref},{a:.6f},{v:.9g}\n")
    if plot is not None:
        if not case.faults:
            plot_mesh_stiffness(curves, plot)
        else:
            healthy_curves = {k: v for k, v in mesh_curves(case, healthy).items() if k in chosen}
            plot_mesh_stiffness({"healthy": healthy_curves, ", ".join(f.label for f in case.faults): curves}, plot)
    if as_json:
        sun_crack = case.fault("sun", "crack")
        out = {"config": case.drivetrain.name, "crack_level": None if sun_crack is None else sun_crack.severity,
               "faults": [f.label for f in case.faults],
               "fillet_foundation": case.stiffness.fillet_foundation,
               "scale_to_mean": case.stiffness.scale_to_mean,
               "meshes": {r.name: r.as_dict() for r in rows}}
        if case.faults:
            for r in rows:
                out["meshes"][r.name]["healthy_mean_n_per_m"] = base[r.name].mean_n_per_m
                out["meshes"][r.name]["healthy_min_n_per_m"] = base[r.name].min_n_per_m
        print_json(out)
        return
    title = f"mesh stiffness of {case.drivetrain.name}"
    if case.faults:
        title += ", " + ", ".join(f.label for f in case.faults)
    table = Table("mesh", "mean", "min", "max", "contact ratio", "given mean", "vs given",
                  title=title + " [GN/m]")
    if case.faults:
        table.add_column("mean vs healthy")
        table.add_column("min vs healthy")
    for r in rows:
        given = "-" if r.given_mean_n_per_m is None else f"{r.given_mean_n_per_m / 1e9:.4f}"
        diff = "-" if r.given_mean_n_per_m is None else f"{r.mean_n_per_m / r.given_mean_n_per_m - 1:+.1%}"
        cells = [r.name, f"{r.mean_n_per_m / 1e9:.4f}", f"{r.min_n_per_m / 1e9:.4f}", f"{r.max_n_per_m / 1e9:.4f}",
                 f"{r.contact_ratio:.4f}", given, diff]
        if case.faults:
            h = base[r.name]
            cells += [f"{r.mean_n_per_m / h.mean_n_per_m - 1:+.2%}", f"{r.min_n_per_m / h.min_n_per_m - 1:+.2%}"]
        table.add_row(*cells)
    console.print(table)
    opts = (f"fillet foundation {'on' if case.stiffness.fillet_foundation else 'off'}, "
            f"scaled to given means: {'yes' if case.stiffness.scale_to_mean else 'no'}, "
            f"{case.stiffness.points_per_cycle} points per mesh cycle")
    console.print(opts)
    for path, what in ((csv, "curves"), (plot, "plot")):
        if path is not None:
            console.print(f"{what} written to {path}")


