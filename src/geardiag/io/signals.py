"""Read a signal to analyse: geardiag's own NetCDF results, CSV, WAV or TDMS.

Every reader returns a :class:`Signal`: equally spaced samples [unit] at one sample
rate [Hz], with a name, a unit and where it came from. Bad input raises
:class:`SignalError` (a ``ValueError``) naming the file, channel, sample or setting,
the value, and what would be valid.

Channels, by format:

- NetCDF (``.nc``): ``"variable"`` for a variable over ``time`` only, or
  ``"variable:label"`` with one label per further dimension of the variable, in the
  variable's dimension order, separated by ``:``: ``"contact_force:sun-planet_1"``
  (dims time, mesh), ``"velocity:sun"`` (dims time, dof), ``"acceleration:housing"``
  (dims sensor_time, sensor), ``"tacho:rotor"``. A label is the coordinate value as
  text, or the integer position where the dimension has no coordinate. The time
  dimension is ``time`` or one whose coordinate is marked as CF time (``axis = "T"`` or
  ``standard_name = "time"``, as the sensors' ``sensor_time``); its coordinate [s] must
  be equally spaced.
- CSV (``.csv``, ``.txt``): the column name. The first row names the columns, a unit
  may follow in brackets (``"contact_force [N]"``) and the channel may be given with or
  without it. Time comes from a column named ``time`` or ``t`` (unit s, ms or us in
  brackets; default s) or ``time_s`` (seconds, as in an operating-profile CSV), or from
  ``sample_rate``; lines starting with ``#`` are skipped.
- WAV (``.wav``): the channel index, ``"0"``, ``"1"``, ...; omitted for a mono file.
  Integer samples are scaled to full scale 1 (times ``full_scale``).
- TDMS (``.tdms``): ``"group/channel"``, a channel of numbers (not strings or
  timestamps). The sample rate is 1 / ``wf_increment`` of the channel, or
  ``sample_rate``; the unit is its ``unit_string`` property.

Every sample must be finite and at most :data:`LARGEST_SAMPLE` in magnitude. A WAV or TDMS
file cut short (a header, chunk or segment announcing more bytes than the file holds) is
refused, not read in part.

:func:`check_signal` then refuses a signal too short for a needed frequency resolution
(and says how long it must be) or sampled below twice the highest frequency needed.
"""

from __future__ import annotations

import csv
import math
import re
import struct
import warnings
from array import array
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from geardiag.analysis.spectra import record_length
from geardiag.errors import SignalError
from geardiag.io.containers import check_tdms_segments, check_wav_chunks

__all__ = ["Signal", "FORMATS", "read_signal", "read_netcdf", "read_csv", "read_wav", "read_tdms",
           "netcdf_channels", "dataset_channel", "dataset_channels", "check_signal", "as_signal"]

FORMATS = {".nc": "netcdf", ".nc4": "netcdf", ".netcdf": "netcdf", ".csv": "csv", ".txt": "csv", ".wav": "wav",
           ".tdms": "tdms"}
UNIFORM_TOLERANCE = 1e-3
"""Largest deviation of one time step from the median step, as a fraction of it, still taken as uniform."""
_TIME_UNITS = {"s": 1.0, "ms": 1e-3, "us": 1e-6, "µs": 1e-6}
_SHOWN = 40
LARGEST_SAMPLE = 1e30
"""Largest magnitude of a sample taken as a measurement [the signal's unit].

No gearbox quantity in SI units comes near it: a multi-megawatt gearbox's mesh force and torque
are of order 1e7 N and 1e7 N m, a shock acceleration 1e5 m/s^2, a contact pressure 1e9 Pa, and
even raw int64 ADC counts stay below 9.2e18. A larger value is a file of the wrong scale or
corrupt bytes. Below it every later stage stays finite in float64 (largest 1.8e308): for N up to
1e12 samples the fourth-power sums of kurtosis and FM4 stay below 1e12 x 1e120 = 1e132, an FFT
bin below N x 1e30 = 1e42 and its power below 1e84; near 1e308 the squares overflow to inf, and
the spectrum and features come out NaN.
"""


@dataclass(frozen=True, slots=True, eq=False)
class Signal:
    """Equally spaced samples of one channel.

    ``samples`` [``unit``] (read-only, finite), ``sample_rate`` [Hz], ``start`` the time
    of the first sample [s]; ``name`` the channel, ``source`` the file it came from.
    """

    samples: np.ndarray
    sample_rate: float
    name: str
    unit: str = ""
    source: str = ""
    start: float = 0.0

    def __post_init__(self):
        if not (isinstance(self.sample_rate, (int, float, np.floating)) and math.isfinite(self.sample_rate)
                and self.sample_rate > 0):
            raise SignalError(f"{self.name}.sample_rate", self.sample_rate, "must be a finite number > 0 Hz")
        try:
            arr = np.array(self.samples, dtype=float)
        except (TypeError, ValueError):
            raise SignalError(f"{self.name}.samples", type(self.samples).__name__, "must be numbers") from None
        if arr.ndim != 1 or arr.size < 2:
            raise SignalError(f"{self.name}.samples", arr.shape, "must be one channel of at least 2 samples")
        bad = np.flatnonzero(~np.isfinite(arr))
        if bad.size:
            i = int(bad[0])
            raise SignalError(
                f"{self.name}[{i}]", float(arr[i]),
                f"samples must be finite; {bad.size} of {arr.size} are NaN or inf, the first at sample {i} "
                f"(t = {self.start + i / self.sample_rate:.6g} s) in {self.source or 'the input'}",
            )
        i = int(np.argmax(np.abs(arr)))
        if abs(arr[i]) > LARGEST_SAMPLE:
            beyond = int(np.count_nonzero(np.abs(arr) > LARGEST_SAMPLE))
            raise SignalError(
                f"{self.name}[{i}]", float(arr[i]),
                f"|samples| must be at most {LARGEST_SAMPLE:g}{f' {self.unit}' if self.unit else ''} (far beyond any "
                f"gearbox quantity in SI units); {beyond} of {arr.size} are larger, the largest at sample {i} "
                f"(t = {self.start + i / self.sample_rate:.6g} s) in {self.source or 'the input'}: a wrong scale or "
                "corrupt data",
            )
        arr.setflags(write=False)
        object.__setattr__(self, "samples", arr)
        object.__setattr__(self, "sample_rate", float(self.sample_rate))

    @property
    def duration(self) -> float:
        """Record length N / fs [s]."""
        return self.samples.size / self.sample_rate

    @property
    def time(self) -> np.ndarray:
        """Time of each sample [s]."""
        return self.start + np.arange(self.samples.size) / self.sample_rate


def as_signal(value, name: str = "signal") -> Signal:
    """``value`` if it is a :class:`Signal`; anything else (an array, a Dataset) is a one-line error saying how."""
    if isinstance(value, Signal):
        return value
    raise SignalError(name, type(value).__name__, "must be a Signal: read_signal(path, channel) reads one from a "
                      "file, dataset_channel(ds, channel) from an xarray Dataset, Signal(samples, sample_rate, name, "
                      "unit) wraps an array")


def _uniform_rate(time: np.ndarray, where: str) -> tuple[float, float]:
    """Sample rate [Hz] and start [s] of an equally spaced time axis, or a SignalError."""
    if time.size < 2:
        raise SignalError(where, time.size, "needs at least 2 time samples")
    bad = np.flatnonzero(~np.isfinite(time))
    if bad.size:
        raise SignalError(f"{where}[{bad[0]}]", float(time[bad[0]]), "times must be finite")
    step = np.diff(time)
    if np.any(step <= 0):
        i = int(np.flatnonzero(step <= 0)[0]) + 1
        raise SignalError(f"{where}[{i}]", float(time[i]), f"times must increase (previous {time[i - 1]!r})")
    typical = float(np.median(step))
    off = np.abs(step - typical) > UNIFORM_TOLERANCE * typical
    if np.any(off):
        i = int(np.argmax(off))
        raise SignalError(
            f"{where}[{i + 1}]", float(time[i + 1]),
            f"time is not equally spaced: step {step[i]:.6g} s after sample {i} against a typical (median) step of "
            f"{typical:.6g} s (more than {UNIFORM_TOLERANCE:.1%} off); resample to a uniform rate first",
        )
    return (time.size - 1) / (time[-1] - time[0]), float(time[0])


def _file(path) -> Path:
    p = Path(path)
    if not p.is_file():
        raise SignalError("path", str(p), "does not exist or is not a file")
    return p


def _listing(names) -> str:
    names = list(names)
    shown = ", ".join(names[:_SHOWN])
    return shown + (f", ... ({len(names)} in all)" if len(names) > _SHOWN else "")


def read_signal(path, channel: str | None = None, *, sample_rate: float | None = None, **options) -> Signal:
    """Read one channel of ``path``, the format chosen by its suffix (:data:`FORMATS`).

    Parameters
    ----------
    path : str or Path
        A NetCDF, CSV, WAV or TDMS file.
    channel : str, optional
        The channel (module docstring: ``contact_force:sun-planet_1`` of a NetCDF, a CSV
        column); may be omitted when the file holds one.
    sample_rate : float, optional
        Sample rate [Hz] where the file has no time base (CSV without a time column, TDMS
        without ``wf_increment``).
    **options
        Passed to the format's reader.

    Returns
    -------
    Signal
        The samples [the channel's unit], sample rate [Hz], start [s], name and unit.
    """
    p = Path(path)
    kind = FORMATS.get(p.suffix.lower())
    if kind is None:
        raise SignalError("path", str(p), f"has an unknown suffix; readable: {', '.join(FORMATS)}")
    if kind == "netcdf":
        if sample_rate is not None:
            raise SignalError("sample_rate", sample_rate, "a NetCDF result has its own time coordinate; omit it")
        return read_netcdf(p, channel, **options)
    if kind == "csv":
        return read_csv(p, channel, sample_rate=sample_rate, **options)
    if kind == "wav":
        if sample_rate is not None:
            raise SignalError("sample_rate", sample_rate, "a WAV file has its own sample rate; omit it")
        return read_wav(p, channel, **options)
    return read_tdms(p, channel, sample_rate=sample_rate, **options)


def _time_dim(ds, var) -> str | None:
    """The time dimension of ``var``: ``time``, or one whose coordinate is CF time (``axis = "T"``,
    ``standard_name = "time"``), such as the sensors' ``sensor_time``."""
    for dim in var.dims:
        coord = ds.coords.get(dim)
        if dim == "time" or (coord is not None and (coord.attrs.get("axis") == "T"
                                                    or coord.attrs.get("standard_name") == "time")):
            return dim
    return None


def _netcdf_channel_names(ds) -> list[str]:
    names = []
    for var_name, var in ds.data_vars.items():
        time_dim = _time_dim(ds, var)
        if time_dim is None:
            continue
        others = [d for d in var.dims if d != time_dim]
        labels = [[str(v) for v in ds[d].values] if d in ds.coords else [str(i) for i in range(ds.sizes[d])]
                  for d in others]
        combos = [[]]
        for options in labels:
            combos = [c + [o] for c in combos for o in options]
        names += [":".join([str(var_name), *c]) for c in combos]
    return names


def _open_netcdf(p: Path):
    """The dataset of ``p`` (NetCDF-4/HDF5, read with h5netcdf), or a clear error."""
    import xarray as xr

    from geardiag.io.store import ENGINE

    try:
        return xr.open_dataset(p, engine=ENGINE)
    except Exception as exc:  # h5py and xarray raise many kinds (OSError, ValueError, ...) for a bad file
        raise SignalError("path", str(p), f"cannot be read as NetCDF ({type(exc).__name__}: {exc})") from None


def netcdf_channels(path) -> tuple[str, ...]:
    """Every channel name :func:`read_netcdf` accepts for ``path``."""
    with _open_netcdf(_file(path)) as ds:
        return tuple(_netcdf_channel_names(ds))


def read_netcdf(path, channel: str | None = None) -> Signal:
    """One channel of a NetCDF dataset with a ``time`` coordinate [s] (channel syntax: module docstring)."""
    p = _file(path)
    with _open_netcdf(p) as ds:
        return dataset_channel(ds, channel, str(p))


def dataset_channel(ds, channel: str | None = None, source: str = "the dataset") -> Signal:
    """One channel of an xarray dataset in memory, as :func:`read_netcdf` reads it from a file.

    Parameters
    ----------
    ds : xarray.Dataset
        A result of :func:`geardiag.pipeline.simulate` or any dataset with a time
        coordinate [s] (or its ``units``: s, ms, us).
    channel : str, optional
        ``VARIABLE:LABEL`` (``contact_force:sun-planet_1``, ``velocity:sun``,
        ``acceleration:housing``), one label per dimension besides time; may be omitted when
        the dataset holds one channel.
    source : str
        Named in error messages.

    Returns
    -------
    Signal
        The samples in the variable's ``units``, the sample rate [Hz] from the time
        coordinate, the channel as its name.
    """
    name = Path(source).name
    available = _netcdf_channel_names(ds)
    if not available:
        raise SignalError("path", source, "has no variable over a 'time' coordinate to read")
    if channel is None:
        if len(available) != 1:
            raise SignalError("channel", None, f"must name one of the channels of {name}: {_listing(available)}")
        channel = available[0]
    parts = str(channel).split(":")
    var_name, labels = parts[0], parts[1:]
    if var_name not in ds.data_vars or _time_dim(ds, ds[var_name]) is None:
        raise SignalError("channel", channel, f"is not in {name}; available: {_listing(available)}")
    var = ds[var_name]
    time_dim = _time_dim(ds, var)
    if time_dim not in ds.coords:
        raise SignalError("path", source, f"{var_name} is over {time_dim!r}, which has no coordinate (times in s)")
    others = [d for d in var.dims if d != time_dim]
    if len(labels) != len(others):
        raise SignalError("channel", channel,
                          f"{var_name} has dimensions {var.dims}: give one label per dimension besides time, "
                          f"e.g. {next(n for n in available if n.split(':')[0] == var_name)!r}")
    index = {}
    for dim, label in zip(others, labels):
        values = [str(v) for v in ds[dim].values] if dim in ds.coords else [str(i) for i in range(ds.sizes[dim])]
        if label not in values:
            raise SignalError("channel", channel,
                              f"{label!r} is not a {dim} of {var_name}; {dim} is one of {_listing(values)}")
        index[dim] = values.index(label)
    data = var.isel(index).transpose(time_dim).values
    time = ds[time_dim].values
    if np.issubdtype(time.dtype, np.timedelta64):
        time = time / np.timedelta64(1, "s")
    elif np.issubdtype(time.dtype, np.datetime64):
        time = (time - time[0]) / np.timedelta64(1, "s")
    time = np.asarray(time, dtype=float)
    unit = str(var.attrs.get("units", var.attrs.get("unit", "")))
    time_unit = str(ds[time_dim].attrs.get("units", "s"))
    if time_unit not in _TIME_UNITS and time_unit not in ("second", "seconds"):
        raise SignalError(f"{time_dim}.units", time_unit, f"must be one of {', '.join(_TIME_UNITS)} (seconds)")
    time = time * _TIME_UNITS.get(time_unit, 1.0)
    rate, start = _uniform_rate(time, f"{name}:{time_dim}")
    return Signal(data, rate, str(channel), unit, source, start)


def dataset_channels(ds) -> tuple[str, ...]:
    """Every channel name :func:`dataset_channel` accepts for ``ds``."""
    return tuple(_netcdf_channel_names(ds))


_UNIT = re.compile(r"^\s*(.*?)\s*\[\s*([^\]]*)\s*\]\s*$")


def _name_and_unit(header: str) -> tuple[str, str]:
    m = _UNIT.match(header)
    return (m.group(1), m.group(2)) if m else (header.strip(), "")


TIME_COLUMNS = ("time", "t", "time_s")
"""Names (any case) of the column a CSV reader takes as time; ``time_s`` is in seconds, the others in the
unit in brackets (default s)."""

_SNIFF_BYTES = 65536
"""Bytes of a CSV file looked at for NUL bytes (binary data) before it is parsed."""
MAX_CSV_TABLE_BYTES = 4 * 2**30
"""Largest table of numbers a CSV file may hold [bytes, 8 per cell]: 4 GiB, the limit a simulation's result has
(:data:`geardiag.limits.MAX_RESULT_BYTES`); about 7 GB of text at 12 characters a number. Estimated from the
file's size and its first rows before the body is read."""


def _csv_header(p: Path, delimiter: str) -> tuple[list[str], int, float]:
    """The header row's cells, the number of lines up to and including it, and the body's bytes per line (from
    the lines after it, up to _SNIFF_BYTES)."""
    with p.open(newline="", encoding="utf-8-sig") as fh:  # utf-8-sig: a spreadsheet's byte-order mark is not text
        for count, line in enumerate(fh, start=1):
            if line.strip() and not line.lstrip().startswith("#"):
                header = next(csv.reader([line], delimiter=delimiter))
                break
        else:
            raise SignalError("path", str(p), "needs a header row and at least 2 rows of samples")
        sample = fh.read(_SNIFF_BYTES)
    lines = max(1, sample.count("\n"))
    return header, count, max(1, len(sample.encode("utf-8"))) / lines


def _csv_body(p: Path, header: list[str], skip: int, delimiter: str) -> np.ndarray:
    """The numbers under the header: numpy's C reader; on a cell it cannot read (an empty one, a quoted number,
    a row of another width), a row-by-row reader that takes an empty cell as NaN and names the row and column at
    fault. Either holds about one table of floats, not the text's rows as Python strings."""
    try:
        with p.open(encoding="utf-8-sig") as fh, warnings.catch_warnings():
            warnings.simplefilter("ignore")  # "input contained no data": said below, as the rows are counted
            table = np.loadtxt(fh, delimiter=delimiter, comments="#", skiprows=skip, ndmin=2, dtype=float)
        if table.shape[0] and table.shape[1] == len(header):
            return table
    except ValueError:
        pass
    values = array("d")
    with p.open(newline="", encoding="utf-8-sig") as fh:
        for number, row in enumerate(csv.reader(fh, delimiter=delimiter), start=1):
            if number <= skip or not row or row[0].lstrip().startswith("#"):
                continue
            if len(row) != len(header):
                raise SignalError(f"{p.name} row {number}", len(row), f"has a different number of cells than the "
                                  f"header ({len(header)})")
            for j, cell in enumerate(row):
                try:
                    values.append(float(cell) if cell.strip() else math.nan)
                except ValueError:
                    raise SignalError(f"{p.name} row {number}, column {header[j].strip()!r}", cell,
                                      "must be a number") from None
    return np.frombuffer(values, dtype=float).reshape(-1, len(header))


def read_csv(path, channel: str | None = None, *, sample_rate: float | None = None, time_column: str | None = None,
             delimiter: str = ",") -> Signal:
    """One column of a CSV file (channel syntax and time base: module docstring).

    ``time_column`` names the time column when it is not one of :data:`TIME_COLUMNS`.
    With both a time column and ``sample_rate``, they must agree.
    """
    p = _file(path)
    with p.open("rb") as fh:
        if b"\0" in fh.read(_SNIFF_BYTES):
            raise SignalError("path", str(p), "cannot be read as CSV: it holds NUL bytes (a binary file, not text)")
    try:
        header, skip, per_line = _csv_header(p, delimiter)
        cells = p.stat().st_size / per_line * len(header)
        if 8 * cells > MAX_CSV_TABLE_BYTES:
            raise SignalError("path", str(p), f"holds about {cells:.3g} numbers ({8 * cells / 2**30:.3g} GiB as "
                              f"floats), above the {MAX_CSV_TABLE_BYTES / 2**30:g} GiB a CSV record may hold "
                              "(geardiag.io.signals.MAX_CSV_TABLE_BYTES); cut it or store it as NetCDF or TDMS")
        table = _csv_body(p, header, skip, delimiter)
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise SignalError("path", str(p), f"cannot be read as CSV ({type(exc).__name__}: {exc})") from None
    if table.shape[0] < 2:
        raise SignalError("path", str(p), "needs a header row and at least 2 rows of samples")
    header = [h.strip() for h in header]
    names = [_name_and_unit(h) for h in header]
    width = len(header)
    short = [n for n, _ in names]
    if time_column is None:
        time_at = next((j for j, n in enumerate(short) if n.lower() in TIME_COLUMNS), None)
    else:
        if time_column not in header and time_column not in short:
            raise SignalError("time_column", time_column, f"is not a column of {p.name}; columns: {_listing(header)}")
        time_at = header.index(time_column) if time_column in header else short.index(time_column)
    data_columns = [j for j in range(width) if j != time_at]
    if channel is None:
        if len(data_columns) != 1:
            raise SignalError("channel", None,
                              f"must name one of the columns of {p.name}: {_listing(header[j] for j in data_columns)}")
        col = data_columns[0]
    elif channel in header and header.index(channel) in data_columns:
        col = header.index(channel)
    elif channel in short and short.index(channel) in data_columns:
        col = short.index(channel)
    else:
        raise SignalError("channel", channel,
                          f"is not a column of {p.name}; columns: {_listing(header[j] for j in data_columns)}")
    if time_at is None:
        if sample_rate is None:
            accepted = ", ".join(repr(n) for n in TIME_COLUMNS[:-1]) + f" or {TIME_COLUMNS[-1]!r}"
            raise SignalError("sample_rate", None, f"{p.name} has no time column (named {accepted}, any case); "
                              "give the sample rate in Hz or name the time column")
        rate, start = float(sample_rate), 0.0
    else:
        t_unit = names[time_at][1] or "s"
        if short[time_at].lower() == "time_s" and t_unit != "s":
            raise SignalError(f"{header[time_at]}.unit", t_unit, "contradicts the column name, which says seconds: "
                              f"give [s] or rename the column (time [{t_unit}])")
        if t_unit not in _TIME_UNITS:
            raise SignalError(f"{header[time_at]}.unit", t_unit, f"must be one of {', '.join(_TIME_UNITS)}")
        rate, start = _uniform_rate(table[:, time_at] * _TIME_UNITS[t_unit], f"{p.name}:{header[time_at]}")
        if sample_rate is not None and abs(rate - sample_rate) > 1e-6 * rate:
            raise SignalError("sample_rate", sample_rate, f"disagrees with the time column of {p.name}, which "
                              f"gives {rate:.9g} Hz; omit one of them")
    return Signal(table[:, col], rate, names[col][0], names[col][1], str(p), start)


def read_wav(path, channel: str | None = None, *, full_scale: float = 1.0, unit: str = "") -> Signal:
    """One channel of a WAV file; integer samples scaled so full scale reads ``full_scale`` [unit]."""
    import scipy.io.wavfile

    p = _file(path)
    check_wav_chunks(p)
    try:
        rate, data = scipy.io.wavfile.read(p)
    except (ValueError, OSError, EOFError, struct.error) as exc:  # struct.error: a chunk shorter than its kind
        raise SignalError("path", str(p), f"cannot be read as WAV ({type(exc).__name__}: {exc})") from None
    if data.dtype == np.uint8:
        values = (data.astype(float) - 128.0) / 128.0
    elif np.issubdtype(data.dtype, np.integer):
        values = data.astype(float) / float(-np.iinfo(data.dtype).min)
    else:
        values = data.astype(float)
    values = values * full_scale
    count = 1 if values.ndim == 1 else values.shape[1]
    names = [str(i) for i in range(count)]
    if channel is None:
        if count != 1:
            raise SignalError("channel", None, f"{p.name} has {count} channels: give one of {', '.join(names)}")
        channel = "0"
    if str(channel) not in names:
        raise SignalError("channel", channel, f"{p.name} has channels {', '.join(names)}")
    samples = values if values.ndim == 1 else values[:, int(channel)]
    return Signal(samples, float(rate), f"{p.stem}:{channel}", unit, str(p))


def read_tdms(path, channel: str | None = None, *, sample_rate: float | None = None) -> Signal:
    """One channel ``"group/channel"`` of numbers in a TDMS file (npTDMS); a file cut short is refused."""
    from nptdms import TdmsFile

    p = _file(path)
    check_tdms_segments(p)
    try:
        tdms = TdmsFile.read(p)
    except Exception as exc:  # npTDMS raises ValueError, KeyError, struct.error, ... on a bad file
        raise SignalError("path", str(p), f"cannot be read as TDMS ({type(exc).__name__}: {exc})") from None
    channels = {f"{g.name}/{c.name}": c for g in tdms.groups() for c in g.channels()}
    if not channels:
        raise SignalError("path", str(p), "holds no channels: not a TDMS file with data")
    if channel is None:
        if len(channels) != 1:
            raise SignalError("channel", None, f"must name one of the channels of {p.name}: {_listing(channels)}")
        channel = next(iter(channels))
    if channel not in channels:
        raise SignalError("channel", channel, f"is not in {p.name}; available: {_listing(channels)}")
    ch = channels[channel]
    increment = ch.properties.get("wf_increment")
    if increment is not None:
        try:
            increment = float(increment)
        except (TypeError, ValueError):
            increment = math.nan
        if not (math.isfinite(increment) and increment > 0) and sample_rate is None:
            raise SignalError(f"{channel}.wf_increment", ch.properties.get("wf_increment"),
                              f"must be a positive number of seconds per sample (in {p.name}); fix the file or omit "
                              "the property and give the sample rate in Hz")
    if sample_rate is None:
        if increment is None:
            raise SignalError("sample_rate", None, f"{channel} of {p.name} has no wf_increment property; give the "
                              "sample rate in Hz")
        sample_rate = 1.0 / increment
    elif increment is not None and math.isfinite(increment) and increment > 0 and abs(sample_rate * increment - 1) > 1e-6:
        raise SignalError("sample_rate", sample_rate, f"disagrees with wf_increment of {channel} "
                          f"({1 / float(increment):.9g} Hz); omit it")
    data = np.asarray(ch[:])
    if data.dtype.kind not in "biuf":  # strings, timestamps and complex numbers are no samples
        such = f" (values such as {str(data[0])!r:.40})" if data.size else ""
        raise SignalError(f"{channel}.data_type", getattr(ch.data_type, "__name__", str(data.dtype)),
                          f"is not numeric{such}: a signal channel of {p.name} must hold integers or floating-point "
                          "numbers")
    start = float(ch.properties.get("wf_start_offset", 0.0))
    return Signal(data.astype(float), sample_rate, channel, str(ch.properties.get("unit_string", "")), str(p), start)


def check_signal(
    signal: Signal,
    *,
    resolution_hz: float | None = None,
    highest_hz: float | None = None,
    window: str = "hann",
) -> Signal:
    """``signal`` if it can resolve ``resolution_hz`` and represent ``highest_hz``; else a SignalError.

    Too short: a resolution of r Hz needs T = B_6dB / r seconds with ``window``
    (:func:`geardiag.analysis.spectra.record_length`); the error says how long. Too
    slow: sampling must exceed twice the highest frequency needed (Nyquist).
    """
    if resolution_hz is not None:
        needed = record_length(resolution_hz, window)
        if signal.duration < needed * (1 - 1e-9):
            samples = math.ceil(needed * signal.sample_rate)
            raise SignalError(
                f"{signal.name}.duration", round(signal.duration, 9),
                f"is too short: a resolution of {resolution_hz:g} Hz with a {window} window needs at least "
                f"{needed:.6g} s ({samples} samples at {signal.sample_rate:g} Hz)",
            )
    if highest_hz is not None:
        if not (isinstance(highest_hz, (int, float)) and math.isfinite(highest_hz) and highest_hz > 0):
            raise SignalError("highest_hz", highest_hz, "must be a finite frequency > 0 Hz")
        if signal.sample_rate <= 2 * highest_hz:
            raise SignalError(
                f"{signal.name}.sample_rate", signal.sample_rate,
                f"must be above twice the highest frequency needed, 2 x {highest_hz:g} = {2 * highest_hz:g} Hz",
            )
    return signal
