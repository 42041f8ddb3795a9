"""Figures: the model schematic and the mode-shape panels."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.figure import Figure

from slipdamp.config import case_config
from slipdamp.figures import (
    boundary_faces,
    mode_title,
    plot_mode_shapes,
    plot_model,
    realised_faces,
    save_figure,
)
from slipdamp.model import build_model
from slipdamp.modes import solve_modes

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
CASES = ("pristine", "transverse-20")


@pytest.fixture(scope="module", params=CASES)
def case(request):
    cfg = case_config(request.param)
    model = build_model(cfg)
    return request.param, cfg, model, solve_modes(model, 8)


def _check_files(stem):
    png, svg = stem.with_suffix(".png"), stem.with_suffix(".svg")
    data = png.read_bytes()
    assert data[:8] == PNG_MAGIC
    assert len(data) > 10_000
    text = svg.read_text()
    assert text.lstrip().startswith("<?xml") and "<svg" in text and text.rstrip().endswith("</svg>")
    assert svg.stat().st_size > 10_000
    # atomic write leaves no temporary files behind
    assert sorted(p.name for p in stem.parent.iterdir() if p.name.startswith(".")) == []


def _patches(fig, gid):
    return [p for ax in fig.axes for p in ax.patches if p.get_gid() == gid]


def test_schematic_files_and_labels(case, tmp_path):
    name, cfg, model, _ = case
    stem = tmp_path / f"model_{name}"
    fig = plot_model(cfg, model, path=stem.with_suffix(".png"), name=name)
    assert isinstance(fig, Figure)
    _check_files(stem)
    assert fig.axes
    for ax in fig.axes:
        assert ax.get_xlabel().strip() and ax.get_ylabel().strip()
        assert "mm" in ax.get_xlabel() and "mm" in ax.get_ylabel()
    assert name in fig.get_suptitle()
    # one clamp per view, layers drawn in the side view
    assert len(_patches(fig, "clamp")) == len(fig.axes)
    assert len(_patches(fig, "layer")) == len(cfg.geometry.layers_mm)


def test_schematic_draws_the_realised_debond(case):
    name, cfg, model, _ = case
    fig = plot_model(cfg, model)
    faces = _patches(fig, "realised-debond-face")
    expected = sum(r.n_faces for r in model.debonds)
    assert len(faces) == expected
    assert len(_patches(fig, "requested-debond")) == len(model.debonds)
    if name == "pristine":
        assert expected == 0 and not _patches(fig, "debond-side")
        return
    assert expected > 0
    assert all(p.get_hatch() for p in faces)
    # the hatched faces tile exactly the realised area, inside the requested rectangle
    area_mm2 = sum(p.get_width() * p.get_height() for p in faces)
    assert area_mm2 == pytest.approx(sum(r.realised_area for r in model.debonds) * 1e6)
    (x0, x1), (y0, y1) = (np.array(v) * 1e3 for v in (model.debonds[0].x_m, model.debonds[0].y_m))
    xs = [p.get_x() for p in faces] + [p.get_x() + p.get_width() for p in faces]
    ys = [p.get_y() for p in faces] + [p.get_y() + p.get_height() for p in faces]
    assert min(xs) == pytest.approx(x0) and max(xs) == pytest.approx(x1)
    assert min(ys) == pytest.approx(y0) and max(ys) == pytest.approx(y1)
    # side view: the debond sits on its interface and spans the realised x range
    (side,) = _patches(fig, "debond-side")
    z_iface = model.mesh.z[model.mesh.interface_k[model.debonds[0].interface - 1]] * 1e3
    assert side.get_y() < z_iface < side.get_y() + side.get_height()
    assert side.get_x() == pytest.approx(x0)
    assert side.get_x() + side.get_width() == pytest.approx(x1)
    # the area text reports both areas
    text = " ".join(t.get_text() for t in fig.texts)
    assert "requested 1800.0 mm²" in text and "realised 1800.0 mm²" in text


def test_realised_faces_match_the_debond_report():
    model = build_model(case_config("longitudinal-20"))
    (report,) = model.debonds
    mask = realised_faces(model.mesh, report)
    assert mask.sum() == report.n_faces
    face_area = np.outer(np.diff(model.mesh.x), np.diff(model.mesh.y))
    assert face_area[mask].sum() == pytest.approx(report.realised_area)


def test_mode_shape_figure(case, tmp_path):
    name, _, model, result = case
    stem = tmp_path / f"modes_{name}"
    labels = ("B1", "B2", "B3", "T1")
    fig = plot_mode_shapes(model, result, labels=labels, path=stem)
    _check_files(stem)
    panels = [ax for ax in fig.axes if hasattr(ax, "get_zlabel")]
    assert len(panels) == 4
    f = result.by_label()
    for ax, lab in zip(panels, labels, strict=True):
        title = ax.get_title()
        assert title == mode_title(lab, f[lab])
        assert lab in title and f"{f[lab]:.1f} Hz" in title
        for label in (ax.get_xlabel(), ax.get_ylabel(), ax.get_zlabel()):
            assert "mm" in label
    # the colour bar is the only other axes and is labelled
    (cbar,) = [ax for ax in fig.axes if ax not in panels]
    assert cbar.get_xlabel()


def test_missing_labels_are_skipped_with_a_note():
    cfg = case_config("pristine")
    model = build_model(cfg)
    result = solve_modes(model, 4)
    fig = plot_mode_shapes(model, result, labels=("B1", "Z7"))
    panels = [ax for ax in fig.axes if hasattr(ax, "get_zlabel")]
    assert [ax.get_title().split()[0] for ax in panels] == ["B1"]
    assert any("Z7" in t.get_text() for t in fig.texts)


def test_deformed_shape_is_drawn_to_scale():
    model = build_model(case_config("pristine"))
    result = solve_modes(model, 2)
    u = result.shapes[:, 0].reshape(-1, 3)
    tip_mm = 100.0
    s = tip_mm * 1e-3 / float(np.abs(u[:, 2]).max())
    fig = plot_mode_shapes(model, result, labels=("B1",), scale=s)
    (ax,) = [a for a in fig.axes if hasattr(a, "get_zlabel")]
    (poly,) = [c for c in ax.collections if type(c).__name__ == "Poly3DCollection"]
    assert len(poly.get_facecolor()) == len(boundary_faces(model.mesh))
    # the 100-mm tip deflection (plus the 6-mm thickness) sets the drawn z range
    zlo, zhi = ax.get_zlim()
    assert tip_mm < zhi - zlo < 1.1 * (tip_mm + 6.0)
    assert "100 mm" in " ".join(t.get_text() for t in ax.texts)


def test_boundary_faces_exclude_debond_faces():
    pristine = build_model(case_config("pristine")).mesh
    debonded = build_model(case_config("transverse-20")).mesh
    nx, ny, nz = pristine.shape
    n_outer = 2 * (nx * ny + nx * nz + ny * nz)
    assert len(boundary_faces(pristine)) == n_outer
    # duplicated nodes create free faces inside the beam; they are not drawn
    assert len(boundary_faces(debonded)) == n_outer


def test_save_figure_is_atomic_and_replaces(tmp_path):
    fig = Figure(figsize=(2, 2))
    fig.add_subplot().plot([0, 1], [0, 1])
    out = save_figure(fig, tmp_path / "sub" / "f.svg")
    assert [p.name for p in out] == ["f.png", "f.svg"]
    first = out[0].read_bytes()
    save_figure(fig, tmp_path / "sub" / "f")
    assert out[0].read_bytes()[:8] == PNG_MAGIC and len(first) > 0
    assert sorted(p.name for p in (tmp_path / "sub").iterdir()) == ["f.png", "f.svg"]
