"""What every command shares: the Typer app, the consoles, the one-line error, config loading, JSON output."""

from __future__ import annotations

import json
import os
import re
import sys
import tempfile
import warnings
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import Annotated, Optional

import numpy as np
import typer
from rich.console import Console
from rich.markup import escape
from typer.core import TyperGroup

from geardiag import __version__
from geardiag.errors import ParameterError, SignalError
from geardiag.io.config import load_case
from geardiag.io.profile import check_speed_profile
from geardiag.params import Case, Fault


class _Commands(TyperGroup):
    """The commands, with one net under them: a library's input error (:class:`geardiag.errors.ParameterError`,
    :class:`~geardiag.errors.SignalError`) that a command did not turn into its own line ends as the one line
    too, never as a traceback. (Each command still checks its input first, before anything long.) So does a
    simulation that overflowed (FloatingPointError, :func:`geardiag.solve.system.check_growth`): an unstable
    system comes from its input (a sun of 1e300 kg m^2 among gears of a few), and the line says what to check."""

    def invoke(self, ctx):
        try:
            return super().invoke(ctx)
        except (ParameterError, SignalError, FloatingPointError) as exc:
            fail(str(exc))


# help texts are plain text: their units in brackets ("[s]", "[Hz]") are not rich markup tags to be eaten
app = typer.Typer(cls=_Commands, add_completion=False, no_args_is_help=True, rich_markup_mode=None,
                  help="Model-based diagnosis of gear tooth faults in wind-turbine gearboxes.")
config_app = typer.Typer(cls=_Commands, no_args_is_help=True, rich_markup_mode=None,
                         help="List and print the built-in drivetrain configurations.")
app.add_typer(config_app, name="config")

# tables are wide: 120 columns when the output is not a terminal (a pipe, a file, a test)
console = Console(width=None if sys.stdout.isatty() else 120)
err = Console(stderr=True)

ConfigOption = Annotated[
    str, typer.Option("--config", "-c", help="Built-in configuration name or path of a TOML file.")
]
JsonOption = Annotated[bool, typer.Option("--json", help="Print one JSON object instead of tables.")]
TachoShaftOption = Annotated[Optional[str], typer.Option(
    "--tacho-shaft", help="Shaft the tachometer is on (rotor, generator, ...), where the file does not say.")]
TachoPprOption = Annotated[Optional[int], typer.Option(
    "--tacho-ppr", help="Tachometer pulses per revolution, where the file does not say.")]
SPEED_FIELDS = ("gears", "tacho", "tacho_shaft", "tacho_ppr")
"""Library fields that are command-line options of the same name (``tacho_ppr`` -> ``--tacho-ppr``)."""


def check_tacho(tacho: str | None, tacho_shaft: str | None, tacho_ppr: int | None) -> None:
    """The tachometer options make sense together: pulses >= 1, a shaft or pulse count only with a channel."""
    if tacho_ppr is not None and tacho_ppr < 1:
        fail(f"--tacho-ppr = {tacho_ppr}: must be an integer >= 1 (pulses per revolution)")
    if tacho is None and (tacho_shaft is not None or tacho_ppr is not None):
        fail("--tacho-shaft / --tacho-ppr: need --tacho CHANNEL, the tachometer channel they describe")


def as_option(exc: Exception) -> str:
    """The message of a library error whose field is a command-line option (SPEED_FIELDS), naming the option."""
    message, field = str(exc), getattr(exc, "field", None)
    if field in SPEED_FIELDS:
        message = message.replace(f"{field} = ", f"--{field.replace('_', '-')} = ", 1)
    return message


def as_options(message: str, options: dict[str, str]) -> str:
    """A library message naming an argument ("give it with quantity", "(rotor_hz)", "quantity = ...") names the
    option instead."""
    for argument, option in options.items():
        message = message.replace(f"with {argument}", f"with {option}").replace(f"({argument})", f"({option})")
        if message.startswith(f"{argument} = "):
            message = option + message[len(argument):]
    return message


FaultOption = Annotated[Optional[list[str]], typer.Option(
    "--fault", help="A tooth fault GEAR:KIND:SEVERITY[:TOOTH] (kind crack, spall or missing), e.g. planet_2:crack:0.2; "
                    "repeatable; the first of a kind on a gear replaces the config's fault of that kind on that "
                    "gear, a later one on another tooth adds a second fault, on the same tooth replaces the earlier.")]


_CONTROL = re.compile(r"[\x00-\x1f\x7f-\x9f]")


def plain(text: object) -> str:
    """``text`` as data for one output line: control characters (newlines, ANSI escapes) shown as ``?``,
    rich markup (``[red]``, ``[link=...]``) escaped so it prints as typed."""
    return escape(_CONTROL.sub("?", str(text)))


def fail(message: str, code: int = 2) -> None:
    """End with one line (never wrapped) naming the field, the value and what is valid; exit status 2.

    The message is data: whatever the user typed in it prints as typed, on this one line.
    """
    err.print(f"[bold red]error:[/] {plain(message)}", highlight=False, soft_wrap=True)
    raise typer.Exit(code=code)


def _one_line_warning(message, category, filename, lineno, line=None) -> str:
    """A warning as one line, ``warning: CATEGORY: message`` (no source line: the user did not write it)."""
    return f"warning: {category.__name__}: {_CONTROL.sub('?', str(message))}\n"


def check_workers(workers: int | None, option: str = "--workers") -> None:
    """Worker processes of a local cluster: at least 1, at most twice the cores (each is a Python process with
    its own copy of the model and its compiled kernels; more than the cores only queue for them)."""
    most = 2 * (os.cpu_count() or 1)
    if workers is not None and not 1 <= workers <= most:
        fail(f"{option} = {workers}: must be an integer from 1 to {most} (worker processes: at most twice this "
             f"machine's {os.cpu_count() or 1} cores)")


def _nearest_existing(path: Path) -> Path:
    path = Path(os.path.abspath(path))
    while not path.exists() and path != path.parent:
        path = path.parent
    return path


def check_output_file(path: Path, option: str, *, parents: bool = True) -> None:
    """Refuse, before anything is computed, a file output that cannot be written.

    ``path`` must not be a folder; with ``parents`` its missing folders are created when it is
    written (so the nearest existing one must be a writable folder), without them its folder must exist.
    """
    if path.is_dir():
        fail(f"{option} = {str(path)!r}: is a folder; give a file name")
    folder = Path(os.path.abspath(path)).parent
    if not parents and not folder.is_dir():
        what = "is a file, not a folder" if folder.exists() else "does not exist"
        fail(f"{option} = {str(path)!r}: the folder {str(folder)!r} {what}")
    _check_writable_under(folder, path, option)


def check_figure_file(path: Path, option: str, *, parents: bool = True) -> None:
    """:func:`check_output_file`, and a suffix matplotlib writes (.png, .svg, .pdf, ...), before anything is drawn."""
    check_output_file(path, option, parents=parents)
    from matplotlib.figure import Figure  # noqa: PLC0415 (only with a figure to write)

    formats = sorted(Figure().canvas.get_supported_filetypes())
    if path.suffix.lower().lstrip(".") not in formats:
        fail(f"{option} = {str(path)!r}: a figure file must end in one of {', '.join('.' + f for f in formats)}")


def check_output_folder(path: Path, option: str) -> None:
    """Refuse, before anything is computed, a folder output that is a file or cannot be created."""
    if path.exists() and not path.is_dir():
        fail(f"{option} = {str(path)!r}: is a file; give a folder (it is created if missing)")
    _check_writable_under(path, path, option)


def _check_writable_under(folder: Path, path: Path, option: str) -> None:
    """``folder``'s nearest existing ancestor must be a writable folder (``path`` is what the user gave)."""
    base = _nearest_existing(folder)
    if not base.is_dir():
        fail(f"{option} = {str(path)!r}: {str(base)!r} is a file, not a folder")
    # a file made and removed there: permissions alone do not say (a root user, a read-only or virtual file system)
    try:
        with tempfile.TemporaryFile(dir=base):
            pass
    except OSError as exc:
        why = exc.strerror or type(exc).__name__
        fail(f"{option} = {str(path)!r}: the folder {str(base)!r} is not writable ({why})")


def load(config: str) -> Case:
    """The case of ``--config``, its speed profile file read too: a bad value is the config's error, now."""
    try:
        case = load_case(config)
        check_speed_profile(case)
        return case
    except ParameterError as exc:
        fail(str(exc) if exc.field == "config" else f"{config}: {exc}")


def print_json(obj) -> None:
    sys.stdout.write(json.dumps(obj, indent=2, default=jsonable) + "\n")


def jsonable(x):
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, np.generic):
        return x.item()
    raise TypeError(f"not JSON serialisable: {type(x).__name__}")


def show_version(value: bool):
    if value:
        console.print(f"geardiag {__version__}")
        raise typer.Exit()


@app.callback()
def main(
    version: Annotated[
        Optional[bool], typer.Option("--version", callback=show_version, is_eager=True, help="Print the version.")
    ] = None,
):
    """Model-based diagnosis of gear tooth faults in wind-turbine gearboxes."""
    warnings.formatwarning = _one_line_warning  # a command's warnings (a cached case moved aside) one line each


def with_crack(case: Case, level: float | None, faults: Sequence[str] = ()) -> Case:
    """``case`` with ``--crack LEVEL`` (a sun crack) and each ``--fault GEAR:KIND:SEVERITY[:TOOTH]``."""
    try:
        if level is not None:
            case = case.with_fault("sun", "crack", level)
    except ParameterError as exc:
        fail(f"--crack: {exc}")
    added: list[Fault] = []
    for text in faults:
        parts = text.split(":")
        try:
            if len(parts) not in (3, 4):
                raise ValueError
            severity, tooth = float(parts[2]), int(parts[3]) if len(parts) == 4 else 0
        except ValueError:
            fail(f"--fault = {text!r}: must be GEAR:KIND:SEVERITY or GEAR:KIND:SEVERITY:TOOTH, e.g. sun:crack:0.3, "
                 "planet_2:spall:0.5, gear4:missing:1:7")
        try:
            fault = Fault(parts[0], parts[1], severity, tooth)
            earlier = [f for f in added if (f.gear, f.kind) == (fault.gear, fault.kind)]  # given by an earlier --fault
            old = next((f for f in earlier if f.tooth == tooth), None) if earlier else case.fault(parts[0], parts[1])
            case = replace(case, faults=(*(f for f in case.faults if f is not old), fault))
        except ParameterError as exc:
            fail(f"--fault = {text!r}: {exc}")
        added = [*(f for f in added if f is not old), fault]
    return case


def parse_gears(text: str | None, case: Case | None) -> tuple[str, ...] | None:
    """``--gears sun,planet_1``: gears of ``case``'s drivetrain (None: every gear).

    Without a case (the one a signal file stores is read later) only the list is checked here;
    the diagnosis checks the names against the drivetrain.
    """
    if text is None:
        return None
    gears = tuple(g.strip() for g in text.split(",") if g.strip())
    twice = sorted({g for g in gears if gears.count(g) > 1})
    if twice:
        fail(f"--gears = {text!r}: names {', '.join(twice)} more than once; each gear once, comma separated")
    if case is None:
        if not gears:
            fail(f"--gears = {text!r}: must name at least one gear, e.g. sun,planet_1")
        return gears
    known = [name for parts in case.drivetrain.layout() for name in parts.gears]
    unknown = [g for g in gears if g not in known]
    if not gears or unknown:
        fail(f"--gears = {text!r}: must name gears of {case.drivetrain.name}, comma separated: {', '.join(known)}")
    return gears


def parse_levels(text: str, option: str) -> tuple[float, ...]:
    """Crack levels from ``0,0.1,0.3``; each in [0, 1]."""
    try:  # an empty item ("0,,0.2") is a typo, not a level to drop
        levels = tuple(float(x) for x in text.split(","))
    except ValueError:
        levels = ()
    if not levels or any(not (0 <= x <= 1) for x in levels):
        fail(f"{option} = {text!r}: must be comma-separated crack levels in [0, 1], e.g. 0,0.1,0.3")
    return levels


def progress_bar():
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    return Progress(TextColumn("[progress.description]{task.description}"), BarColumn(),
                    TextColumn("{task.completed:.1f}/{task.total:.1f} s simulated"),
                    TimeElapsedColumn(), TimeRemainingColumn(), console=err, transient=False)
