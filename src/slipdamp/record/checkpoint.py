"""Checkpoints: the full solver state at a sample boundary, written atomically.

A checkpoint is an ``.npz`` of the arrays of the solver's state
(:class:`~slipdamp.solver.explicit.State` or the reduced solver's) plus the
config hash of the run; it is written to a temporary file and renamed,
so DIR/checkpoint.npz is always either the previous or the new complete state.
"""

from __future__ import annotations

import zipfile
from pathlib import Path

import numpy as np

from ..errors import RunError
from ..io import atomic_path
from ..solver.explicit import State


def save(path: Path, state, config_hash: str) -> None:
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as fh:
            np.savez(fh, config_hash=np.array(config_hash), **state.arrays())


def load(path: Path, config_hash: str, state_type=State):
    """Read a checkpoint; refuse one of another config or one that is damaged."""
    try:
        with np.load(path) as d:
            found = str(d["config_hash"])
            state = state_type.from_arrays(d)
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
