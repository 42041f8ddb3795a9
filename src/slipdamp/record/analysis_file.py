"""analysis.h5: the spectra of the analysis stage, for overlays across runs (schema.ANALYSIS)."""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np

from ..io import atomic_path
from .schema import ANALYSIS_SET, FORMAT_VERSION


def write(path: Path, arrays: dict[str, np.ndarray]) -> Path:
    """Write the datasets ``arrays`` (names of schema.ANALYSIS) atomically."""
    with atomic_path(path) as tmp, h5py.File(tmp, "w") as f:
        f.attrs["format_version"] = FORMAT_VERSION
        for name, data in arrays.items():
            d = ANALYSIS_SET[name]
            ds = f.create_dataset(name, data=data)
            ds.attrs["unit"] = d.unit
            ds.attrs["description"] = d.description
    return Path(path)


def read(path: Path, names: list[str] | None = None) -> dict[str, np.ndarray]:
    """Datasets of an analysis.h5 by name (all that it holds by default)."""
    with h5py.File(path, "r") as f:
        names = [n for n in ANALYSIS_SET if n in f] if names is None else names
        return {n: f[n][()] for n in names}
