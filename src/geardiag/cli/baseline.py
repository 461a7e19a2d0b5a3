"""``geardiag diagnose SIGNAL --baseline REFERENCE``: the baseline comparison's output (table or JSON)."""

from __future__ import annotations

from pathlib import Path

from rich.table import Table

from geardiag.cli.common import as_option, as_options, console, fail, load, print_json
from geardiag.errors import ParameterError, SignalError

OPTIONS = {"rotor_hz": "--rotor-hz", "quantity": "--quantity", "case": "-c CONFIG"}
"""Library arguments a message may name ("with quantity", "(rotor_hz)", "rotor_hz = ..."), as the command's options."""


def run_baseline(signal_path: Path, reference: Path, config: str | None, channel: str | None, quantity: str | None,
                 fs: float | None, rotor_hz: float | None, as_json: bool, gears: tuple[str, ...] | None = None,
                 **speed_reference) -> None:
    """Compare ``signal_path`` with the healthy ``reference`` (:func:`geardiag.baseline.compare_files`) and print it.

    The case: ``config``, else the one the record (or the reference) stores, else the built-in
    reference, as the model-based diagnosis resolves it (:func:`geardiag.io.store.case_for`).
    """
    from dataclasses import replace

    from geardiag import baseline

    try:
        result = baseline.compare_files(signal_path, reference, None if config is None else load(config), channel,
                                        quantity=quantity, fs=fs, rotor_hz=rotor_hz, gears=gears, **speed_reference)
    except (SignalError, ParameterError) as exc:
        message = as_options(as_option(exc), OPTIONS)
        fail(f"{signal_path}: {message}" if str(signal_path) not in message else message)
    if config is not None:
        result = replace(result, case_source=config)
    source = result.case_source
    if as_json:
        print_json({"file": str(signal_path), **result.as_dict()})
        return
    table = Table("feature", "reference at the test's speed" if result.speed_matched else "reference", "spread", "test",
                  "shift", "threshold", "changed",
                  title=f"{result.signal_name} against the healthy {result.reference_name}")
    for c in sorted(result.changes, key=lambda c: -c.ratio):
        table.add_row(c.name, f"{c.reference_mean:.4g}", f"{c.reference_spread:.3g}", f"{c.test_mean:.4g}",
                      f"{c.shift:+.3g}", f"{c.threshold:.3g}", "yes" if c.changed else "")
    console.print(table)
    console.print(f"[bold]verdict: {result.verdict}[/]" + (f"; the {result.fault_gear} comb changed"
                                                          if result.fault_gear else ""))
    for reason in result.reasons:
        console.print(f"  {reason}")
    for c in result.lines:
        console.print(f"  {c.name}: {c.shift:+.2f} {c.unit} (threshold {c.threshold:.2f})")
    console.print(f"  config {source} (kinematics); quantity {result.quantity}; angle: reference "
                  f"{result.angle_sources[0]}, test {result.angle_sources[1]}; read in rotor orders (speed varies "
                  f"{100 * result.variations[0]:.3g} % over the reference, {100 * result.variations[1]:.3g} % over "
                  f"the test)")
