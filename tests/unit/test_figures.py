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


# --- figures that show their effect: labels, study FRF zooms, loop notes, damping marks ---

from slipdamp.analysis.harmonics import LOOP_COHERENCE_MIN  # noqa: E402
from slipdamp.figures.analysis import frf_figure, hysteresis_figure, loop_note  # noqa: E402
from slipdamp.figures.backbone import amplitude_maps, backbone_figure  # noqa: E402
from slipdamp.figures.damping import NEGATIVE_NOTE, modal_damping_figure  # noqa: E402
from slipdamp.figures.labels import boxes_overlap, stagger_rows  # noqa: E402
from slipdamp.figures.study import frf_zoom_figure, study_damping_figure  # noqa: E402

#: the quick transverse-20 stuck limits (Hz): B3 and T1 4.7 % apart
MODES_HZ = {"B1": 54.2, "B2": 339.3, "B3": 949.1, "T1": 906.4}


def _synthetic_frf(f, modes, zeta=0.01, scale=1.0):
    """A sum of single-dof receptances (m/N), one per mode."""
    h = np.zeros_like(f, dtype=complex)
    for fm in modes.values():
        h += 1e-3 * scale / ((fm**2 - f**2) + 2j * zeta * fm * f)
    return h


def test_stagger_rows_disjoint_and_fewest():
    rng = np.random.default_rng(3)
    lo = rng.uniform(0, 100, 60)
    iv = [(a, a + w) for a, w in zip(lo, rng.uniform(1, 15, 60), strict=True)]
    gap = 0.7
    rows = stagger_rows(iv, gap)
    for r in set(rows):
        mine = sorted(iv[i] for i in range(len(iv)) if rows[i] == r)
        assert all(a[1] + gap <= b[0] for a, b in zip(mine, mine[1:], strict=False))
    # greedy by left edge is optimal for intervals: rows = the largest number of
    # (gap-widened) intervals over one point
    depth = max(sum(a <= x < b + gap for a, b in iv) for x, _ in iv)
    assert max(rows) + 1 == depth


def _text_nodes(fig):
    return [t for ax in fig.axes for t in ax.texts]


def test_frf_labels_never_overlap():
    f = np.geomspace(5, 2000, 3000)
    # peaks 1.2 % apart: their labels at one height would print on top of each other
    peaks = {"B1": 54.2, "B2": 339.3, "T1": 937.0, "B3": 949.1}
    fig = frf_figure(f, _synthetic_frf(f, peaks), peaks, MODES_HZ)
    (ax,) = fig.axes
    labels = [t for t in ax.texts if t.get_text().split()[0] in peaks]
    assert len(labels) == 4
    assert boxes_overlap(labels) == []
    b3, t1 = (next(t for t in labels if t.get_text().startswith(k)) for k in ("B3", "T1"))
    assert b3.xyann[1] != t1.xyann[1]  # staggered, not just shifted
    # the data stay below the label rows: every label's box above the curve's top
    fig.draw_without_rendering()
    y_top = ax.transData.transform((1.0, np.abs(_synthetic_frf(f, peaks)).max()))[1]
    assert min(t.get_window_extent().y0 for t in labels) > y_top


@pytest.mark.slow
def test_study_frf_zooms_and_differences():
    f = np.geomspace(5, 2000, 6000)
    curves = {"pristine": (f, _synthetic_frf(f, MODES_HZ))}
    peaks = {"pristine": dict(MODES_HZ)}
    for mu, s in ((0.1, 0.99), (0.5, 0.995), (1.5, 0.998)):
        shifted = {k: v * s for k, v in MODES_HZ.items()}
        curves[f"mu={mu}"] = (f, _synthetic_frf(f, shifted, zeta=0.01 + 0.01 * mu))
        peaks[f"mu={mu}"] = shifted
    fig = frf_zoom_figure(curves, peaks, MODES_HZ, "pristine", "COF", "contact.mu")
    zooms = [ax for ax in fig.axes if ax.get_title()[:2] in MODES_HZ]
    assert [ax.get_title()[:2] for ax in zooms] == list(MODES_HZ)
    for ax, m in zip(zooms, MODES_HZ, strict=True):
        lo, hi = ax.get_xlim()
        # each zoom holds every case's peak of its mode and is narrow (a few per cent)
        assert all(lo < p[m] < hi for p in peaks.values())
        assert hi / lo < 1.1
        assert len(ax.get_lines()) >= len(curves)
        assert "Hz" in ax.get_xlabel() or ax.get_xlabel() == ""
    # the difference panels: 20 log10(|H| / |H_ref|) of each case, 0 for none drawn
    diffs = [ax for ax in fig.axes if "dB" in ax.get_ylabel()]
    assert diffs
    line = diffs[0].get_lines()[0]
    fx, dy = line.get_data()
    want = 20 * np.log10(np.abs(np.interp(fx, f, np.abs(curves["mu=0.1"][1])))
                         / np.interp(fx, f, np.abs(curves["pristine"][1])))
    np.testing.assert_allclose(dy, want, rtol=1e-12, atol=1e-12)
    labels = [t for ax in fig.axes for t in ax.texts if t.get_text() in MODES_HZ]
    assert len(labels) == 4 and boxes_overlap(labels) == []
    for ax in fig.axes:
        assert ax.get_ylabel() == "" or "(" in ax.get_ylabel()  # units
    # differences to the first damaged case: the reference drops out of them
    fig = frf_zoom_figure(curves, peaks, MODES_HZ, "pristine", "COF", "contact.mu",
                          base="mu=0.1")
    diffs = [ax for ax in fig.axes if "dB" in ax.get_ylabel()]
    assert "mu=0.1" in diffs[0].get_ylabel() and "mu=0.1" in fig.get_suptitle()
    lines = diffs[0].get_lines()
    assert len(lines) == 3  # mu=0.5, mu=1.5 and the zero line
    fx, dy = lines[0].get_data()
    want = 20 * np.log10(np.interp(fx, f, np.abs(curves["mu=0.5"][1]))
                         / np.interp(fx, f, np.abs(curves["mu=0.1"][1])))
    np.testing.assert_allclose(dy, want, rtol=1e-12, atol=1e-12)


def _loops(kind, n=4000, fs=1000.0):
    """(g, F) of one band: a clean loop (one fixed phase between F and g, an amplitude
    envelope) or a cloud (two tones with opposite phase relations)."""
    t = np.arange(n) / fs
    if kind == "clean":
        env = np.exp(-(((t - 2.0) / 0.8) ** 2))
        g = 1e-8 * env * np.sin(2 * np.pi * 50 * t)
        F = 1e-3 * env * np.sin(2 * np.pi * 50 * t + 0.6)
    else:
        g = 1e-8 * (np.sin(2 * np.pi * 50 * t) + np.sin(2 * np.pi * 52 * t))
        F = 1e-3 * (np.sin(2 * np.pi * 50 * t + 0.6) + np.sin(2 * np.pi * 52 * t + 0.6 + 2.5))
    return g, F


def test_loop_note_for_a_cloud_and_not_for_a_clean_loop():
    gc, Fc = _loops("clean")
    gs, Fs = _loops("cloud")
    assert loop_note(gc, Fc) is None
    note = loop_note(gs, Fs)
    # two equal tones whose phases differ by 2.5 rad: kappa = cos^2(1.25) = 0.0995
    assert note is not None and "no closed loop" in note and "0.10" in note
    g = np.stack([gc, gs])
    F = np.stack([Fc, Fs])
    fig = hysteresis_figure((g, F), (g, F), [[45, 55], [95, 105]], [1e-9, 2e-9], [3e-9, 4e-9],
                            pair_label="pair 16", pair_where="pair at x 150, y 10 mm",
                            region_where="region: 40 pairs")
    axes = np.array(fig.axes).reshape(2, 2)
    for row, name in ((0, "pair 16"), (1, "region")):
        for n in (0, 1):
            title = axes[row, n].get_title()
            assert title.startswith(f"{name}, n = {n + 1}")
        assert [t.get_gid() for t in axes[row, 0].texts] == []
        assert [t.get_gid() for t in axes[row, 1].texts] == ["loop-note"]
    assert "150" in axes[0, 0].get_ylabel() and "40 pairs" in axes[1, 0].get_ylabel()
    assert LOOP_COHERENCE_MIN < 1


def _negative_markers(fig):
    return [ln for ax in fig.axes for ln in ax.get_lines() if ln.get_gid() == "negative"]


def _note_text(fig):
    return " ".join(t.get_text() for ax in fig.axes for t in ax.texts if t.get_gid() == "note")


def test_modal_damping_marks_negative_and_left_out_modes():
    reason = "no energy peak at least 5 periods (0.0922 s) from the record's ends"
    fig = modal_damping_figure(["B2", "T1", "B3"], [339.0, 905.0, 948.0],
                               [1.3e-4, -6.9e-5, -1.8e-4], [0.1, 0.01, 0.01],
                               [2.8, 0.02, 0.01], left_out={"B1": reason, "L1": "x"})
    neg = _negative_markers(fig)
    assert sorted(float(ln.get_ydata()[0]) for ln in neg) == pytest.approx([-0.018, -0.0069])
    assert any(p.get_gid() == "negative-band" for ax in fig.axes for p in ax.patches)
    text = _note_text(fig).replace("\n", " ").replace("   ", " ")
    assert "ζ < 0" in text and f"B1 left out: {reason}" in text and "L1" in text
    # the mode labels never overlap, even for two modes at one point
    fig2 = modal_damping_figure(["T1", "B3"], [905.0, 906.0], [1e-4, 1e-4], [0.01, 0.02],
                                [0.1])
    labels = [t for ax in fig2.axes for t in ax.texts if t.get_gid() == "mode-label"]
    assert len(labels) == 2 and boxes_overlap(labels) == []
    # nothing negative, nothing left out: no note, no marks
    fig = modal_damping_figure(["B2"], [339.0], [1.3e-4], [0.1], [2.8])
    assert _negative_markers(fig) == [] and _note_text(fig) == ""
    assert NEGATIVE_NOTE.startswith("ζ < 0")


def test_study_damping_marks_negative_and_left_out_modes():
    mu = [0.1, 0.3, 0.5, 1.5]
    zeta = [{"B2": 1.3e-4, "B3": -1.8e-4, "T1": -6.9e-5}, {"B2": 1.3e-4, "B3": -8.8e-5,
            "T1": -1.9e-5}, {"B2": 1.3e-4, "B3": 5e-6, "T1": 3e-5}, {"B2": 1.4e-4, "B3": 4e-4,
            "T1": 2.8e-4}]
    why = [{"B1": "no energy peak"}] * 4
    fig = study_damping_figure([f"mu={m}" for m in mu], zeta, why, "COF", x=mu,
                               parameter="contact.mu")
    assert len(_negative_markers(fig)) == 2  # one marker line each for B3 and T1
    n_neg = sum(len(ln.get_ydata()) for ln in _negative_markers(fig))
    assert n_neg == 4
    text = _note_text(fig).replace("\n", " ")
    assert "B1 left out (every case): no energy peak" in text and "ζ < 0" in text
    (ax,) = [a for a in fig.axes if a.get_gid() != "note"]
    assert any("B1" in t.get_text() for t in ax.get_legend().get_texts())
    assert ax.get_yscale() == "linear" and ax.get_ylim()[0] < -0.018
    assert "(-)" in ax.get_xlabel() and "(%)" in ax.get_ylabel()


def test_backbone_against_tip_displacement_with_modal_axis():
    a = np.geomspace(1e-5, 1e-2, 12)
    tip = 1e3 * a * 0.31 * (1 + 0.05 * np.log10(a / 1e-5))  # mm, rising with a
    fwd, inv = amplitude_maps(tip, a)
    np.testing.assert_allclose(fwd(tip), a, rtol=1e-12)
    np.testing.assert_allclose(inv(fwd(np.geomspace(1e-4, 1e2, 9))), np.geomspace(1e-4, 1e2, 9),
                               rtol=1e-12)
    assert np.all(np.diff(fwd(np.geomspace(1e-4, 1e2, 50))) > 0)
    fig = backbone_figure(a, 50 - a, 0.01 * np.ones_like(a), np.ones_like(a, bool),
                          {"stuck": 50.0, "open": 48.0}, "B1", tip_amplitude_mm=tip)
    main = [ax for ax in fig.axes if ax.get_xlabel().startswith("tip")]
    assert len(main) == 2 and all("mm" in ax.get_xlabel() for ax in main)
    np.testing.assert_allclose(main[0].get_lines()[0].get_xdata(), tip)
    tops = [c for ax in main for c in ax.child_axes if "modal amplitude" in c.get_xlabel()]
    assert len(tops) == 2
    # a non-monotone tip amplitude falls back to the proportional map
    fwd, inv = amplitude_maps(tip[::-1].copy(), a)
    np.testing.assert_allclose(inv(fwd(tip)), tip, rtol=1e-12)


def test_study_axis_units():
    from slipdamp.figures.study import energy_unit, parameter_label

    assert parameter_label("contact.mu") == "contact.mu (-)"
    assert parameter_label("contact.clamping_pressure_mpa") == "contact.clamping_pressure_mpa (MPa)"
    assert parameter_label("excitation.amplitude_n") == "excitation.amplitude_n (N)"
    assert parameter_label("solver.rayleigh_alpha_per_s") == "solver.rayleigh_alpha_per_s (1/s)"
    assert energy_unit(7.4e-6) == ("µJ", 1e-6) and energy_unit(0.02) == ("mJ", 1e-3)
    assert energy_unit(3e-12) == ("nJ", 1e-9)


def test_top_labels_stay_inside_the_axes():
    from slipdamp.figures.labels import place_top_labels

    fig = Figure(figsize=(4, 3), layout="constrained")
    ax = fig.add_subplot()
    ax.plot([0, 10], [0, 1])
    ax.set_xlim(0, 10)
    labels = place_top_labels(ax, [0.5, 0.6, 9.8], ["a long label", "another one", "edge"])
    fig.draw_without_rendering()
    box = ax.get_window_extent()
    assert boxes_overlap(labels) == []
    assert all(box.x0 <= t.get_window_extent().x0 and t.get_window_extent().x1 <= box.x1
               for t in labels)


def test_nse_panel_shows_per_cent_differences():
    from slipdamp.figures.analysis import eta_figure

    nse = {"mu=0.1": 1.0070, "mu=0.9": 1.0063, "mu=1.5": 1.0057}
    fig = eta_figure({k: np.full(6, 0.01) for k in nse}, nse)
    ax2 = fig.axes[1]
    lo, hi = ax2.get_ylim()
    # the axis holds 1 and the values, and is not stretched down to 0 as bars would be
    assert lo < 1.0 < 1.0057 and 1.0070 < hi and hi - lo < 0.02
    assert [t.get_text() for t in ax2.get_xticklabels()] == list(nse)
