"""Field metadata and checks shared by the parameter classes of :mod:`geardiag.params`.

Each field's ``metadata["toml"]`` names its key in a config file (with the unit in the
key), ``metadata["scale"]`` converts that value to SI once (:mod:`geardiag.io.config`).
The checks raise :class:`~geardiag.errors.ParameterError` naming the config key, the
value in the key's unit and what would be valid. The names keep their leading
underscore: they belong to the ``params`` package, not to its public API.
"""

from __future__ import annotations

import math
from dataclasses import fields, is_dataclass

from geardiag.errors import ParameterError

__all__: list[str] = []

MM = 1e-3
DEG = math.pi / 180.0


def _key(name: str, toml: str | None = None, scale: float = 1.0, unit: str = "", doc: str = "") -> dict:
    return {"toml": toml or name, "scale": scale, "unit": unit, "doc": doc}


class _Summary:
    """A value shown in an error line by a short description (``[4 PlanetaryStage tables]``), not its repr."""

    __slots__ = ("text",)

    def __init__(self, text: str):
        self.text = text

    def __repr__(self) -> str:
        return self.text


def _summary(value: object) -> object:
    """``value`` for an error line: a table (dataclass) or a list of them as its kind and count, else as it is.

    A table's repr is every field of every gear in it (4 kB for four planetary stages); the
    config file holds the detail.
    """
    if is_dataclass(value) and not isinstance(value, type):
        return _Summary(f"[{type(value).__name__} table]")
    if isinstance(value, (tuple, list)) and any(is_dataclass(v) for v in value):
        kinds = sorted({type(v).__name__ for v in value})
        return _Summary(f"[{len(value)} {'/'.join(kinds)} table{'s' if len(value) != 1 else ''}]")
    return value


def _shown(obj: object, name: str) -> object:
    """Value of ``obj.name`` in the unit of its config key, for error messages (tables summarised)."""
    for f in fields(obj):  # type: ignore[arg-type]
        if f.name == name:
            value = getattr(obj, name)
            scale = f.metadata.get("scale", 1.0)
            if isinstance(value, float) and scale != 1.0:
                return value / scale
            return _summary(value)
    return _summary(getattr(obj, name))


def _check(obj: object, name: str, ok: bool, expected: str) -> None:
    if not ok:
        key = next(f.metadata.get("toml", name) for f in fields(obj) if f.name == name)  # type: ignore[arg-type]
        raise ParameterError(key, _shown(obj, name), expected)


def _finite(x: object) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _positive(obj: object, *names: str, unit: str = "") -> None:
    for name in names:
        value = getattr(obj, name)
        _check(obj, name, _finite(value) and value > 0, f"must be a finite number > 0{unit}")


def _non_negative(obj: object, *names: str) -> None:
    for name in names:
        value = getattr(obj, name)
        _check(obj, name, _finite(value) and value >= 0, "must be a finite number >= 0")


def _optional_positive(obj: object, *names: str) -> None:
    for name in names:
        value = getattr(obj, name)
        _check(obj, name, value is None or (_finite(value) and value > 0), "must be omitted or a finite number > 0")


