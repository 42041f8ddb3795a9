"""fields.h5: snapshots of the whole displacement and velocity field of a run.

The time record (results.h5) keeps what the analysis needs at every sample;
the fields are for looking at deformed shapes (``slipdamp export vtk``), so
they are kept every ``interval`` samples only, in single precision:

    time          (n,)             s
    displacement  (n, n_nodes, 3)  m
    velocity      (n, n_nodes, 3)  m/s   (explicit: at the half step before)

Each snapshot is appended and the file closed again, so a killed run loses
at most the snapshot being written; a resumed run first drops the snapshots
later than its checkpoint.
"""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np

NAMES = ("displacement", "velocity")


def create(path: Path, n_nodes: int) -> None:
    with h5py.File(path, "w") as f:
        f.create_dataset("time", shape=(0,), maxshape=(None,), dtype="f8", chunks=(256,))
        f["time"].attrs["unit"] = "s"
        for name, unit in zip(NAMES, ("m", "m/s"), strict=True):
            ds = f.create_dataset(
                name, shape=(0, n_nodes, 3), maxshape=(None, n_nodes, 3), dtype="f4",
                chunks=(1, n_nodes, 3),
            )
            ds.attrs["unit"] = unit


def append(path: Path, t: float, u: np.ndarray, v: np.ndarray) -> None:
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
        for name in ("time", *NAMES):
            f[name].resize(n, axis=0)


def read(path: Path) -> dict[str, np.ndarray]:
    with h5py.File(path, "r") as f:
        n = f["time"].shape[0]
        return {name: f[name][:n] for name in ("time", *NAMES)}
