"""slipdamp.load: the record as an xarray Dataset with named dimensions and units."""

import numpy as np
import pytest

import slipdamp
from slipdamp.config import case_config
from slipdamp.errors import InputError
from slipdamp.jobs.run import run
from slipdamp.record import results

SHORT = [
    "geometry.length_mm=100",
    "mesh.nx=20",
    "mesh.ny=2",
    "excitation.point_mm=[100,30,6]",
    "excitation.duration_s=0.004",
    "excitation.f_start_hz=100",
    "excitation.f_end_hz=4000",
    "debond=[{interface=1, x_mm=[30,80], y_mm=[0,30]}]",
]


def test_load_matches_record(tmp_path):
    pytest.importorskip("xarray")
    run(case_config("pristine", SHORT), tmp_path / "r", progress=False, analyze=False)
    ds = slipdamp.load(tmp_path / "r")
    raw = results.read(tmp_path / "r" / "results.h5")
    n = raw["time"].shape[0]
    assert ds.sizes["time"] == n and ds.sizes["pair"] == 27 and ds.sizes["component"] == 2
    assert ds["contact_slip"].dims == ("time", "pair", "component")
    assert ds["contact_state_counts"].dims == ("time", "state")
    assert ds["energy_friction"].attrs["units"] == "J"
    assert ds["contact_slip"].attrs["unit"] == "m"
    np.testing.assert_array_equal(ds["contact_slip"].values, raw["contact/slip"])
    np.testing.assert_array_equal(ds["time"].values, raw["time"])
    assert bool(ds.attrs["complete"]) is True
    # slicing by name works as a notebook user expects
    sl = ds["contact_slip"].sel(component="t1").isel(time=-1)
    assert sl.shape == (27,)
    with pytest.raises(InputError, match="results.h5"):
        slipdamp.load(tmp_path / "nothing")
