"""ParaView export of a run: VTU time series with .pvd indexes, and mode shapes (meshio).

``slipdamp export vtk DIR`` writes, into DIR/export/vtk/:

* ``beam.pvd`` + ``beam_NNNN.vtu``: the hexahedral mesh (undeformed
  coordinates, m) with point data ``displacement`` and ``velocity`` (m, m/s;
  in ParaView, *Warp By Vector* on ``displacement`` shows the deformed
  shape), one file per snapshot of DIR/fields.h5 (every 0.01 s of a run);
* ``interface.pvd`` + ``interface_NNNN.vtu``: the contact pairs as vertices
  at their positions, at the same times, with ``slip`` (g_T, 2 tangential
  components, m), ``friction_force`` (A tau, N), ``pressure`` (Pa),
  ``state`` (0 open, 1 stick, 2 slip) and ``dissipation`` (accumulated
  frictional work, J), taken from results.h5 at the nearest sample;
* ``modes_stuck.vtu`` and ``modes_open.vtu``: every mode of both interface
  limits as point data ``mode_NN_<label>_<f> Hz`` (mass-normalised shapes).

Every file is written to a temporary name and renamed (io/atomic.py).
"""

from __future__ import annotations

from pathlib import Path
from xml.sax.saxutils import quoteattr

import meshio
import numpy as np

from ..config import load_config
from ..errors import InputError
from ..io import atomic_path, write_text
from ..model import build_model
from ..modes import solve_modes
from ..record import fields, results

#: modes of each interface limit written to modes_<limit>.vtu
VTK_MODES = 12
#: interface channels of results.h5 exported per pair
INTERFACE = {
    "slip": "contact/slip",
    "friction_force": "contact/friction_force",
    "pressure": "contact/pressure",
    "state": "contact/state",
    "dissipation": "contact/dissipation",
}


def _write_vtu(path: Path, mesh: meshio.Mesh) -> None:
    with atomic_path(path) as tmp:
        meshio.write(tmp, mesh, file_format="vtu")


def _pvd(path: Path, entries: list[tuple[float, str]]) -> None:
    rows = "\n".join(
        f'    <DataSet timestep="{t:.9g}" group="" part="0" file={quoteattr(f)}/>'
        for t, f in entries
    )
    write_text(
        path,
        '<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n  <Collection>\n'
        f"{rows}\n  </Collection>\n</VTKFile>\n",
    )


def export_vtk(run_dir: Path, out: Path | None = None, modes: int = VTK_MODES) -> list[Path]:
    """Write the VTU series, indexes and mode shapes of ``run_dir``; return the written paths."""
    run_dir = Path(run_dir)
    res, fpath = run_dir / "results.h5", run_dir / "fields.h5"
    for p in (run_dir / "config.toml", res, fpath):
        if not p.exists():
            raise InputError(str(p), "missing: not a slipdamp run directory (or an older one)")
    out = Path(out) if out is not None else run_dir / "export" / "vtk"
    out.mkdir(parents=True, exist_ok=True)
    cfg = load_config(run_dir / "config.toml")
    model = build_model(cfg)
    nodes = model.mesh.nodes
    cells = [("hexahedron", model.mesh.elements)]
    snap = fields.read(fpath)
    rec = results.read(res, ["time", *INTERFACE.values()])
    pairs_xyz = nodes[model.pairs.lower]
    vertices = [("vertex", np.arange(len(pairs_xyz))[:, None])]
    written: list[Path] = []
    beam, iface = [], []
    for k, t in enumerate(snap["time"]):
        name = f"beam_{k:04d}.vtu"
        _write_vtu(out / name, meshio.Mesh(nodes, cells, point_data={
            "displacement": snap["displacement"][k], "velocity": snap["velocity"][k]}))
        beam.append((float(t), name))
        written.append(out / name)
        if len(pairs_xyz):
            i = min(int(np.searchsorted(rec["time"], t - 1e-12)), len(rec["time"]) - 1)
            data = {key: np.asarray(rec[ds][i], dtype=float) for key, ds in INTERFACE.items()}
            name = f"interface_{k:04d}.vtu"
            _write_vtu(out / name, meshio.Mesh(pairs_xyz, vertices, point_data=data))
            iface.append((float(rec["time"][i]), name))
            written.append(out / name)
    _pvd(out / "beam.pvd", beam)
    written.append(out / "beam.pvd")
    if iface:
        _pvd(out / "interface.pvd", iface)
        written.append(out / "interface.pvd")
    for limit in ("stuck", "open") if model.pairs.n_pairs else ("stuck",):
        m = solve_modes(model, modes, limit)
        data = {
            f"mode_{j + 1:02d}_{lab}_{f:.1f}Hz": m.shapes[:, j].reshape(-1, 3)
            for j, (lab, f) in enumerate(zip(m.labels, m.frequencies_hz, strict=True))
        }
        _write_vtu(out / f"modes_{limit}.vtu", meshio.Mesh(nodes, cells, point_data=data))
        written.append(out / f"modes_{limit}.vtu")
    return written
