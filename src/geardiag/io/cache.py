"""The case cache of a sweep folder (``OUT/cases``): checked reuse, stale temporary files, per-case locks.

:func:`geardiag.sweep.run_cases` writes each case's result to ``KEY.nc`` (atomically:
:func:`geardiag.io.store.write` writes ``.KEY.nc.PID.tmp`` and renames it). Here: whether a
file on disk may be reused (:func:`unusable`), moving a bad one aside (:func:`move_aside`),
removing the temporaries of a killed run (:func:`remove_stale_temporaries`) and the lock
file (``KEY.lock``, holding ``pid@host``) that lets two runs into one folder share the work
(:func:`lock`); and the digest of the code a cached result came from (:func:`code_digest`), part
of every case's key.
"""

from __future__ import annotations

import ast
import functools
import hashlib
import os
import socket
import warnings
from pathlib import Path

import xarray as xr

from geardiag.io import store

__all__ = ["CacheWarning", "LOCK_POLL_S", "unusable", "move_aside", "remove_stale_temporaries", "lock", "code_digest"]


class CacheWarning(UserWarning):
    """A cached case file was not this case's valid result: moved aside and computed again."""


LOCK_POLL_S = 0.2
"""Seconds between looks at a case another run is computing."""


def unusable(path: Path, key: str, task: str, version: str) -> str | None:
    """Why the cached file ``path`` is not the result of case ``key`` of ``task`` at ``version`` (None: it is).

    The file must open and load (a truncated or empty file does not), and its attributes
    ``case_key``, ``task`` and ``geardiag_version`` must be the case's (a file copied over
    another case's name, or left by another version, is not).
    """
    try:
        with xr.open_dataset(path, engine=store.ENGINE) as ds:
            ds.load()
            attrs = dict(ds.attrs)
    except Exception as exc:  # noqa: BLE001 (any failure to read means: not reusable)
        return f"does not read ({type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else 'no detail'})"
    for name, wanted in (("case_key", key), ("task", task), ("geardiag_version", version)):
        if attrs.get(name) != wanted:
            return f"its {name} is {attrs.get(name)!r}, not {wanted!r}"
    return None


def move_aside(path: Path, reason: str) -> Path:
    """Move a rejected cache file to ``rejected/`` next to it (never overwriting one) and say so in one line."""
    rejected = path.parent / "rejected"
    rejected.mkdir(exist_ok=True)
    n = 1
    while (target := rejected / f"{path.name}.bad-{n}").exists():
        n += 1
    try:
        os.replace(path, target)
    except FileNotFoundError:  # another run moved it first
        return target
    warnings.warn(f"cached case {path} {reason}: moved to {target} and computed again", CacheWarning, stacklevel=4)
    return target


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # exists, owned by someone else
        return True
    return True


_HOST = socket.gethostname()


def remove_stale_temporaries(folder: Path) -> None:
    """Remove ``.NAME.PID.tmp`` files (:func:`geardiag.io.store.write`) whose writing process is gone."""
    for tmp in folder.glob(".*.tmp"):
        pid = tmp.name.rsplit(".", 2)[-2]
        if not pid.isdigit() or not _alive(int(pid)):
            tmp.unlink(missing_ok=True)


def lock(path: Path) -> bool:
    """Take the lock file ``path`` (O_CREAT | O_EXCL, holding ``pid@host``); break it if its process is dead."""
    for _ in range(2):
        try:
            fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            try:
                pid, _, host = path.read_text().strip().partition("@")
            except FileNotFoundError:  # released meanwhile
                continue
            if host == _HOST and pid.isdigit() and not _alive(int(pid)):
                path.unlink(missing_ok=True)  # stale: its run was killed
                continue
            return False
        with os.fdopen(fd, "w") as fh:
            fh.write(f"{os.getpid()}@{_HOST}")
        return True
    return False


@functools.cache
def code_digest() -> str:
    """SHA-256 of geardiag's own source, by relative path: each ``.py`` file's syntax tree without its docstrings
    and comments (what runs), each ``.toml`` file as it is (the built-in configurations)."""
    root = Path(__file__).resolve().parents[1]  # the geardiag package
    digest = hashlib.sha256()
    for path in sorted(p for p in root.rglob("*") if p.suffix in (".py", ".toml") and p.is_file()):
        digest.update(f"{path.relative_to(root).as_posix()}\n".encode())
        digest.update(_code_of(path.read_bytes()) if path.suffix == ".py" else path.read_bytes())
    return digest.hexdigest()


def _code_of(source: bytes) -> bytes:
    """A Python module's syntax tree with every docstring removed, as text."""
    tree = ast.parse(source)
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if (isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)) and body
                and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant)
                and isinstance(body[0].value.value, str)):
            node.body = body[1:] or [ast.Pass()]
    return ast.dump(tree).encode()
