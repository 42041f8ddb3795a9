"""slipdamp identify and compare end to end: a simulated test read back as a measured one,
stepped-sine files, and every kind of bad input (one line, exit 2, nothing written)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from slipdamp.cli import main

FS, F0 = 2000.0, 40.0
ALPHA, BETA = 20.0, 2.0e-7  # Rayleigh damping of the simulated free decay (1/s, s)


def _decay_csv(path, t=None, x=None, header="time_s,tip_m"):
    if t is None:
        t = np.arange(int(10 * FS)) / FS
    if x is None:
        x = 1e-3 * np.exp(-0.01 * 2 * np.pi * F0 * t) * np.cos(2 * np.pi * F0 * t)
    rows = "\n".join(f"{a:.17g},{b:.17g}" for a, b in zip(t, x, strict=True))
    path.write_text(f"{header}\n{rows}\n")
    return path


def _frf_csv(path, zeta, force_n, f=None):
    f = np.linspace(35, 45, 201) if f is None else f
    W, w = 2 * np.pi * f, 2 * np.pi * F0
    H = 2.0 / (w**2 - W**2 + 2j * zeta * w * W)
    rows = "\n".join(f"{a:.17g},{h.real:.17g},{h.imag:.17g}" for a, h in zip(f, H, strict=True))
    path.write_text(f"frequency_hz,re_m_n,im_m_n\n{rows}\n")
    return path


def _refused(capsys, argv, out, where):
    capsys.readouterr()
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error:"), err
    assert where in err[0], err[0]
    assert not out.exists()


@pytest.mark.slow
def test_a_simulated_free_decay_exported_to_uff_reads_back_as_the_runs_ring_down(tmp_path,
                                                                                capsys):
    """The small Rayleigh-damped pristine beam released in B1: identify on the exported
    UFF agrees with the run's own ring-down (0.1 % frequency, 3 % damping) and with
    alpha / (2 w) + beta w / 2 (3 %)."""
    run = tmp_path / "fd"
    sets = ["geometry.length_mm=100", "mesh.nx=20", "mesh.ny=2",
            "excitation.point_mm=[100,30,6]", f"solver.rayleigh_alpha_per_s={ALPHA}",
            f"solver.rayleigh_beta_s={BETA}", "solver.kind=reduced",
            "excitation.kind=free_decay", "excitation.mode=B1",
            "excitation.initial_amplitude_mm=0.2", "excitation.duration_s=0.08",
            "excitation.f_end_hz=3000"]
    argv = ["run", "--case", "pristine", "--out", str(run), "--no-figures"]
    for s in sets:
        argv += ["--set", s]
    assert main(argv) == 0
    assert main(["export", "uff", str(run)]) == 0
    out = tmp_path / "id"
    assert main(["identify", "ring-down", str(run / "export" / "fd.uff"), "--mode", "B1",
                 "--out", str(out)]) == 0
    b = json.loads((out / "backbone.json").read_text())
    own = json.loads((run / "analysis.json").read_text())["ring_down"]
    assert b["method"] == "ring-down" and b["mode"] == "B1" and len(b["amplitude_mm"]) >= 2
    assert b["channel"] == "load-point displacement"
    f_run = np.interp(b["amplitude_mm"], own["amplitude_mm"][::-1], own["frequency_hz"][::-1])
    z_run = np.interp(b["amplitude_mm"], own["amplitude_mm"][::-1], own["damping_ratio"][::-1])
    np.testing.assert_allclose(b["frequency_hz"], f_run, rtol=1e-3)
    np.testing.assert_allclose(b["damping_ratio"], z_run, rtol=0.03)
    w = 2 * math.pi * np.asarray(b["frequency_hz"])
    np.testing.assert_allclose(b["damping_ratio"], ALPHA / (2 * w) + BETA * w / 2, rtol=0.03)
    assert (out / "backbone.csv").read_text().startswith("amplitude_mm,frequency_hz")
    assert (out / "backbone.png").stat().st_size > 0
    # the run directory itself reads the same way
    out2 = tmp_path / "id2"
    assert main(["identify", "ring-down", str(run), "--out", str(out2)]) == 0
    b2 = json.loads((out2 / "backbone.json").read_text())
    np.testing.assert_allclose(b2["damping_ratio"], b["damping_ratio"], rtol=1e-3)
    capsys.readouterr()


def test_stepped_sine_and_compare(tmp_path, capsys):
    files = [str(_frf_csv(tmp_path / f"l{i}.csv", 0.01, F)) for i, F in enumerate((0.05, 0.2))]
    out = tmp_path / "ss"
    assert main(["identify", "stepped-sine", *files, "--force-n", "0.05,0.2", "--mode", "B1",
                 "--out", str(out)]) == 0
    b = json.loads((out / "backbone.json").read_text())
    np.testing.assert_allclose(b["damping_ratio"], 0.01, rtol=1e-3)  # linear: constant
    np.testing.assert_allclose(b["frequency_hz"], F0, rtol=1e-5)
    # amplitude at phase resonance: A F / (2 zeta w^2)
    w = 2 * math.pi * F0
    np.testing.assert_allclose(b["amplitude_mm"], [1e3 * 2.0 * F / (2 * 0.01 * w**2)
                                                   for F in (0.05, 0.2)], rtol=1e-3)
    rd = tmp_path / "rd"
    assert main(["identify", "ring-down", str(_decay_csv(tmp_path / "d.csv")), "--out",
                 str(rd)]) == 0
    cmp = tmp_path / "cmp"
    assert main(["compare", str(rd / "backbone.json"), str(rd / "backbone.json"),
                 str(out / "backbone.json"), "--out", str(cmp)]) == 0
    c = json.loads((cmp / "compare.json").read_text())
    same, other = c["differences"]
    assert same["max_abs_frequency_difference"] == 0 and same["max_abs_damping_difference"] == 0
    # two identifications of one linear mode (zeta 1 %, oscillating at 40 Hz in both files)
    # where their amplitudes meet (0.08 to 0.3 mm)
    assert other["max_abs_frequency_difference"] < 1e-4
    assert other["max_abs_damping_difference"] < 0.005  # measured 1.0e-3
    assert (cmp / "compare.png").is_file()
    capsys.readouterr()


def test_bad_input_one_line_exit_2_nothing_written(tmp_path, capsys):
    pyuff = pytest.importorskip("pyuff")
    out = tmp_path / "never"
    good = _decay_csv(tmp_path / "good.csv")
    t = np.arange(int(10 * FS)) / FS
    x = 1e-3 * np.exp(-0.01 * 2 * np.pi * F0 * t) * np.cos(2 * np.pi * F0 * t)
    junk = tmp_path / "junk.dat"
    junk.write_bytes(b"\x00\x01\x02binary")
    nodes = tmp_path / "nodes.uff"
    pyuff.UFF(str(nodes)).write_sets([pyuff.prepare_15(node_nums=[1], def_cs=[0], disp_cs=[0],
                                                       color=[0], x=[0.0], y=[0.0], z=[0.0])],
                                     mode="add")
    nan = x.copy()
    nan[100] = np.nan
    uneven = t + 2e-4 * np.sin(7 * t)
    cases = [
        (["ring-down", str(junk)], str(junk)),
        (["ring-down", str(nodes)], str(nodes)),
        (["ring-down", str(good), "--channel", "tip_velocity_m_s"], "--channel"),
        (["ring-down", str(good), "--channel", "3"], "--channel"),
        (["ring-down", str(_decay_csv(tmp_path / "nan.csv", x=nan))], "nan.csv"),
        (["ring-down", str(_decay_csv(tmp_path / "uns.csv", t=t[::-1].copy()))], "uns.csv"),
        (["ring-down", str(_decay_csv(tmp_path / "une.csv", t=uneven))], "une.csv"),
        (["ring-down", str(_decay_csv(tmp_path / "short.csv", t=t[:60], x=x[:60]))],
         "short.csv"),
        (["ring-down", str(good), "--band", "30:1500"], "--band"),
        (["ring-down", str(good), "--band", "50:30"], "--band"),
        (["ring-down", str(_decay_csv(tmp_path / "flat.csv",
                                      x=np.cos(2 * np.pi * F0 * t)))], "flat.csv"),
        (["stepped-sine", str(_frf_csv(tmp_path / "a.csv", 0.01, 1.0)),
          str(_frf_csv(tmp_path / "b.csv", 0.01, 2.0)), "--force-n", "1,2,3"], "--force-n"),
        (["stepped-sine", str(tmp_path / "a.csv"), str(tmp_path / "b.csv"), "--force-n",
          "1,-2"], "--force-n"),
        (["stepped-sine", str(_frf_csv(tmp_path / "c.csv", 0.01, 1.0, f=np.linspace(50, 60, 50))),
          str(_frf_csv(tmp_path / "e.csv", 0.01, 2.0, f=np.linspace(50, 60, 50))),
          "--force-n", "1,2"], "c.csv"),
        (["ring-down", str(tmp_path / "missing.uff")], "missing.uff"),
    ]
    for args, where in cases:
        _refused(capsys, ["identify", *args, "--out", str(out)], out, where)
    _refused(capsys, ["compare", str(good), "--out", str(out)], out, "good.csv")
