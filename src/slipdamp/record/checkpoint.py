"""Checkpoints: the full solver state at a sample boundary, written atomically.

A checkpoint is an ``.npz`` of the arrays of a solver's state (a dataclass
of two counters, ``step`` and ``sample``, and NamedTuples of arrays, nested
as the solver defines them) plus the config hash of the run and the
checkpoint format version.  Arrays are stored under their dotted path
(``arrays.hist.g_n``).  It is written to a temporary file and renamed, so
DIR/checkpoint.npz is always either the previous or the new complete state.
"""

from __future__ import annotations

import typing
import zipfile
from dataclasses import fields, is_dataclass
from pathlib import Path

import numpy as np

from ..errors import RunError
from ..io import atomic_path
from .schema import FORMAT_VERSION


def _is_record(kind) -> bool:
    """A dataclass or NamedTuple type (or instance): something with named parts."""
    return is_dataclass(kind) or (isinstance(kind, type) and issubclass(kind, tuple)
                                  and hasattr(kind, "_fields"))


def _flatten(obj, prefix: str, out: dict) -> None:
    if _is_record(type(obj)):
        names = [f.name for f in fields(obj)] if is_dataclass(obj) else obj._fields
        for name in names:
            _flatten(getattr(obj, name), f"{prefix}{name}.", out)
    else:
        out[prefix[:-1]] = np.asarray(obj)


def _build(kind, prefix: str, data):
    if _is_record(kind):
        hints = typing.get_type_hints(kind)
        names = [f.name for f in fields(kind)] if is_dataclass(kind) else kind._fields
        return kind(**{n: _build(hints[n], f"{prefix}{n}.", data) for n in names})
    value = data[prefix[:-1]]
    return int(value) if kind is int else np.array(value)


def save(path: Path, state, config_hash: str) -> None:
    """Write ``state`` (a solver's state dataclass) and the run's config hash."""
    arrays: dict[str, np.ndarray] = {}
    _flatten(state, "", arrays)
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as fh:
            np.savez(
                fh, config_hash=np.array(config_hash), format_version=FORMAT_VERSION, **arrays
            )


def load(path: Path, config_hash: str, state_type):
    """Read a checkpoint into ``state_type``; refuse one of another config or one that is
    damaged."""
    try:
        with np.load(path) as d:
            found = str(d["config_hash"])
            state = _build(state_type, "", d)
    except (OSError, ValueError, KeyError, TypeError, zipfile.BadZipFile, EOFError) as exc:
        raise RunError(
            f"{path}: checkpoint unreadable ({exc}); run again with --overwrite"
        ) from None
    if found != config_hash:
        raise RunError(
            f"{path}: checkpoint belongs to config {found}, not {config_hash}; "
            "run again with --overwrite"
        )
    return state
