"""Commands that analyse a signal: diagnose, spectrum."""

from __future__ import annotations

import math
import warnings
from dataclasses import replace
from pathlib import Path
from typing import Annotated, Optional

import typer
from rich.table import Table

from geardiag.cli.common import (
    JsonOption,
    TachoPprOption,
    TachoShaftOption,
    app,
    as_option,
    as_options,
    check_figure_file,
    check_output_folder,
    check_tacho,
    check_workers,
    console,
    err,
    fail,
    load,
    parse_gears,
    parse_levels,
    print_json,
)
from geardiag.errors import ParameterError
from geardiag.frequencies import characteristic_frequencies
from geardiag.params import Case

# -- diagnosis and spectra -------------------------------------------------------------


def _read_input(path: Path, channel: str | None, fs: float | None):
    from geardiag.errors import SignalError
    from geardiag.io.signals import read_signal

    try:
        return read_signal(path, channel, sample_rate=fs)
    except SignalError as exc:
        fail(f"{path}: {exc}")


def _case_for(path: Path, config: str | None) -> tuple[Case, str]:
    """The case to analyse with: --config, else the case stored in a geardiag NetCDF (an invalid one refused),
    else the built-in reference, saying so (:func:`geardiag.io.store.case_for`)."""
    from geardiag.io import store

    try:
        return (store.case_for(path, load(config))[0], config) if config is not None else store.case_for(path)[:2]
    except ParameterError as exc:
        fail(as_options(str(exc), ARGUMENTS))


ARGUMENTS = {"quantity": "--quantity", "rotor_hz": "--rotor-hz", "tacho": "--tacho", "case": "-c CONFIG"}
"""The library's arguments a message may name, as the diagnose command's options."""
MODEL_ONLY = ("--levels", "--kind", "--plot", "--cache", "--workers")
"""Options of the model-based diagnosis: its model grid (levels, kind, cache, workers) and its figures (plot)."""


TABLE_ROWS = 40
"""Findings printed in the diagnosis table: every evidence line first, then the strongest others."""


def _fmt(value: float, digits: int = 3) -> str:
    return "-" if value is None or (isinstance(value, float) and math.isnan(value)) else f"{value:.{digits}f}"


@app.command()
def diagnose(
    signal_path: Annotated[Path, typer.Argument(metavar="SIGNAL",
                                                help="Signal: geardiag NetCDF (.nc), CSV, WAV or TDMS file.")],
    config: Annotated[Optional[str], typer.Option(
        "--config", "-c", help="Built-in configuration or TOML file; default: the case stored in a geardiag "
                               "NetCDF, else kumar-roy-2022.")] = None,
    channel: Annotated[Optional[str], typer.Option(
        "--channel", help="Channel: contact_force:sun-planet_1 or velocity:sun (NetCDF), a column (CSV), "
                          "an index (WAV), group/channel (TDMS).")] = None,
    fs: Annotated[Optional[float], typer.Option("--fs", help="Sample rate [Hz] where the file has no time base.")
                  ] = None,
    rotor_hz: Annotated[Optional[float], typer.Option(
        "--rotor-hz", help="Constant rotor speed [Hz]; default: estimated from the mesh lines.")] = None,
    tacho: Annotated[Optional[str], typer.Option(
        "--tacho", help="Tachometer channel of the same file (tacho:generator in a geardiag NetCDF; a CSV or TDMS "
                        "column with --tacho-shaft and --tacho-ppr): the rotor angle from its pulses, and the "
                        "order domain when the speed varies.")] = None,
    tacho_shaft: TachoShaftOption = None,
    tacho_ppr: TachoPprOption = None,
    phase_tacho: Annotated[Optional[str], typer.Option(
        "--phase-tacho", help="The rotor's once-per-revolution mark of the same file (tacho:rotor in a geardiag "
                              "NetCDF): the origin of --tacho's angle, which a ring accelerometer's windowed averages "
                              "need at a varying speed when --tacho is on another shaft.")] = None,
    quantity: Annotated[Optional[str], typer.Option(
        "--quantity", help="What the signal measures: contact_force:MESH, velocity:DOF (speed:DOF) or "
                           "acceleration:SENSOR (an accelerometer of the config's [[sensors]]); default: from a "
                           "NetCDF channel name; required for CSV, WAV and TDMS.")] = None,
    levels: Annotated[Optional[str], typer.Option(
        "--levels", help="Fault severities of the model grid, comma separated (must include 0).")] = None,
    gears: Annotated[Optional[str], typer.Option(
        "--gears", help="Gears to judge, comma separated (e.g. sun,planet_1); default every gear.")] = None,
    kind: Annotated[Optional[str], typer.Option(
        "--kind", help="The fault the model grid puts on each gear: crack, spall or missing (default crack).")] = None,
    cache: Annotated[Optional[Path], typer.Option(
        "--cache", help="Folder caching the model grid (default ~/.cache/geardiag/grid).")] = None,
    workers: Annotated[Optional[int], typer.Option("--workers", "-w",
                                                   help="Worker processes simulating the grid.")] = None,
    as_json: JsonOption = False,
    plot: Annotated[Optional[Path], typer.Option(
        "--plot", help="Folder for spectrum-bands.png (0-35, 35-100, 100-350 Hz) and reference-curve.png.")] = None,
    baseline: Annotated[Optional[Path], typer.Option(
        "--baseline", metavar="REFERENCE", help="Compare with this healthy record of the same machine and channel "
        "instead of a model: verdict changed/unchanged and which gear's comb (a kinematics-only config suffices; "
        "--gears judges only those gears; the model grid's and figures' options do not apply).")] = None,
):
    """Model-based diagnosis of a tooth fault on any gear: findings, verdict, the gear, severity with its interval."""
    check_tacho(tacho, tacho_shaft, tacho_ppr)
    if tacho is not None and rotor_hz is not None:
        fail(f"--rotor-hz = {rotor_hz}: give a constant rotor speed or --tacho {tacho}, not both")
    if phase_tacho is not None and tacho is None:
        fail(f"--phase-tacho = {phase_tacho}: is the origin of --tacho's angle; give --tacho CHANNEL too")
    speed_reference = {"tacho": tacho, "tacho_shaft": tacho_shaft, "tacho_ppr": tacho_ppr}
    if baseline is not None:
        if phase_tacho is not None:
            fail(f"--phase-tacho = {phase_tacho}: is for the model-based diagnosis; the baseline compares spectra, "
                 "which need no origin")
        for option, value in zip(MODEL_ONLY, (levels, kind, plot, cache, workers)):
            if value is not None:  # no model grid, no figure of a comparison: refused rather than ignored
                fail(f"{option} = {str(value)!r}: applies to the model-based diagnosis only (its model grid or "
                     f"figures); --baseline compares two records, without a model: leave {option} out")
        from geardiag.cli.baseline import run_baseline

        return run_baseline(signal_path, baseline, config, channel, quantity, fs, rotor_hz, as_json,
                            gears=parse_gears(gears, None), **speed_reference)
    check_workers(workers)
    if plot is not None:
        check_output_folder(plot, "--plot")
    if cache is not None:
        check_output_folder(cache, "--cache")
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn

    from geardiag import diagnose as dg
    from geardiag.errors import SignalError

    case = load(config) if config is not None else None
    grid_levels = dg.DEFAULT_LEVELS if levels is None else parse_levels(levels, "--levels")
    kind = "crack" if kind is None else kind
    if kind not in dg.KINDS:
        fail(f"--kind = {kind!r}: must be one of {', '.join(dg.KINDS)}")
    judged = parse_gears(gears, case)
    if rotor_hz is not None and not (math.isfinite(rotor_hz) and rotor_hz > 0):
        fail(f"--rotor-hz = {rotor_hz}: must be a finite number > 0 Hz")
    bar = Progress("[progress.description]{task.description}", BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                   console=err, transient=True)
    jobs: list = []

    def tell(done, total):  # the bar appears with the grid's first report, after the record's checks have passed
        if not jobs:
            bar.start()
            jobs.append(bar.add_task("model grid (cases)", total=total))
        bar.update(jobs[0], completed=done, total=total)

    try:
        result = dg.diagnose_file(signal_path, channel, case=case, quantity=quantity, fs=fs, rotor_hz=rotor_hz,
                                  **speed_reference, phase_tacho=phase_tacho, levels=grid_levels, gears=judged,
                                  kind=kind, cache=cache, workers=workers, progress=tell)
    except (SignalError, ParameterError) as exc:
        message = as_options(as_option(exc), ARGUMENTS)
        fail(f"{signal_path}: {message}" if str(signal_path) not in message else message)
    finally:
        if jobs:
            bar.stop()
    if config is not None:
        result = replace(result, case_source=config)
    what = result.quantity
    if plot is not None:
        from geardiag.report.plots import plot_reference_curve, plot_spectrum_bands

        plot.mkdir(parents=True, exist_ok=True)
        evidence = [f.frequency_hz for f in result.findings if f.counts_as_evidence]
        plot_spectrum_bands(result.reading.spectrum, result.peaks, plot / "spectrum-bands.png",
                            reference=result.model_spectrum, evidence=evidence,
                            title=f"{signal_path.name} ({what.name}): {result.verdict}")
        plot_reference_curve(result, plot / "reference-curve.png")
    if as_json:
        print_json({"file": str(signal_path), **result.as_dict()})
        return
    table = Table("line", "frequency [Hz]", "amplitude", "floor", "SNR [dB]", "healthy model", "evidence", "note",
                  title=f"findings in {signal_path.name} ({result.signal_name}) as {what.name}")
    # a windowed synchronous average reads hundreds of orders: the table holds the evidence and the strongest rest
    ranked = sorted(result.findings, key=lambda f: (not f.counts_as_evidence, -f.snr_db))
    shown, hidden = ranked[:TABLE_ROWS], ranked[TABLE_ROWS:]
    for f in sorted(shown, key=lambda f: f.frequency_hz):
        table.add_row(f.label, f"{f.frequency_hz:.3f}", f"{f.amplitude:.4g}", f"{f.floor:.3g}", f"{f.snr_db:.1f}",
                      f"{f.model_healthy_amplitude:.3g}", "yes" if f.counts_as_evidence else "no", f.note)
    console.print(table)
    if hidden:
        evidence = sum(f.counts_as_evidence for f in hidden)
        console.print(f"  {len(hidden)} more lines read ({evidence} of them evidence, the rest weaker than those "
                      "shown); --json lists every one")
    low, high = result.severity_interval
    judged = f"{result.gear.gear} {result.gear.kind}"
    console.print(f"[bold]verdict: {result.verdict}[/]; {judged} severity estimate {_fmt(result.severity_estimate)}, "
                  f"95 % interval [{_fmt(low)}, {'beyond the grid' if math.isnan(high) else _fmt(high)}]")
    for gear in result.gears:
        console.print(f"  {gear.gear}: {gear.verdict}, {gear.evidence_count} evidence lines, severity "
                      f"{_fmt(gear.severity_estimate)} [{_fmt(gear.severity_interval[0])}, "
                      f"{_fmt(gear.severity_interval[1])}]")
    for reason in result.reasons:
        console.print(f"  {reason}")
    console.print(f"  model: {result.case_source}; quantity {what.name} ({result.quantity_source}); "
                  f"detection threshold {result.threshold_db:.1f} dB; "
                  f"{result.evidence_count} evidence lines of {result.lines_used} read")
    if plot is not None:
        console.print(f"plots written to {plot}")


@app.command()
def spectrum(
    file: Annotated[Path, typer.Argument(help="Signal file: geardiag NetCDF (.nc), CSV, WAV or TDMS.")],
    variable: Annotated[str, typer.Option("--variable", "--channel", help="Channel, e.g. contact_force:sun-planet_1 "
                                                                          "or velocity:sun (--channel as diagnose "
                                                                          "names it).")],
    band: Annotated[Optional[tuple[float, float]], typer.Option(
        "--band", help="Band LO HI [Hz]; default 0-350 Hz (or up to fs/2).")] = None,
    plot: Annotated[Optional[Path], typer.Option("--plot", help="Write the spectrum (log amplitude, labelled "
                                                                "peaks) to this PNG.")] = None,
    config: Annotated[Optional[str], typer.Option(
        "--config", "-c", help="Configuration for the line catalogue; default: the file's case, else "
                               "kumar-roy-2022.")] = None,
    fs: Annotated[Optional[float], typer.Option("--fs", help="Sample rate [Hz] where the file has no time base.")
                  ] = None,
    rotor_hz: Annotated[Optional[float], typer.Option(
        "--rotor-hz", help="Rotor speed [Hz] for the labels; default: estimated from the mesh lines.")] = None,
    orders: Annotated[bool, typer.Option(
        "--orders", help="Order spectrum: the record resampled at constant rotor angle (with --tacho, else the angle "
                         "tracked from the first mesh line), peaks in rotor orders.")] = False,
    tacho: Annotated[Optional[str], typer.Option(
        "--tacho", help="Tachometer channel of the same file for --orders (tacho:generator in a geardiag NetCDF).")
                     ] = None,
    tacho_shaft: TachoShaftOption = None,
    tacho_ppr: TachoPprOption = None,
    as_json: JsonOption = False,
):
    """Amplitude spectrum of one channel with its peaks labelled (no diagnosis); in rotor orders with --orders."""
    if plot is not None:
        check_figure_file(plot, "--plot")
    if tacho is not None and not orders:
        fail(f"--tacho = {tacho}: is the speed reference of an order spectrum; add --orders")
    check_tacho(tacho, tacho_shaft, tacho_ppr)
    signal = _read_input(file, variable, fs)  # a bad file is refused before the analysis is imported

    from geardiag.analysis.spectra import amplitude_spectrum
    from geardiag.analysis.speed import SpeedWarning, estimate_rotor_speed
    from geardiag.errors import SignalError
    from geardiag.features import labelled_peaks

    case, case_source = _case_for(file, config)
    nyquist = signal.sample_rate / 2
    lo, hi = (0.0, min(350.0, nyquist)) if band is None else band
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 <= lo < hi <= nyquist):
        fail(f"--band = {lo:g} {hi:g}: needs 0 <= LO < HI <= fs/2 = {nyquist:g} Hz")
    source = "given"
    if rotor_hz is None:
        try:
            ratios = characteristic_frequencies(case.drivetrain, 1.0).mesh_hz
            estimate = estimate_rotor_speed(signal.samples, signal.sample_rate, ratios, case.operating.rotor_speed)
            rotor_hz, source = estimate.rotor_hz, "estimated from the mesh lines"
            if not estimate.consistent:  # as the diagnosis warns (geardiag.diagnose.run.speed_of)
                warnings.warn(f"rotor speed {rotor_hz:.6g} Hz (estimated): "
                              f"{as_options(estimate.inconsistency(), {'rotor_hz': '--rotor-hz'})}", SpeedWarning)
                source += ", not confirmed by the other stages' lines"
        except SignalError:
            rotor_hz, source = case.operating.rotor_speed, "the configuration's (no mesh line found)"
    elif not (math.isfinite(rotor_hz) and rotor_hz > 0):
        fail(f"--rotor-hz = {rotor_hz}: must be a finite number > 0 Hz")
    domain = None
    try:
        if orders:  # the record at constant rotor-angle steps, read at its mean speed: f / mean = rotor order
            from geardiag.condition import read_tacho
            from geardiag.diagnose.run import conditioned_record
            from geardiag.features import gear_combs

            reference = None if tacho is None else read_tacho(file, tacho, shaft=tacho_shaft,
                                                               pulses_per_rev=tacho_ppr, sample_rate=fs)
            conditioned, speed = conditioned_record(signal, case, gear_combs(case.drivetrain), tacho=reference)
            if conditioned.domain != "order" and conditioned.rotor_hz is None and math.isnan(conditioned.variation):
                fail(f"{file}: --orders: no rotor angle ({conditioned.source}); give --tacho")
            signal, rotor_hz, source = conditioned.signal, speed.rotor_hz, conditioned.source
            domain = conditioned
        spec = amplitude_spectrum(signal.samples, signal.sample_rate, window="hann", unit=signal.unit)
        found = labelled_peaks(spec, case, rotor_hz, (lo, hi))
    except SignalError as exc:
        fail(f"{file}: {as_options(as_option(exc), {'rotor_hz': '--rotor-hz or --tacho'})}")
    unit_of = "order" if orders else "Hz"
    scale = 1 / rotor_hz if orders else 1.0  # [Hz at the mean speed] -> rotor orders
    if plot is not None:
        from geardiag.report.plots import plot_spectrum_bands

        shown = spec if not orders else replace(spec, frequency=spec.frequency * scale, axis="order")
        shown_found = found if not orders else tuple(replace(p, frequency_hz=p.frequency_hz * scale) for p in found)
        plot_spectrum_bands(shown, shown_found, plot, bands=((lo * scale, hi * scale),), labels_per_band=30,
                            title=f"{file.name}: {signal.name}" + (" (rotor orders)" if orders else ""))
    if as_json:
        out = {"file": str(file), "channel": signal.name, "unit": signal.unit, "band_hz": [lo, hi],
               "rotor_hz": rotor_hz, "rotor_hz_source": source, "config": case_source,
               "resolution_hz": spec.bin_width, "peaks": [p.as_dict() for p in found]}
        if orders:
            out |= {"axis": "order", "resolution_orders": spec.bin_width * scale, "domain": domain.domain,
                    "speed_variation": None if math.isnan(domain.variation) else domain.variation,
                    "peak_orders": [p.frequency_hz * scale for p in found]}
        print_json(out)
        return
    table = Table(f"{'order' if orders else 'frequency [Hz]'}", f"amplitude [{signal.unit or '-'}]", "SNR [dB]",
                  "line", "kind", "or also",
                  title=f"peaks of {signal.name} in {file.name}, {lo * scale:g}-{hi * scale:g} {unit_of}")
    for p in found:
        table.add_row(f"{p.frequency_hz * scale:.3f}", f"{p.amplitude:.4g}", f"{p.snr_db:.1f}", p.label or "?",
                      p.kind or "", ", ".join(p.alternatives[:3]))
    console.print(table)
    console.print(f"{len(found)} peaks above the floor; rotor speed {rotor_hz:.6g} Hz ({source}); "
                  f"bin width {spec.bin_width * scale:.4g} {unit_of}; lines from {case_source}")
    if domain is not None:
        console.print(f"  {domain.note}")
    if plot is not None:
        console.print(f"plot written to {plot}")


