"""Checkpoints: the full solver state at a sample boundary, written atomically.

A checkpoint is an ``.npz`` of the arrays of the solver's state
(:class:`~slipdamp.solver.explicit.State` or the reduced solver's) plus the
config hash of the run; it is written to a temporary file and renamed,
so DIR/checkpoint.npz is always either the previous or the new complete state.
"""

from __future__ import annotations

import zipfile
from dataclasses import fields
from pathlib import Path

import numpy as np

from ..errors import RunError
from ..io import atomic_path
from ..solver.explicit import State


def save(path: Path, state, config_hash: str) -> None:
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as fh:
            arrays = {f.name: np.asarray(getattr(state, f.name)) for f in fields(state)}
            np.savez(fh, config_hash=np.array(config_hash), **arrays)


def load(path: Path, config_hash: str, state_type=State):
    """Read a checkpoint; refuse one of another config or one that is damaged."""
    try:
        with np.load(path) as d:
            found = str(d["config_hash"])
            kw = {f.name: np.array(d[f.name]) for f in fields(state_type)}
            kw["step"], kw["sample"] = int(kw["step"]), int(kw["sample"])  # the two counters
            state = state_type(**kw)
    except (OSError, ValueError, KeyError, zipfile.BadZipFile, EOFError) as exc:
        raise RunError(
            f"{path}: checkpoint unreadable ({exc}); run again with --overwrite"
        ) from None
    if found != config_hash:
        raise RunError(
            f"{path}: checkpoint belongs to config {found}, not {config_hash}; "
            "run again with --overwrite"
        )
    return state
