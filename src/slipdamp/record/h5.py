"""results.h5: the time record of a run, appended chunk by chunk (layout: docs/results-format.md).

Every dataset has time as its first axis, is chunked and resizable, and is
extended after each chunk of samples.  The root attribute ``complete`` is
set only when the run has ended; a resumed run first truncates every
dataset to the sample count of its checkpoint, so the file never holds
samples that the checkpointed state does not account for.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

import h5py
import numpy as np

from ..errors import RecordWriteError
from ..solver.explicit import ExplicitProblem, Records

#: datasets of one sample row: name -> (trailing shape fn, dtype, unit, description)
ENERGY_NAMES = (
    "kinetic",
    "strain",
    "penalty",
    "friction",
    "external_work",
    "viscous",
    "contact_normal_work",
    "stick_loss",
)


def _layout(p: ExplicitProblem) -> dict[str, tuple[tuple, str, str, str]]:
    n = p.n_pairs
    return {
        "time": ((), "f8", "s", "sample time t_k = k / sample_rate"),
        "excitation/force": ((), "f8", "N", "load F(t), anti-alias filtered"),
        "excitation/frequency": ((), "f8", "Hz", "instantaneous sweep frequency (exact)"),
        "response/displacement": ((), "f8", "m", "output dof displacement, filtered"),
        "response/velocity": ((), "f8", "m/s", "output dof velocity, filtered"),
        **{
            f"energy/{e}": ((), "f8", "J", f"{e.replace('_', ' ')} energy (sampled)")
            for e in ENERGY_NAMES
        },
        "contact/slip": (
            (n, 2),
            "f4",
            "m",
            "tangential relative displacement g_T (t1, t2), filtered",
        ),
        "contact/friction_force": ((n, 2), "f4", "N", "friction force A tau (t1, t2), filtered"),
        "contact/pressure": ((n,), "f4", "Pa", "normal contact pressure p_N, filtered"),
        "contact/state": ((n,), "i1", "-", "0 open, 1 stick, 2 slip (sampled)"),
        "contact/dissipation": ((n,), "f8", "J", "accumulated frictional work per pair"),
        "contact/state_counts": (
            (3,),
            "i8",
            "pair-steps",
            "open / stick / slip pair-steps in the sample interval",
        ),
    }


def create(path: Path, p: ExplicitProblem, attrs: dict, pairs_xyz: np.ndarray) -> None:
    """Create an empty results file with every time dataset at length 0."""
    with h5py.File(path, "w", libver="latest") as f:
        for k, v in attrs.items():
            f.attrs[k] = v
        f.attrs["complete"] = False
        rows = max(1, min(4096, p.n_samples))
        for name, (shape, dtype, unit, desc) in _layout(p).items():
            width = int(np.prod(shape, dtype=int))
            # a model without pairs has empty pair axes: HDF5 needs them resizable to chunk
            maxshape = (None, *(None if d == 0 else d for d in shape))
            chunks = (max(1, min(rows, 65536 // max(1, width))), *(max(1, d) for d in shape))
            ds = f.create_dataset(
                name, shape=(0, *shape), maxshape=maxshape, dtype=dtype, chunks=chunks
            )
            ds.attrs["unit"] = unit
            ds.attrs["description"] = desc
        g = f.create_group("pairs")
        for name, arr, unit in (
            ("lower", p.lower, "-"),
            ("upper", p.upper, "-"),
            ("area", p.area, "m^2"),
            ("position", pairs_xyz, "m"),
        ):
            g[name] = arr
            g[name].attrs["unit"] = unit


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
        self.ds = {ds.name.lstrip("/"): ds for ds in time_datasets(self.f)}

    def append(self, data: dict[str, np.ndarray]) -> int:
        n_new = self.n + len(data["time"])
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


def split(p: ExplicitProblem, rec: Records, t0_sample: int) -> dict[str, np.ndarray]:
    """Records of a chunk as the arrays of each dataset."""
    from ..excitation import instantaneous_frequency

    n = p.n_pairs
    t = np.arange(t0_sample, t0_sample + rec.energy.shape[0]) / p.sample_rate
    F = rec.filtered
    out = {
        "time": t,
        "excitation/force": F[:, 0],
        "excitation/frequency": instantaneous_frequency(t, p.exc),
        "response/displacement": F[:, 1],
        "response/velocity": F[:, 2],
        "contact/slip": F[:, 3 : 3 + 2 * n].reshape(len(t), n, 2),
        "contact/friction_force": F[:, 3 + 2 * n : 3 + 4 * n].reshape(len(t), n, 2),
        "contact/pressure": F[:, 3 + 4 * n : 3 + 5 * n],
        "contact/state": rec.state,
        "contact/dissipation": rec.fde_pair,
        "contact/state_counts": rec.counts,
    }
    if rec.energy.shape[1] != len(ENERGY_NAMES):
        raise ValueError(f"{rec.energy.shape[1]} energy columns, {len(ENERGY_NAMES)} names")
    for i, e in enumerate(ENERGY_NAMES):
        out[f"energy/{e}"] = rec.energy[:, i]
    return out


def time_datasets(f: h5py.File) -> list[h5py.Dataset]:
    out: list[h5py.Dataset] = []
    f.visititems(
        lambda _, o: (
            out.append(o)
            if isinstance(o, h5py.Dataset) and o.maxshape and o.maxshape[0] is None
            else None
        )
    )
    return out


def truncate(path: Path, n: int) -> None:
    """Keep the first ``n`` samples of every time dataset (resume from a checkpoint at n).

    A writer killed in SWMR mode leaves the file flagged as open for writing,
    which HDF5 refuses to reopen for writing; a SWMR reader may still open it.
    The file is therefore rebuilt: everything is copied, time datasets cut to
    ``n`` rows, into a new file that atomically replaces the old one.
    """
    from ..io import atomic_path

    with h5py.File(path, "r", libver="latest", swmr=True) as src, atomic_path(path) as tmp:
        with h5py.File(tmp, "w", libver="latest") as dst:
            for k, v in src.attrs.items():
                dst.attrs[k] = v
            dst.attrs["complete"] = False

            def copy(name, obj):
                if isinstance(obj, h5py.Group):
                    dst.require_group(name)
                    return
                timed = obj.maxshape and obj.maxshape[0] is None
                if timed and obj.shape[0] < n:
                    raise OSError(f"{path}: {name} has {obj.shape[0]} samples, checkpoint {n}")
                data = obj[:n] if timed else obj[()]
                ds = dst.create_dataset(
                    name,
                    shape=data.shape,
                    maxshape=obj.maxshape,
                    chunks=obj.chunks,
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
    """Read datasets (all time datasets by default) into memory."""
    with h5py.File(path, "r", libver="latest", swmr=True) as f:
        if names is None:
            names = []
            f.visit(lambda k: names.append(k) if isinstance(f[k], h5py.Dataset) else None)
        return {k: f[k][()] for k in names}
