"""A run's record as an xarray Dataset (``slipdamp.load(DIR)``).

Dimensions and units are those of schema.py: ``time`` (s), ``pair``
(contact pair index), ``component`` ("t1", "t2": the tangential directions, x
and y for a horizontal interface), ``state`` ("open", "stick", "slip") for
the state counts, ``xyz``.  Every variable is named by its dataset path with
``/`` replaced by ``_`` and carries the ``unit`` and ``description``
attributes (also as ``units``, the CF name that xarray's plotting shows); the
root attributes (config, dt, sample rate, completeness) become the
Dataset's attributes.  The arrays are read into memory (the default full
run: about 95 MB).
"""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np

from ..errors import InputError
from .schema import COORDINATES, PAIRS, RESULTS


def _plain(v):
    if isinstance(v, bytes):
        return v.decode()
    if isinstance(v, np.bool_):
        return bool(v)
    return v


def load(run_dir: str | Path):
    """Open ``DIR/results.h5`` as an :class:`xarray.Dataset`."""
    import xarray as xr

    path = Path(run_dir) / "results.h5"
    if not path.is_file():
        raise InputError(str(path), "no results.h5 (is this a run directory?)")
    data_vars = {}
    with h5py.File(path, "r", libver="latest", swmr=True) as f:
        n = f["time"].shape[0]
        for d in RESULTS + PAIRS:
            if d.name == "time" or d.name not in f:
                continue
            ds = f[d.name]
            arr = ds[:n] if d.dims[0] == "time" else ds[()]
            attrs = {k: _plain(v) for k, v in ds.attrs.items()}
            attrs["units"] = attrs.get("unit", d.unit)
            data_vars[d.var_name] = (d.dims, arr, attrs)
        time = f["time"][:n]
        root = {k: _plain(v) for k, v in f.attrs.items()}
        n_pairs = f["pairs/area"].shape[0]
    coords = {"time": ("time", time, {"unit": "s", "units": "s"}), "pair": np.arange(n_pairs)}
    coords.update({k: list(v) for k, v in COORDINATES.items()})
    return xr.Dataset(data_vars, coords=coords, attrs=root)
