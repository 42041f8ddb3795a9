"""UFF 58 export: round trip through pyuff against the run's own record and FRF."""

import h5py
import numpy as np
import pytest

from slipdamp.cli import main
from slipdamp.config import case_config
from slipdamp.jobs.run import run
from slipdamp.record import results

pyuff = pytest.importorskip("pyuff")

SHORT = [
    "geometry.length_mm=100",
    "mesh.nx=20",
    "mesh.ny=2",
    "excitation.point_mm=[100,30,6]",
    "excitation.duration_s=0.03",
    "excitation.f_start_hz=300",
    "excitation.f_end_hz=3000",
]


@pytest.mark.slow
def test_uff_round_trip(tmp_path, capsys):
    cfg = case_config("pristine", SHORT)
    run(cfg, tmp_path / "r", progress=False)
    assert main(["export", "uff", str(tmp_path / "r")]) == 0
    path = tmp_path / "r" / "export" / "r.uff"
    u = pyuff.UFF(str(path))
    assert list(u.get_set_types()) == [151, 164, 58, 58, 58, 58]
    sets = u.read_sets()
    frf_set, force_set, disp_set, vel_set = sets[2], sets[3], sets[4], sets[5]
    with h5py.File(tmp_path / "r" / "analysis.h5", "r") as f:
        freq, H = f["frf/frequency"][()], f["frf/H"][()]
    ok = np.isfinite(H)
    assert frf_set["func_type"] == 4 and frf_set["rsp_dir"] == 3 and frf_set["ref_dir"] == 3
    assert frf_set["ordinate_spec_data_type"] == 8 and frf_set["orddenom_spec_data_type"] == 13
    assert frf_set["rsp_node"] == frf_set["ref_node"]
    # the even abscissa is stored as min and increment in E13.5: 6 significant digits
    np.testing.assert_allclose(frf_set["x"], freq[ok], rtol=1e-5)
    np.testing.assert_allclose(frf_set["data"], H[ok], rtol=1e-9, atol=1e-12 * np.abs(H[ok]).max())
    d = results.read(
        tmp_path / "r" / "results.h5",
        ["time", "excitation/force", "response/displacement", "response/velocity"],
    )
    assert force_set["func_type"] == 1 and force_set["ordinate_spec_data_type"] == 13
    np.testing.assert_allclose(force_set["x"], d["time"], rtol=1e-5, atol=1e-12)
    np.testing.assert_allclose(force_set["data"], d["excitation/force"], rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(disp_set["data"], d["response/displacement"], rtol=1e-9, atol=1e-20)
    assert vel_set["ordinate_spec_data_type"] == 11
    np.testing.assert_allclose(vel_set["data"], d["response/velocity"], rtol=1e-9, atol=1e-16)
    assert sets[1]["units_code"] == 1  # SI
    capsys.readouterr()
    assert main(["export", "uff", str(tmp_path / "missing")]) == 2
    assert capsys.readouterr().err.startswith("error:")


def test_a_run_without_analysis_exports_its_time_series_and_says_what_it_left_out(
    tmp_path, capsys
):
    cfg = case_config("pristine", SHORT)
    run(cfg, tmp_path / "r", progress=False, analyze=False)
    assert main(["export", "uff", str(tmp_path / "r")]) == 0
    out = capsys.readouterr().out
    assert "left out the FRF (no analysis.h5" in out and "slipdamp analyze" in out
    sets = pyuff.UFF(str(tmp_path / "r" / "export" / "r.uff")).read_sets()
    assert [s["type"] for s in sets] == [151, 164, 58, 58, 58]
    assert [s["func_type"] for s in sets[2:]] == [1, 1, 1]  # time responses only


def test_the_load_node_is_read_from_the_record(tmp_path, monkeypatch):
    """The record stores the load node and direction: the export takes them from it and
    builds no model (build_model made to fail), on a load along -y (reference -2); a
    record without them (written before they were stored) gets the same node from
    the rebuilt model."""
    from slipdamp.interop import uff
    from slipdamp.model import build_model

    cfg = case_config("pristine", [*SHORT, "excitation.direction=[0.0,-1.0,0.0]",
                                   "excitation.duration_s=0.002"])
    run(cfg, tmp_path / "r", progress=False, analyze=False)
    node = build_model(cfg).load_node + 1

    def no_model(_cfg):
        raise AssertionError("the export rebuilt the model")

    monkeypatch.setattr(uff, "build_model", no_model)
    sets, _, _ = uff.uff_datasets(tmp_path / "r")
    got = [(s["rsp_node"], s["ref_node"], s["ref_dir"]) for s in sets[2:]]
    assert got == [(node, node, -2)] * 3
    monkeypatch.undo()
    with h5py.File(tmp_path / "r" / "results.h5", "a") as f:
        del f.attrs["load_node"], f.attrs["load_direction"]
    sets, _, _ = uff.uff_datasets(tmp_path / "r")
    assert [(s["rsp_node"], s["ref_dir"]) for s in sets[2:]] == [(node, -2)] * 3
