"""fields.h5: snapshots of the whole displacement and velocity field of a run.

The time record (results.h5) keeps what the analysis needs at every sample;
the fields are for looking at deformed shapes (``slipdamp export vtk``), so
they are kept every ``interval`` samples only, in single precision (datasets:
schema.FIELDS).

Each snapshot is appended and the file closed again, so a killed run loses
at most the snapshot being written; a resumed run first drops the snapshots
later than its checkpoint.
"""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np

from .schema import FIELD, FIELDS, FORMAT_VERSION

#: snapshots per HDF5 chunk of the time dataset
TIME_CHUNK = 256


def create(path: Path, n_nodes: int) -> None:
    with h5py.File(path, "w") as f:
        f.attrs["format_version"] = FORMAT_VERSION
        for d in FIELDS:
            shape = d.shape({"time": 0, "node": n_nodes})
            chunks = (TIME_CHUNK,) if len(shape) == 1 else (1, *shape[1:])
            ds = f.create_dataset(
                d.name, shape=shape, maxshape=(None, *shape[1:]), dtype=d.dtype, chunks=chunks
            )
            ds.attrs["unit"] = d.unit
            ds.attrs["description"] = d.description


def append(path: Path, t: float, u: np.ndarray, v: np.ndarray) -> None:
    """Append the snapshot (u, v) (m, m/s; all dofs) at time ``t`` (s)."""
    with h5py.File(path, "r+") as f:
        n = f["time"].shape[0] + 1
        for name, arr in (("displacement", u), ("velocity", v)):
            f[name].resize(n, axis=0)
            f[name][n - 1] = np.asarray(arr).reshape(-1, 3)
        f["time"].resize(n, axis=0)  # last: a snapshot counts once its time is written
        f["time"][n - 1] = t


def truncate(path: Path, t_max: float) -> None:
    """Keep the snapshots at t <= t_max (a resume from a checkpoint at t_max)."""
    with h5py.File(path, "r+") as f:
        t = f["time"][:]
        n = int(np.searchsorted(t, t_max * (1 + 1e-12), side="right"))
        for name in FIELD:
            f[name].resize(n, axis=0)


def read(path: Path) -> dict[str, np.ndarray]:
    """Every snapshot: ``time`` (n,), ``displacement`` and ``velocity`` (n, n_nodes, 3)."""
    with h5py.File(path, "r") as f:
        n = f["time"].shape[0]
        return {name: f[name][:n] for name in FIELD}
