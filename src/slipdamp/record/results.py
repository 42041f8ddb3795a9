"""results.h5: the time record of a run, appended chunk by chunk (layout: schema.py).

Every time dataset has time as its first axis, is chunked and resizable, and is
extended after each chunk of samples.  The root attribute ``complete`` is
set only when the run has ended; a resumed run first truncates every
dataset to the sample count of its checkpoint, so the file never holds
samples that the checkpointed state does not account for.  :func:`load`
reads a record back as a :class:`Record` for the analysis, the figures and
the exports.
"""

from __future__ import annotations

import json
import re
import sys
import tomllib
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

from ..config import Config, validate
from ..errors import InputError, RecordWriteError
from ..io import atomic_path
from .schema import ENERGY, FORMAT_VERSION, MODAL, PAIRS, RESULT, RESULTS, Chunk

#: rows of one HDF5 chunk of a time dataset (at most, and at most 64 kB of values)
CHUNK_ROWS = 4096
CHUNK_VALUES = 65536


def create(path: Path, attrs: dict, n_samples: int, pairs: dict[str, np.ndarray],
           modal: dict[str, np.ndarray] | None = None) -> None:
    """Create an empty results file with every time dataset at length 0.

    ``pairs`` holds the arrays of the static datasets of schema.PAIRS by their
    short names (lower, upper, area, position); ``modal`` those of
    schema.MODAL (label, limit, frequency), none by default.
    """
    n_pairs = int(np.asarray(pairs["area"]).size)
    if modal is None:
        modal = {"label": np.array([], "S8"), "limit": np.array([], "S8"),
                 "frequency": np.array([]), "load_participation": np.array([]),
                 "output_participation": np.array([]), "damping": np.array([])}
    n_modal = int(np.asarray(modal["frequency"]).size)
    with h5py.File(path, "w", libver="latest") as f:
        for k, v in attrs.items():
            f.attrs[k] = v
        f.attrs["format_version"] = FORMAT_VERSION
        f.attrs["complete"] = False
        rows = max(1, min(CHUNK_ROWS, n_samples))
        for d in RESULTS:
            shape = d.shape({"time": 0, "pair": n_pairs, "mode": n_modal})[1:]
            width = int(np.prod(shape, dtype=int))
            # a model without pairs has empty pair axes: HDF5 needs them resizable to chunk
            maxshape = (None, *(None if s == 0 else s for s in shape))
            chunks = (max(1, min(rows, CHUNK_VALUES // max(1, width))), *(max(1, s) for s in shape))
            ds = f.create_dataset(
                d.name, shape=(0, *shape), maxshape=maxshape, dtype=d.dtype, chunks=chunks
            )
            ds.attrs["unit"] = d.unit
            ds.attrs["description"] = d.description
        for group, data in ((PAIRS, pairs), (MODAL, modal)):
            for d in group:
                arr = np.asarray(data[d.name.split("/", 1)[1]]).astype(d.dtype)
                ds = f.create_dataset(d.name, data=arr)
                ds.attrs["unit"] = d.unit
                ds.attrs["description"] = d.description


class Writer:
    """Appends chunks to an open results file in SWMR mode.

    In single-writer/multiple-reader mode HDF5 orders its metadata writes so
    that the file stays readable if the writer is killed; the number of
    samples on disk is the length of ``time`` after the last flush.
    """

    def __init__(self, path: Path, n_keep: int):
        self.path = path
        self.n = n_keep
        self.failed = False
        self.f = h5py.File(path, "r+", libver="latest")
        self.f.swmr_mode = True
        # handles held open: a dataset released mid-append would report a failed
        # write only through h5py's destructor, not as an exception
        self.ds = {d.name: self.f[d.name] for d in RESULTS}

    def append(self, chunk: Chunk) -> int:
        data = chunk.datasets()
        n_new = self.n + chunk.n_samples
        try:
            for name, arr in data.items():
                ds = self.ds[name]
                ds.resize(n_new, axis=0)
                ds[self.n : n_new] = arr
            self.f.flush()
        except (OSError, RuntimeError) as exc:
            self.failed = True
            # h5py reports every object it then fails to release; the error below says it all
            sys.unraisablehook = lambda unraisable: None
            raise RecordWriteError(
                f"{self.path}: cannot write the record ({_reason(exc)}); the last checkpoint "
                "is intact: free space and run the same command with --resume"
            ) from None
        self.n = n_new
        return n_new

    def close(self) -> None:
        if self.f and not self.failed:  # HDF5 cannot close a file whose write failed
            self.ds = {}
            self.f.close()
        self.f = None


def _reason(exc: Exception) -> str:
    """The operating system's reason inside an HDF5 error message (or the message)."""
    m = re.search(r"error message = '([^']*)'", str(exc))
    return m.group(1) if m else str(exc).splitlines()[0]


def _is_timed(obj: h5py.Dataset) -> bool:
    return bool(obj.maxshape) and obj.maxshape[0] is None


def truncate(path: Path, n: int) -> None:
    """Keep the first ``n`` samples of every time dataset (resume from a checkpoint at n).

    A writer killed in SWMR mode leaves the file flagged as open for writing,
    which HDF5 refuses to reopen for writing; a SWMR reader may still open it.
    The file is therefore rebuilt: everything is copied, time datasets cut to
    ``n`` rows, into a new file that atomically replaces the old one.
    """
    with h5py.File(path, "r", libver="latest", swmr=True) as src, atomic_path(path) as tmp:
        with h5py.File(tmp, "w", libver="latest") as dst:
            for k, v in src.attrs.items():
                dst.attrs[k] = v
            dst.attrs["complete"] = False

            def copy(name, obj):
                if isinstance(obj, h5py.Group):
                    dst.require_group(name)
                    return
                timed = _is_timed(obj)
                if timed and obj.shape[0] < n:
                    raise OSError(f"{path}: {name} has {obj.shape[0]} samples, checkpoint {n}")
                data = obj[:n] if timed else obj[()]
                ds = dst.create_dataset(
                    name, shape=data.shape, maxshape=obj.maxshape, chunks=obj.chunks,
                    dtype=obj.dtype,
                )
                if data.size:
                    ds[...] = data
                for k, v in obj.attrs.items():
                    ds.attrs[k] = v

            src.visititems(copy)


def mark_complete(path: Path, extra: dict) -> None:
    with h5py.File(path, "r+") as f:
        for k, v in extra.items():
            f.attrs[k] = v
        f.attrs["complete"] = True


def attrs(path: Path) -> dict:
    """The root attributes of a results file (readable while it is being written)."""
    with h5py.File(path, "r", libver="latest", swmr=True) as f:
        return dict(f.attrs)


def is_complete(path: Path) -> bool:
    try:
        with h5py.File(path, "r", libver="latest", swmr=True) as f:
            return bool(f.attrs.get("complete", False))
    except OSError:
        return False


def read(path: Path, names: list[str] | None = None) -> dict[str, np.ndarray]:
    """Datasets by name (every dataset of the file by default), read into memory."""
    with h5py.File(path, "r", libver="latest", swmr=True) as f:
        if names is None:
            names = []
            f.visit(lambda k: names.append(k) if isinstance(f[k], h5py.Dataset) else None)
        return {k: f[k][()] for k in names}


def read_sample(path: Path, name: str, index: int = 0) -> np.ndarray:
    """Sample ``index`` of the timed dataset ``name`` (one row read, not the dataset)."""
    with h5py.File(path, "r", libver="latest", swmr=True) as f:
        return np.asarray(f[name][index])


def energy_matrix(path: Path) -> np.ndarray:
    """(n, 9) energies of a record, columns in the order of schema.ENERGY (a record of
    format 2 has no energy/material: zeros)."""
    with h5py.File(path, "r", libver="latest", swmr=True) as f:
        names = [f"energy/{e}" for e in ENERGY if f"energy/{e}" in f]
    d = read(path, names)
    n = d["energy/kinetic"].shape[0]
    return np.column_stack([d.get(f"energy/{e}", np.zeros(n)) for e in ENERGY])


def solver_details(path: Path) -> dict:
    """The ``solver_details`` the run stored when it completed ({} before)."""
    return json.loads(attrs(path).get("solver_details", "{}"))


#: the datasets a :class:`Record` holds, by attribute
RECORD_FIELDS = {
    "time": "time",
    "force": "excitation/force",
    "frequency": "excitation/frequency",
    "displacement": "response/displacement",
    "velocity": "response/velocity",
    "strain": "energy/strain",
    "friction": "energy/friction",
    "stick_loss": "energy/stick_loss",
    "viscous": "energy/viscous",
    "slip": "contact/slip",
    "friction_force": "contact/friction_force",
    "pressure": "contact/pressure",
    "dissipation": "contact/dissipation",
    "state": "contact/state",
    "state_counts": "contact/state_counts",
    "position": "pairs/position",
    "area": "pairs/area",
}
#: the modal datasets a :class:`Record` holds, by attribute (empty in a format-1 record)
MODAL_FIELDS = {
    "modal": "modal/coordinate",
    "modal_label": "modal/label",
    "modal_limit": "modal/limit",
    "modal_frequency": "modal/frequency",
    "modal_load": "modal/load_participation",
    "modal_output": "modal/output_participation",
    "modal_damping_per_s": "modal/damping",
}

#: the shortest record the analysis accepts (samples)
MIN_SAMPLES = 16


@dataclass(frozen=True)
class Record:
    """A run's record as the analysis, figures and exports read it (SI units).

    Units and shapes are those of schema.RESULT for the dataset each attribute
    names (:data:`RECORD_FIELDS`): time (n,) s; force (n,) N; displacement,
    velocity (n,) m, m/s; strain, friction, stick_loss, viscous (n,) J; slip,
    friction_force (n, n_pairs, 2) m, N; pressure (n, n_pairs) Pa; dissipation
    (n, n_pairs) J; state (n, n_pairs); state_counts (n, 3); position
    (n_pairs, 3) m; area (n_pairs,) m^2; modal (n, n_modal) kg^0.5 m, the
    coordinates of the projection modes (:data:`MODAL_FIELDS`) whose labels,
    limits and frequencies (Hz) are modal_label, modal_limit, modal_frequency,
    and whose shapes at the load (along its direction) and at the output dof
    are modal_load and modal_output (kg^-0.5), and whose material damping
    phi_j^T C phi_j is modal_damping_per_s (1/s).
    """

    cfg: Config
    sample_rate: float  #: Hz
    complete: bool
    time: np.ndarray
    force: np.ndarray
    frequency: np.ndarray
    displacement: np.ndarray
    velocity: np.ndarray
    strain: np.ndarray
    friction: np.ndarray
    stick_loss: np.ndarray
    viscous: np.ndarray
    slip: np.ndarray
    friction_force: np.ndarray
    pressure: np.ndarray
    dissipation: np.ndarray
    state: np.ndarray
    state_counts: np.ndarray
    position: np.ndarray
    area: np.ndarray
    modal: np.ndarray
    modal_label: tuple[str, ...]
    modal_limit: tuple[str, ...]
    modal_frequency: np.ndarray
    modal_load: np.ndarray
    modal_output: np.ndarray
    #: c_jj = phi_j^T C phi_j (1/s) of each projection mode: its material damping (zeros
    #: in a record of format 2)
    modal_damping_per_s: np.ndarray | None = None
    #: the load node (0-based mesh node) and its unit direction (3,), from the record's
    #: root attributes; None in a record written before they were stored
    load_node: int | None = None
    load_direction: np.ndarray | None = None

    @property
    def n_pairs(self) -> int:
        return int(self.area.size)


def load(run_dir: str | Path, min_samples: int = MIN_SAMPLES) -> Record:
    """Read a run directory's results.h5 as a :class:`Record`.

    Parameters
    ----------
    run_dir : str or Path
        The run directory.
    min_samples : int
        The shortest record accepted.

    Returns
    -------
    Record
        The datasets of :data:`RECORD_FIELDS`, the run's config and sample rate.
        A record that is not complete (a run still going, or killed) is read as
        far as it goes.

    Raises
    ------
    InputError
        Naming the file: missing, unreadable, or shorter than ``min_samples``.
    """
    path = Path(run_dir) / "results.h5"
    if not path.is_file():
        raise InputError(str(path), "no results.h5 (is this a run directory?)")
    try:
        with h5py.File(path, "r", libver="latest", swmr=True) as f:
            toml = f.attrs["config_toml"]
            fs = float(f.attrs["sample_rate_hz"])
            complete = bool(f.attrs.get("complete", False))
            n = f["time"].shape[0]
            arrays = {
                attr: f[name][:n] if _is_timed(f[name]) else f[name][()]
                for attr, name in RECORD_FIELDS.items()
            }
            arrays.update(_modal_arrays(f, n))
            if "load_node" in f.attrs:
                arrays["load_node"] = int(f.attrs["load_node"])
                arrays["load_direction"] = np.asarray(f.attrs["load_direction"], dtype=float)
    except (OSError, KeyError) as exc:
        raise InputError(str(path), f"not a readable slipdamp record ({exc})") from None
    if n < min_samples:
        raise InputError(str(path), f"only {n} samples recorded, too short to analyse")
    return Record(cfg=validate(tomllib.loads(toml)), sample_rate=fs, complete=complete, **arrays)


def projection_modes(path: Path) -> list[tuple[str, str, float]] | None:
    """(label, limit, frequency Hz) of a results file's projection modes; None for a
    record without them (format 1)."""
    with h5py.File(path, "r", libver="latest", swmr=True) as f:
        if "modal/label" not in f:
            return None
        return [(lab.decode(), lim.decode(), float(hz)) for lab, lim, hz in
                zip(f["modal/label"][()], f["modal/limit"][()], f["modal/frequency"][()],
                    strict=True)]


def _modal_arrays(f: h5py.File, n: int) -> dict:
    """The modal datasets of an open results file; empty ones in a format-1 record."""
    if "modal/coordinate" not in f:
        return {"modal": np.zeros((n, 0)), "modal_label": (), "modal_limit": (),
                "modal_frequency": np.zeros(0), "modal_load": np.zeros(0),
                "modal_output": np.zeros(0), "modal_damping_per_s": np.zeros(0)}
    damping = f["modal/damping"][()] if "modal/damping" in f else None
    return {
        "modal_damping_per_s": np.zeros(f["modal/frequency"].shape[0]) if damping is None
        else damping,
        "modal": f["modal/coordinate"][:n],
        "modal_label": tuple(v.decode() for v in f["modal/label"][()]),
        "modal_limit": tuple(v.decode() for v in f["modal/limit"][()]),
        "modal_frequency": f["modal/frequency"][()],
        "modal_load": f["modal/load_participation"][()],
        "modal_output": f["modal/output_participation"][()],
    }


__all__ = [
    "RESULT",
    "Record",
    "Writer",
    "attrs",
    "create",
    "energy_matrix",
    "is_complete",
    "load",
    "mark_complete",
    "projection_modes",
    "read",
    "solver_details",
    "truncate",
]
