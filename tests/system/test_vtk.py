"""ParaView export (interop/vtk.py): files read back with meshio against the HDF5
records, the field snapshots of the two solvers against each other, one frame rendered."""

import xml.etree.ElementTree as ET

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import meshio  # noqa: E402
import numpy as np  # noqa: E402
from helpers import DEBOND, SHORT, sweep  # noqa: E402

from slipdamp.cli import main  # noqa: E402
from slipdamp.config import case_config  # noqa: E402
from slipdamp.jobs.run import run  # noqa: E402
from slipdamp.record import fields, results  # noqa: E402


def test_vtu_series_matches_the_records_and_renders(tmp_path):
    cfg = case_config("pristine", SHORT + [DEBOND, "excitation.amplitude_n=20",
                                           'solver.kind="reduced"'] + sweep(0.03, 300, 3000))
    run(cfg, tmp_path / "r", progress=False, analyze=False)
    assert main(["export", "vtk", str(tmp_path / "r"), "--out", str(tmp_path / "vtk")]) == 0
    snap = fields.read(tmp_path / "r" / "fields.h5")
    assert len(snap["time"]) == 4  # t = 0, 0.01, 0.02 s and the end state is not a snapshot
    rec = results.read(tmp_path / "r" / "results.h5")

    index = ET.parse(tmp_path / "vtk" / "beam.pvd").getroot()
    entries = [(float(d.get("timestep")), d.get("file")) for d in index.iter("DataSet")]
    assert [t for t, _ in entries] == list(snap["time"])
    for k, (t, name) in enumerate(entries):
        m = meshio.read(tmp_path / "vtk" / name)
        assert m.cells_dict["hexahedron"].shape == (20 * 2 * 3, 8)
        np.testing.assert_array_equal(m.point_data["displacement"], snap["displacement"][k])
        np.testing.assert_array_equal(m.point_data["velocity"], snap["velocity"][k])
        face = meshio.read(tmp_path / "vtk" / f"interface_{k:04d}.vtu")
        i = int(np.searchsorted(rec["time"], t - 1e-12))
        np.testing.assert_array_equal(face.point_data["slip"], rec["contact/slip"][i])
        np.testing.assert_array_equal(face.point_data["state"], rec["contact/state"][i])
        np.testing.assert_array_equal(face.point_data["dissipation"],
                                      rec["contact/dissipation"][i])
    modes = meshio.read(tmp_path / "vtk" / "modes_open.vtu")
    assert any(k.startswith("mode_01_B1_") for k in modes.point_data)

    # one frame, off screen: the side view of the last snapshot, deformed and not;
    # the two pictures differ only if the exported displacement moves the mesh
    m = meshio.read(tmp_path / "vtk" / entries[-1][1])
    u = m.point_data["displacement"]
    assert np.abs(u[:, 2]).max() > 0
    scale = 0.2 * np.ptp(m.points[:, 0]) / np.abs(u).max()
    images = []
    for k, factor in enumerate((0.0, scale)):
        fig, ax = plt.subplots(figsize=(4, 2))
        xyz = m.points + factor * u
        ax.scatter(xyz[:, 0], xyz[:, 2], s=1)
        ax.set(xlabel="x (m)", ylabel="z (m)", xlim=(-0.01, 0.11), ylim=(-0.03, 0.03))
        fig.savefig(tmp_path / f"frame{k}.png", dpi=80)
        plt.close(fig)
        images.append(plt.imread(tmp_path / f"frame{k}.png"))
    assert images[0].shape == images[1].shape
    assert np.abs(images[0] - images[1]).max() > 0.5


def test_field_snapshots_of_the_two_solvers_agree():
    """Pristine linear sweep: the whole displacement field at t = 0.01 and 0.02 s.

    The reduced field is Phi q + R_full P phi, rebuilt from modes and residual
    flexibility; the explicit one is the solution itself: they agree to 1 % of
    the largest displacement.
    """
    import tempfile
    from pathlib import Path

    base = SHORT + ["debond=[]"] + sweep(0.025, 300, 3000)
    with tempfile.TemporaryDirectory() as tmp:
        out = {}
        for kind in ("explicit", "reduced"):
            cfg = case_config("pristine", base + [f'solver.kind="{kind}"'])
            run(cfg, Path(tmp) / kind, progress=False, analyze=False)
            out[kind] = fields.read(Path(tmp) / kind / "fields.h5")
    a, b = out["explicit"], out["reduced"]
    np.testing.assert_array_equal(a["time"], b["time"])
    for k in (1, 2):
        ua, ub = a["displacement"][k], b["displacement"][k]
        assert np.abs(ua).max() > 0
        assert np.abs(ua - ub).max() < 0.01 * np.abs(ua).max()
