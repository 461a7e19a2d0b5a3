"""Simulation results as NetCDF files that say how they were made.

A result of :func:`geardiag.pipeline.simulate` is written with its attributes: units on
every variable and coordinate, ``geardiag_version``, and the whole case as TOML in
``case_toml`` (:func:`geardiag.io.config.dumps_case`), so :func:`case_of` gives back the
:class:`~geardiag.params.Case` that reproduces the file, and :func:`case_for` the case to
read a file with: the one given, else the one it stores, else the built-in reference, saying
which. A stored case that is there but invalid is an error, never replaced unasked. Files are
NetCDF-4 (HDF5), written and read with h5netcdf, the one engine geardiag uses; numeric variables are
compressed (deflate, level COMPRESSION_LEVEL, with the shuffle filter). A file holds the
dataset as it is, attributes included, so a round trip gives back an identical dataset.
"""

from __future__ import annotations

import os
import tomllib
from dataclasses import fields
from pathlib import Path

import dask
import xarray as xr

from geardiag.errors import ParameterError
from geardiag.frequencies import characteristic_frequencies
from geardiag.io.config import DEFAULT, case_from_dict, load_case
from geardiag.params import Case

__all__ = ["write", "read", "case_of", "stored_case", "case_for", "ENGINE", "COMPRESSION_LEVEL", "NETCDF_SUFFIXES"]

NETCDF_SUFFIXES = (".nc", ".nc4", ".netcdf")

ENGINE = "h5netcdf"
COMPRESSION_LEVEL = 4
"""Deflate level of numeric variables, with the shuffle filter.

Measured on a 10 s kumar-roy-2022 simulation (default outputs): 32.7 MB uncompressed, 23.9 MB
at level 4 (24.0 at level 1); the write takes 0.8 s instead of 0.2 s, against about 5 s to
simulate it.
"""


def write(ds: xr.Dataset, path: str | Path) -> Path:
    """Write ``ds`` to ``path`` (NetCDF-4), atomically: a crash leaves no partial file.

    Results of :func:`geardiag.pipeline.simulate` carry ``case_toml``; :func:`case_of`
    needs it, writing does not (sweeps write combined datasets with it per case). The write
    runs on Dask's synchronous scheduler: xarray looks up the global one, and a Dask client
    closed elsewhere in the process can leave "dask.distributed" there with no client behind
    it ("Requested dask.distributed scheduler but no Client active").
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    encoding = {name: {"zlib": True, "complevel": COMPRESSION_LEVEL, "shuffle": True}
                for name, v in ds.data_vars.items() if v.dtype.kind in "fiuc" and v.ndim > 0}
    try:
        with dask.config.set(scheduler="synchronous"):
            ds.to_netcdf(tmp, engine=ENGINE, encoding=encoding)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def read(path: str | Path) -> xr.Dataset:
    """Read a result file fully into memory (the file is closed on return)."""
    path = Path(path)
    if not path.exists():
        raise ParameterError("path", str(path), "no such file")
    with xr.open_dataset(path, engine=ENGINE) as ds:
        return ds.load()


def case_of(ds: xr.Dataset) -> Case:
    """The case a result was computed from (from its ``case_toml`` attribute)."""
    text = ds.attrs.get("case_toml")
    if text is None:
        raise ParameterError("dataset.attrs.case_toml", None, "is missing: not a geardiag result")
    try:
        return _parse_case(text)
    except ParameterError as exc:
        raise exc.within("dataset.attrs") from None


def _parse_case(text: str) -> Case:
    """The case of a ``case_toml`` text; ParameterError with the field under ``case_toml`` when it is none."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        first = text.strip().splitlines()[0] if text.strip() else text
        raise ParameterError("case_toml", first[:40], f"is not TOML ({exc})") from None
    try:
        return case_from_dict(data)
    except ParameterError as exc:
        raise exc.within("case_toml") from None


def stored_case(path: str | Path) -> Case | None:
    """The case a geardiag NetCDF file stores in its ``case_toml`` attribute; None where it stores none.

    None for a file that is no NetCDF (by its suffix), that cannot be opened as one (reading
    its signal says why) or that has no ``case_toml`` attribute. Only the attributes are read.
    A ``case_toml`` that is there but is no valid case (not TOML, a value out of range)
    raises ParameterError naming the file, the attribute and the config error: a file that
    says which machine it is, wrongly, is never read as another one unasked.
    """
    path = Path(path)
    if path.suffix.lower() not in NETCDF_SUFFIXES:
        return None
    try:
        with xr.open_dataset(path, engine=ENGINE) as ds:  # lazily: the attributes, not the data
            text = ds.attrs.get("case_toml")
    except (OSError, ValueError):
        return None
    if text is None:
        return None
    try:
        return _parse_case(str(text))
    except ParameterError as exc:
        raise ParameterError(f"{path}: attribute {exc.field}", exc.value, f"{exc.expected}; the stored case is "
                             "invalid: give the case to read the file with (case)") from None


def _kinematics(drivetrain) -> tuple:
    """Each shaft's and mesh's frequency per rotor Hz, rounded to 9 digits: what the combs of a record follow."""
    lines = characteristic_frequencies(drivetrain, 1.0)
    return tuple((k, round(v, 9)) for table in (lines.shaft_hz, lines.mesh_hz) for k, v in sorted(table.items()))


def case_for(path: str | Path, case: Case | None = None, reference: str | Path | None = None
             ) -> tuple[Case, str, bool]:
    """The case to read the file ``path`` with, where it came from, and whether it is the file's own.

    ``case`` as given ("given"); else the case the file stores (:func:`stored_case`, "the case
    stored in NAME"; an invalid one raises); else the built-in reference
    :data:`geardiag.io.config.DEFAULT`, its source saying that the file stores none.

    ``reference``: a healthy record of the same machine (a baseline). Where only it stores a
    case, that case is read; where both files store one, their drivetrains must be the same
    (their faults and operation may differ), else a ParameterError names both, whatever
    ``case`` says. A given ``case`` replaces a stored case that is invalid; one whose
    kinematics (each shaft's and mesh's frequency per rotor Hz, so the teeth and the stages)
    differ from a stored case's is another machine, and a ParameterError ("case") says so:
    read that way, a record of the reference drivetrain was once compared under spur-rig's
    combs without a word.
    """
    files = [Path(path)] + ([Path(reference)] if reference is not None else [])
    own = []
    for file in files:
        try:
            own.append(stored_case(file))
        except ParameterError:
            if case is None:
                raise
            own.append(None)
    mine, theirs = (own[0].drivetrain, own[1].drivetrain) if len(own) == 2 and None not in own else (None, None)
    # what the machine is, not what it is called: a name or a description may differ between two configs of it
    differ = [f.name for f in fields(mine) if f.name not in ("name", "description")
              and getattr(mine, f.name) != getattr(theirs, f.name)] if mine is not None else []
    if differ:
        raise ParameterError(f"{files[1]}: drivetrain", theirs.name, f"is not the drivetrain of the record "
                             f"{files[0].name} ({mine.name!r}; they differ in {', '.join(differ)}): a baseline must "
                             "be a record of the same machine")
    if case is not None:
        for file, stored in zip(files, own):
            if stored is not None and _kinematics(stored.drivetrain) != _kinematics(case.drivetrain):
                raise ParameterError("case", case.drivetrain.name, f"is not the machine of {file.name}, whose stored "
                                     f"case is {stored.drivetrain.name!r} (their shaft and mesh frequencies per rotor "
                                     "Hz differ): leave it out to read the record with its own case, or give that "
                                     "machine's")
        return case, "given", False
    for i, stored in enumerate(own):
        if stored is not None:
            return stored, f"the case stored in {files[i].name}" + (" (the reference)" if i else ""), i == 0
    return load_case(DEFAULT), f"{DEFAULT} (the built-in reference: {files[0].name} stores no case)", False
