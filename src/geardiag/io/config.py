"""Read and write cases as TOML.

A config file is a :class:`geardiag.params.Case` written out table by table: the
table and key names are the dataclass fields' ``metadata["toml"]`` names (units in the
key where they are not SI, ``module_mm``), converted to SI once here. A top-level
``[material]`` table is the default material of every gear that does not name its own.
Lists of stages, shafts, bearings and faults are arrays of tables::

    [[drivetrain.planetary]]          # stage 1: carrier in, sun out, ring fixed
    n_planets = 3
    [drivetrain.planetary.sun]        # the sun of the stage above
    teeth = 22
    ...
    [[drivetrain.parallel]]           # the next stage: wheel in, pinion out
    ...
    [[faults]]
    gear = "sun"                      # a gear name: sun, planet_2, ring, gear3, sun1, ...
    kind = "crack"                    # crack | spall | missing
    severity = 0.3
    tooth = 0
    [[sensors]]
    kind = "tachometer"               # the table's class, where a list holds several (sensors)
    shaft = "generator"

Older files are read as they are: a single ``[drivetrain.planetary]`` table is a list of
one stage, and a ``[crack]`` table (level, angle_deg, tooth) is a crack in the sun of the
first planetary stage. :func:`dumps_case` always writes the current form.

Errors name the full key path (``drivetrain.planetary[0].sun.teeth``), the value and what
would be valid; an unknown key is an error, never silently ignored.
"""

from __future__ import annotations

import dataclasses
import math
import os
import stat
import tomllib
import types
import typing
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any, Literal

import tomli_w

from geardiag.errors import ParameterError
from geardiag.params import Accelerometer, Case, Fault, Gear, Material, Wind
from geardiag.params.operating import SCALED_FIELDS

__all__ = ["BUILTIN", "builtin_names", "builtin_text", "load_case", "read_case", "read_toml", "resolve_frf_paths",
           "case_from_dict", "case_to_dict", "dumps_case", "write_case", "MAX_CONFIG_BYTES"]

BUILTIN = ("kumar-roy-2022", "kumar-roy-2022-assemblable", "nrel-grc-750kw", "two-stage-planetary", "spur-rig")
DEFAULT = "kumar-roy-2022"


def builtin_names() -> tuple[str, ...]:
    """Names of the configurations shipped with geardiag."""
    return BUILTIN


def builtin_text(name: str) -> str:
    """The annotated TOML text of a built-in configuration."""
    if name not in BUILTIN:
        raise ParameterError("config", name, f"unknown built-in configuration; choose one of {', '.join(BUILTIN)} "
                                             "or give the path of a TOML file")
    return resources.files("geardiag").joinpath(f"configs/{name}.toml").read_text(encoding="utf-8")


def load_case(name_or_path: str | Path = DEFAULT) -> Case:
    """A case from a built-in name or a TOML file path.

    Parameters
    ----------
    name_or_path : str or Path
        A built-in configuration (:data:`BUILTIN`: ``"kumar-roy-2022"``, the paper's
        drivetrain, is the default) or the path of a TOML file (:func:`read_case`). Config
        files state their units in the key names (``face_width_mm``, ``rotor_speed_hz``);
        the case holds SI units.

    Returns
    -------
    Case
        Checked at construction; a bad value raises a ParameterError naming its config key.
    """
    text = str(name_or_path)
    if text in BUILTIN:
        return _builtin_case(text)
    path = Path(name_or_path)
    if not path.exists():
        raise ParameterError("config", text, f"is neither a built-in ({', '.join(BUILTIN)}) nor an existing file")
    return read_case(path)


@cache
def _builtin_case(name: str) -> Case:
    return case_from_dict(tomllib.loads(builtin_text(name)))


MAX_CONFIG_BYTES = 1_000_000
"""Largest config or sweep file read (1 MB): the built-in configurations are a few kB; anything
larger is not a hand-written description (a device such as /dev/zero, a data file given by mistake)."""


def read_toml(path: str | Path, what: str = "config") -> dict[str, Any]:
    """The table of the TOML file ``path``: a regular file of at most MAX_CONFIG_BYTES, UTF-8, valid TOML.

    Anything else is one :class:`ParameterError` with field ``what`` (``config``, ``sweep``)
    naming the path; nothing more than MAX_CONFIG_BYTES + 1 bytes is ever read.
    """
    path = Path(path)
    try:
        info = os.stat(path)
    except FileNotFoundError:
        raise ParameterError(what, str(path), "file does not exist") from None
    except OSError as exc:
        raise ParameterError(what, str(path), f"cannot be read ({exc.strerror})") from None
    if not stat.S_ISREG(info.st_mode):
        kind = "a directory" if stat.S_ISDIR(info.st_mode) else "not a regular file (a device, pipe or socket)"
        raise ParameterError(what, str(path), f"is {kind}; give the path of a TOML file")
    try:
        with open(path, "rb") as fh:
            raw = fh.read(MAX_CONFIG_BYTES + 1)
    except OSError as exc:
        raise ParameterError(what, str(path), f"cannot be read ({exc.strerror})") from None
    if len(raw) > MAX_CONFIG_BYTES:
        raise ParameterError(what, str(path), f"is larger than {MAX_CONFIG_BYTES:,} bytes (geardiag.io.config."
                                              "MAX_CONFIG_BYTES): not a TOML description")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ParameterError(what, str(path), f"is not UTF-8 text (byte {exc.start}): give a TOML file") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(what, str(path), f"is not valid TOML: {exc}") from None


def read_case(path: str | Path) -> Case:
    """Read a case from the TOML file ``path`` (relative FRF file paths: relative to the file's folder).

    The speed profile it names is read by its users (:func:`geardiag.io.profile.check_speed_profile`,
    called by the command line's config loading and by a sweep), not here: this layer reads TOML.

    Returns
    -------
    Case
        The case in SI units; a bad value raises a ParameterError naming its config key.
    """
    path = Path(path)
    return resolve_frf_paths(case_from_dict(read_toml(path, "config")), path.parent)


def resolve_frf_paths(case: Case, base: str | Path) -> Case:
    """``case`` with every relative ``frf_file`` of its accelerometers made relative to the folder ``base``."""
    def resolved(sensor):
        if isinstance(sensor, Accelerometer) and sensor.frf_file and not Path(sensor.frf_file).is_absolute():
            return dataclasses.replace(sensor, frf_file=str(Path(base) / sensor.frf_file))
        return sensor

    sensors = tuple(resolved(s) for s in case.sensors)
    return case if sensors == case.sensors else dataclasses.replace(case, sensors=sensors)


def write_case(case: Case, path: str | Path) -> None:
    """Write ``case`` as TOML to ``path`` (config units: mm, deg, Hz in the key names).

    :func:`read_case` gives it back unchanged.
    """
    Path(path).write_text(dumps_case(case), encoding="utf-8")


def dumps_case(case: Case) -> str:
    """TOML text of a case."""
    return tomli_w.dumps(case_to_dict(case))


# -- TOML dict -> dataclasses ---------------------------------------------------------

def case_from_dict(data: dict[str, Any]) -> Case:
    """Build a :class:`Case` from the parsed TOML dictionary (current or older form, module docstring)."""
    data = dict(data)
    material = data.pop("material", None)
    crack = data.pop("crack", None)
    default_material = Material() if material is None else _build(Material, material, "material")
    case = _with_rotor_scaled(_build(Case, data, "", default_material), data.get("operating"))
    return case if crack is None else _with_legacy_crack(case, crack)


def _with_rotor_scaled(case: Case, operating: Any) -> Case:
    """``case`` whose ``[operating.wind]`` table's missing rotor sizes are scaled to its nominal point.

    The command line's ``--wind-speed`` on a config without the table does the same, so a
    wind's rotor has one default wherever it is given (:meth:`Wind.scaled_to`).
    """
    op = case.operating
    table = operating.get("wind") if isinstance(operating, dict) else None
    if op.wind is None or not isinstance(table, dict):
        return case
    keys = {f.name: f.metadata.get("toml", f.name) for f in dataclasses.fields(Wind)}
    given = {f.name: getattr(op.wind, f.name) for f in dataclasses.fields(Wind)
             if f.name not in SCALED_FIELDS or keys[f.name] in table}
    try:
        wind = Wind.scaled_to(op.rotor_speed, op.input_torque, **given)
        return dataclasses.replace(case, operating=dataclasses.replace(op, wind=wind))
    except ParameterError as exc:
        raise exc.within("operating.wind") from None


_LEGACY_CRACK = {"level": "severity", "angle_deg": "angle_deg", "tooth": "tooth"}  # [crack] key -> [[faults]] key


def _with_legacy_crack(case: Case, table: Any) -> Case:
    """``case`` with the older ``[crack]`` table's crack, in the sun of the first planetary stage, first."""
    if not isinstance(table, dict):
        raise ParameterError("crack", table, "must be a table with level, angle_deg and tooth")
    unknown = [k for k in table if k not in _LEGACY_CRACK]
    if unknown:
        raise ParameterError(f"crack.{unknown[0]}", table[unknown[0]],
                             f"unknown key; valid keys here are {', '.join(sorted(_LEGACY_CRACK))}")
    suns = [parts.output for parts in case.drivetrain.layout() if parts.planetary]
    if not suns:
        raise ParameterError("crack", table, "is a sun crack and this drivetrain has no planetary stage; give the "
                                             "fault as a [[faults]] table naming its gear")
    fields = {"gear": suns[0], "kind": "crack", **{_LEGACY_CRACK[k]: v for k, v in table.items()}}
    try:
        fault = _build(Fault, fields, "crack")
        return dataclasses.replace(case, faults=(fault, *case.faults))
    except ParameterError as exc:  # name the keys the file has
        where = exc.field.replace("crack.severity", "crack.level").replace("faults[0].", "crack.")
        raise ParameterError(where, exc.value, exc.expected) from None


def _build(cls, data: Any, path: str, default_material: Material | None = None):
    if not isinstance(data, dict):
        raise ParameterError(path or "(top level)", data, f"must be a table of {cls.__name__} keys")
    hints = _hints(cls)
    by_key = {f.metadata.get("toml", f.name): f for f in dataclasses.fields(cls)}
    unknown = [k for k in data if k not in by_key]
    if unknown:
        raise ParameterError(_join(path, unknown[0]), data[unknown[0]],
                             f"unknown key; valid keys here are {', '.join(sorted(by_key))}")
    kwargs = {}
    for key, f in by_key.items():
        where = _join(path, key)
        if key not in data:
            if cls is Gear and f.name == "material" and default_material is not None:
                kwargs[f.name] = default_material
            elif f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
                raise ParameterError(where, None, "is required")
            continue
        kwargs[f.name] = _convert(hints[f.name], data[key], where, f.metadata.get("scale", 1.0), default_material)
    try:
        return cls(**kwargs)
    except ParameterError as exc:
        raise exc.within(path) from None


def _convert(tp, value, where: str, scale: float, default_material):
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if len(args) > 1 and all(dataclasses.is_dataclass(a) for a in args):  # a table chosen by its "kind" key
            return _build(_tagged(args, value, where), value, where, default_material)
        return _convert(args[0], value, where, scale, default_material)
    if origin is tuple:
        item = typing.get_args(tp)[0]
        if isinstance(value, dict) and dataclasses.is_dataclass(item):
            # one table where an array of tables is expected: a list of one (the older
            # single-stage [drivetrain.planetary]); its errors keep the path as written
            return (_build(item, value, where, default_material),)
        if not isinstance(value, list):
            raise ParameterError(where, value, "must be a list")
        return tuple(_convert(item, v, f"{where}[{i}]", scale, default_material) for i, v in enumerate(value))
    if origin is Literal:
        choices = typing.get_args(tp)
        if value not in choices:
            raise ParameterError(where, value, f"must be one of {', '.join(map(repr, choices))}")
        return value
    if dataclasses.is_dataclass(tp):
        return _build(tp, value, where, default_material)
    if tp is bool:
        if not isinstance(value, bool):
            raise ParameterError(where, value, "must be true or false")
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ParameterError(where, value, "must be an integer")
        return value
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ParameterError(where, value, "must be a number")
        if not math.isfinite(value):
            raise ParameterError(where, value, "must be a finite number")
        return float(value) * scale
    if tp is str:
        if not isinstance(value, str):
            raise ParameterError(where, value, "must be a string")
        return value
    raise TypeError(f"no TOML conversion for {tp!r} at {where}")  # a programming error, not user input


def _tagged(classes, value, where: str):
    """The one of ``classes`` whose ``kind`` default is the table's ``kind`` value (sensors)."""
    kinds = {next(f.default for f in dataclasses.fields(c) if f.name == "kind"): c for c in classes}
    kind = value.get("kind") if isinstance(value, dict) else None
    if kind not in kinds:
        raise ParameterError(f"{where}.kind", kind, f"must be one of {', '.join(map(repr, kinds))}")
    return kinds[kind]


@cache
def _hints(cls) -> dict[str, Any]:
    return typing.get_type_hints(cls)


def _join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


# -- dataclasses -> TOML dict ---------------------------------------------------------

def case_to_dict(case: Case) -> dict[str, Any]:
    """The TOML dictionary of a case (edge units, defaults written out, None omitted)."""
    materials = {g.material for g in _gears(case)}
    shared = materials.pop() if len(materials) == 1 else None
    out = _dump(case, shared)
    if shared is not None:
        out = {"material": _dump(shared, None), **out}
    return out


def _gears(case: Case):
    return case.drivetrain.gears().values()


def _dump(obj, shared_material):
    out: dict[str, Any] = {}
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        if value is None or value == () or (isinstance(obj, Gear) and f.name == "material"
                                            and value == shared_material):
            continue
        out[f.metadata.get("toml", f.name)] = _edge(value, f.metadata.get("scale", 1.0), shared_material)
    return out


def _edge(value, scale, shared_material):
    if dataclasses.is_dataclass(value):
        return _dump(value, shared_material)
    if isinstance(value, tuple):
        return [_edge(v, scale, shared_material) for v in value]
    if isinstance(value, float):
        # 15 significant digits undo the unit conversion exactly for values read from TOML
        return float(f"{value / scale:.15g}")
    return value
