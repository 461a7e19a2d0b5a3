"""Read and write an operating profile as CSV (SCADA-like): time, rotor speed, input torque.

The file has a header row naming at least the columns ``time_s`` [s], ``rotor_speed_hz``
[Hz] and ``input_torque_nm`` [N m], in any order and case (a spreadsheet's byte-order mark
is skipped); other columns (SCADA exports carry many) are not read, but a column named twice
is refused, since which of the two is meant cannot be told. Lines starting with ``#`` are
comments. Each error is one line naming the file, the row (as numbered in the file, the
header being row 1) and column, the value and what would be valid: a missing column, a cell
that is not a finite number, time that does not increase, a negative speed, fewer than two
rows, or a file larger than ``max_bytes`` (checked before it is read). The field is the config key that names the file,
``operating.speed_profile``, followed by the file and the row:
``operating.speed_profile: neg.csv row 2, rotor_speed_hz = -0.3: must be >= 0 Hz ...``.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from geardiag.errors import ParameterError
from geardiag.operating.profile import OperatingProfile, check_samples
from geardiag.params import Case

__all__ = ["COLUMNS", "MAX_PROFILE_BYTES", "read_profile", "write_profile", "check_speed_profile"]

COLUMNS = ("time_s", "rotor_speed_hz", "input_torque_nm")
MAX_PROFILE_BYTES = 64 * 2**20
"""Largest profile file read [bytes] (64 MiB, about 1.5 million rows of three numbers)."""


def read_profile(path, *, max_bytes: int = MAX_PROFILE_BYTES, field: str = "operating.speed_profile"
                 ) -> OperatingProfile:
    """The :class:`~geardiag.operating.profile.OperatingProfile` of a CSV file (module docstring).

    Errors are :class:`ParameterError` s naming ``field`` (the config key or option that gave the
    path), then the file's name and the row where one is at fault.
    """
    p = Path(path)
    if not p.is_file():
        raise ParameterError(field, str(p), "does not exist or is not a file; give the path of a CSV file "
                             f"({', '.join(COLUMNS)})")
    size = p.stat().st_size
    if size > max_bytes:
        raise ParameterError(field, str(p), f"is {size} bytes, larger than the {max_bytes} bytes a profile "
                             "may have; resample it to a coarser time step")
    try:
        with p.open(newline="", encoding="utf-8-sig") as fh:
            rows = [(n, r) for n, r in enumerate(csv.reader(fh), start=1)
                    if r and not r[0].lstrip().startswith("#")]
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise ParameterError(field, str(p), f"cannot be read as CSV ({type(exc).__name__}: {exc})") from None
    if not rows:
        raise ParameterError(field, str(p), f"is empty; it needs a header row {', '.join(COLUMNS)}")

    def at_row(row_number: int, column: str | None = None) -> str:
        return f"{field}: {p.name} row {row_number}{f', {column}' if column else ''}"

    header_row, header = rows[0]
    names = [h.strip().lower() for h in header]
    for column in COLUMNS:
        if column not in names:
            raise ParameterError(at_row(header_row), ",".join(names)[:200],
                                 f"has no column {column!r}; a speed profile needs the columns {', '.join(COLUMNS)}")
        if names.count(column) > 1:
            raise ParameterError(at_row(header_row), ",".join(names)[:200],
                                 f"names the column {column!r} {names.count(column)} times; name it once")
    at = [names.index(c) for c in COLUMNS]
    body = rows[1:]
    if len(body) < 2:
        raise ParameterError(field, str(p), f"has {len(body)} row(s) of values; a profile needs at least 2")
    table = np.empty((len(body), 3))
    for i, (row_number, row) in enumerate(body):
        for j, (column, k) in enumerate(zip(COLUMNS, at)):
            cell = row[k].strip() if k < len(row) else ""
            try:
                value = float(cell)
            except ValueError:
                value = math.nan
            if not math.isfinite(value):
                raise ParameterError(at_row(row_number, column), cell[:40] or "(empty)", "must be a finite number")
            table[i, j] = value
    check_samples(table[:, 0], table[:, 1], lambda i, column: at_row(body[i][0], column))
    return OperatingProfile(table[:, 0], table[:, 1], table[:, 2], source=str(p))


def write_profile(profile: OperatingProfile, path) -> None:
    """Write ``profile`` as CSV; :func:`read_profile` gives it back exactly (shortest round-trip digits)."""
    with Path(path).open("w", newline="", encoding="utf-8") as fh:
        writer = csv.writer(fh)
        writer.writerow(COLUMNS)
        for row in zip(profile.time, profile.rotor_speed, profile.input_torque):
            writer.writerow([repr(float(v)) for v in row])


def check_speed_profile(case: Case) -> None:
    """Read the ``operating.speed_profile`` file ``case`` names, if any: a ParameterError naming that key when the
    file is missing or is not a profile (:func:`read_profile`).

    The path is taken as given (relative to the working directory, as the simulation reads it).
    Called where a case comes from a file or a sweep, not by :func:`case_from_dict` itself: a
    result file's case is read back whether its profile is still there or not.
    """
    if case.operating.speed_profile is not None:
        read_profile(case.operating.speed_profile, field="operating.speed_profile")
