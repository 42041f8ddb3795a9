"""``slipdamp hbm``: the forced response of the 100-mm test beam by harmonic balance.

The beam of tests/helpers.py with a 20-mm debond (9 contact pairs, a third of
helpers.DEBOND's: Hill's eigenproblem grows as the cube of the coordinates)
held shut by 0.01 MPa, and a little Rayleigh damping.  At forces of 0.1 and
1 mN the pairs stick (their tangential motion stays far below the 10-nm
elastic slip), so the response is the linear one of the system linearised
with the pairs stuck: it peaks at the stuck B1, as high as
|(K_T - w^2 M + i w C)^-1 F|.  Harmonics 0..1 keep the quick tests quick (the
stuck response has no higher harmonic); the slow one uses the default 0..3
at a force that makes the pairs slip.
"""

from __future__ import annotations

import io
import json

import numpy as np
import pytest
from helpers import SHORT, cli_sets
from scipy.optimize import minimize_scalar

from slipdamp import cli
from slipdamp.cli import main
from slipdamp.config import case_config
from slipdamp.jobs import hbm as job
from slipdamp.model import build_model
from slipdamp.nonlinear import continuation, fe
from slipdamp.record import analysis_file

OVERRIDES = [
    *SHORT,
    "debond=[{interface=1, x_mm=[30,50], y_mm=[0,30]}]",
    "contact.clamping_pressure_mpa=0.01",
    "solver.rayleigh_alpha_per_s=30",  # zeta = 0.5 % at B1 (490 Hz)
]
BASE = ["hbm", "--case", "pristine", *cli_sets(OVERRIDES)]
BAND = (485.0, 495.0)
FORCES = [1e-4, 1e-3]  # N, stuck
#: coarser than the defaults (fewer points, a quicker test): the stuck response is
#: linear, and its peak is located along the branch whatever the spacing
POINTS_PER_PEAK = 4
MAX_STEP = 0.2

KEYS = {
    "force_n", "frequency_hz", "tip_amplitude_mm", "stable", "folds_hz", "harmonics",
    "receptance_mm_per_n", "peaks", "phase_resonances", "linear_references", "max_step",
    "points_per_peak",
    "cutoff_hz", "case", "config_hash", "wall_time_s",
}


@pytest.fixture(scope="module")
def reduced():
    """The reduced system of the test beam, its stuck tangent and stuck B1 (Hz)."""
    cfg = case_config("pristine", OVERRIDES)
    model = build_model(cfg)
    r = fe.fe_system(cfg, model, references=False)
    _, _, KT = r.system.static_equilibrium()
    assert fe.stuck_mode_labels(r, model)[0] == "B1"
    return r, KT, float(r.system.stuck_modes().omega[0]) / (2 * np.pi)


def linear_tip_mm(r, KT, f_hz, F):
    """|(K_T - w^2 M + i w C)^-1 F e_load| at the load coordinate (mm)."""
    s = r.system
    e = np.zeros(s.n)
    e[r.load_index] = F
    out = []
    for w in 2 * np.pi * np.atleast_1d(f_hz):
        out.append(abs(np.linalg.solve(KT - w * w * s.M + 1j * w * s.C, e)[r.load_index]))
    return 1e3 * np.array(out)


@pytest.fixture(scope="module")
def stuck_run(tmp_path_factory, reduced):
    """One ``hbm`` run at the two stuck forces, with a sweep FRF (the linear one) overlaid."""
    r, KT, _ = reduced
    tmp = tmp_path_factory.mktemp("hbm")
    sweep = tmp / "sweep"
    sweep.mkdir()
    f = np.linspace(300.0, 700.0, 801)
    H = 1e-3 * linear_tip_mm(r, KT, f, 1.0).astype(complex)
    analysis_file.write(sweep / "analysis.h5", {"frf/frequency": f, "frf/H": H})
    out = tmp / "out"
    args = [*BASE, "--frequency-hz", f"{BAND[0]:g},{BAND[1]:g}",
            "--amplitude-n", ",".join(f"{F:g}" for F in FORCES), "--harmonics", "1",
            "--points-per-peak", f"{POINTS_PER_PEAK:g}", "--max-step", f"{MAX_STEP:g}",
            "--run", str(sweep), "--out", str(out)]
    return main(args), out, sweep


def test_the_parser_spells_the_sources_defaults():
    assert cli.HBM_HARMONICS == job.DEFAULT_HARMONICS
    assert cli.HBM_CUTOFF_HZ == fe.DEFAULT_CUTOFF_HZ
    assert cli.HBM_MAX_STEP == continuation.DEFAULT_MAX_STEP
    assert cli.HBM_POINTS_PER_PEAK == continuation.DEFAULT_POINTS_PER_PEAK


def test_frf_json_keys_shapes_and_figure(stuck_run, capsys):
    status, out, sweep = stuck_run
    assert status == 0
    d = json.loads((out / "frf.json").read_text())
    assert KEYS <= set(d)
    assert d["force_n"] == FORCES and d["harmonics"] == [0, 1] and d["case"] == "pristine"
    assert d["cutoff_hz"] == fe.DEFAULT_CUTOFF_HZ and d["wall_time_s"] > 0
    assert isinstance(d["config_hash"], str) and d["config_hash"]
    assert d["sweep_run"] == str(sweep) and all(d["complete"])
    assert list(d["stuck_modes_hz"]) == ["B1"]
    for k in ("frequency_hz", "tip_amplitude_mm", "stable", "folds_hz"):
        assert isinstance(d[k], list) and len(d[k]) == len(FORCES), k
    for f, a, s in zip(d["frequency_hz"], d["tip_amplitude_mm"], d["stable"], strict=True):
        assert len(f) == len(a) == len(s) > 10
        assert f[0] == pytest.approx(BAND[0]) and f[-1] >= BAND[1]
        assert all(isinstance(v, bool) for v in s)
    assert (out / "frf.png").stat().st_size > 0


def test_stuck_response_peaks_at_the_stuck_b1_as_high_as_the_linear_one(stuck_run, reduced):
    r, KT, b1 = reduced
    d = json.loads((stuck_run[1] / "frf.json").read_text())
    assert d["stuck_modes_hz"]["B1"] == pytest.approx(b1, rel=1e-9)
    assert d["max_step"] == MAX_STEP and d["points_per_peak"] == POINTS_PER_PEAK
    # the peak of the linear stuck receptance, by golden-section search
    res = minimize_scalar(lambda f: -linear_tip_mm(r, KT, f, 1.0)[0], bounds=BAND,
                          method="bounded", options={"xatol": 1e-7})
    f_peak, r_peak = float(res.x), float(-res.fun)
    refs = d["linear_references"]
    f_ref = np.array(refs["frequency_hz"])
    assert f_ref[0] == pytest.approx(BAND[0]) and f_ref[-1] == pytest.approx(BAND[1])
    # the stuck reference is the linear stuck receptance (the first-order modes against
    # direct solves: measured 1e-12)
    sample = f_ref[::97]
    assert np.allclose(np.array(refs["stuck_mm_per_n"])[::97], linear_tip_mm(r, KT, sample, 1.0),
                       rtol=1e-8)
    # the open one is the system without its pairs: B1 lower and higher (no friction here,
    # only the pairs' stiffness missing)
    open_ = np.array(refs["open_mm_per_n"])
    assert f_ref[np.argmax(open_)] < f_peak or open_.max() < r_peak
    for F, f, tip, rec, stable, folds, peaks in zip(
            d["force_n"], d["frequency_hz"], d["tip_amplitude_mm"], d["receptance_mm_per_n"],
            d["stable"], d["folds_hz"], d["peaks"], strict=True):
        f, tip, rec = np.array(f), np.array(tip), np.array(rec)
        np.testing.assert_allclose(rec, tip / F, rtol=1e-12)
        # every point is the linear stuck response at its frequency (the HB solution of a
        # linear system, solved to a relative residual of 1e-9)
        assert np.allclose(tip, linear_tip_mm(r, KT, f, F), rtol=1e-6)
        # one located peak: the linear one, in frequency (hbm.PEAK_TOLERANCE) and height
        # (to the solves' 1e-6 above; measured 1.4e-8)
        (pk,) = peaks
        assert pk["frequency_hz"] == pytest.approx(f_peak, rel=1e-6)
        assert pk["receptance_mm_per_n"] == pytest.approx(r_peak, rel=1e-6)
        assert pk["tip_amplitude_mm"] == pytest.approx(F * r_peak, rel=1e-6)
        assert pk["stable"] is True and tip.max() == pytest.approx(pk["tip_amplitude_mm"])
        assert abs(f_peak / b1 - 1) < 0.005
        assert all(stable) and folds == []


def test_progress_and_files_are_printed(tmp_path, capsys):
    out = tmp_path / "o"
    args = [*BASE, "--frequency-hz", "495,485", "--amplitude-n", "1e-4", "--harmonics", "1",
            "--points-per-peak", "4",
            "--no-figure", "--out", str(out)]
    assert main(args) == 0
    printed = capsys.readouterr().out
    assert "stuck modes in 485..495 Hz: B1" in printed
    assert "F = 0.0001 N: " in printed and " points, peak " in printed and "all stable" in printed
    assert f"wrote {out / 'frf.json'}" in printed and not (out / "frf.png").exists()
    d = json.loads((out / "frf.json").read_text())
    f = d["frequency_hz"][0]
    assert f[0] == pytest.approx(495.0) and f[-1] <= 485.0  # downwards


def test_a_failed_curve_is_reported_the_others_written(tmp_path, capsys, monkeypatch):
    real = job.hbm_frf

    def failing(system, force, *args, **kw):
        if force.max() > 1.5e-4:
            raise RuntimeError("hbm_frf: continuation stalled at 3080 rad/s")
        return real(system, force, *args, **kw)

    monkeypatch.setattr(job, "hbm_frf", failing)
    out = tmp_path / "o"
    args = [*BASE, "--frequency-hz", "485,495", "--amplitude-n", "1e-4,2e-4", "--harmonics",
            "1", "--points-per-peak", "4", "--out", str(out)]
    assert main(args) == 1
    captured = capsys.readouterr()
    assert "F = 0.0002 N: FAILED: hbm_frf: continuation stalled" in captured.out
    err = captured.err.strip().splitlines()
    assert err[0].startswith("error: hbm: F = 0.0002 N: hbm_frf: continuation stalled at")
    d = json.loads((out / "frf.json").read_text())
    assert d["force_n"] == [1e-4, 2e-4] and d["error"][0] is None and "stalled" in d["error"][1]
    assert len(d["frequency_hz"][0]) > 10 and d["frequency_hz"][1] == []
    assert d["complete"] == [True, False] and (out / "frf.png").stat().st_size > 0


def test_progress_line_in_a_log():
    stream = io.StringIO()
    line = job.ProgressLine(stream, log_interval_s=0.0)
    line.point(0.5, 12, 53.21)
    assert stream.getvalue() == "F = 0.5 N: 12 points, 53.210 Hz\n"


@pytest.mark.slow
def test_micro_slip_lowers_and_damps_the_peak(tmp_path, reduced):
    """The default harmonics 0..3 at 30 mN: the pairs slip, the peak falls below the stuck
    B1 and below the linear response (friction damping)."""
    r, KT, b1 = reduced
    out = tmp_path / "slip"
    args = [*BASE, "--frequency-hz", "480,500", "--amplitude-n", "0.03", "--no-figure",
            "--out", str(out)]
    assert main(args) == 0
    d = json.loads((out / "frf.json").read_text())
    assert d["harmonics"] == [0, 1, 2, 3]
    f, tip = np.array(d["frequency_hz"][0]), np.array(d["tip_amplitude_mm"][0])
    i = int(np.argmax(tip))
    lin = linear_tip_mm(r, KT, np.linspace(480, 500, 4001), 0.03).max()
    assert f[i] < b1 and tip[i] < 0.97 * lin
    # off resonance the response stays close to the linear one
    assert tip[0] == pytest.approx(linear_tip_mm(r, KT, f[0], 0.03)[0], rel=0.05)


@pytest.mark.parametrize(
    "args, needle",
    [
        (["--frequency-hz", "485"], "--frequency-hz"),
        (["--frequency-hz", "485,485"], "--frequency-hz"),
        (["--frequency-hz", "0,495"], "--frequency-hz"),
        (["--frequency-hz", "485,abc"], "--frequency-hz"),
        (["--frequency-hz", "485,490,495"], "--frequency-hz"),
        (["--amplitude-n", "0"], "--amplitude-n"),
        (["--amplitude-n", "1e-4,abc"], "--amplitude-n"),
        (["--amplitude-n", "1e-4,inf"], "--amplitude-n"),
        (["--harmonics", "0"], "--harmonics"),
        (["--cutoff-hz", "-5"], "--cutoff-hz"),
        (["--max-step", "0"], "--max-step"),
        (["--max-step", "nan"], "--max-step"),
        (["--points-per-peak", "1"], "--points-per-peak"),
        (["--set", "debond=[]"], "debond: the model has no contact pairs"),
        (["--set", "contact.mu_static=1.2", "--set", "contact.mu_dynamic=1.0",
          "--set", "contact.decay_s_per_m=2"], "contact.decay_s_per_m"),
        (["--run", "no-such-run"], "--run: no-such-run: not a directory"),
    ],
)
def test_bad_input_one_line_exit_2_nothing_written(tmp_path, capsys, args, needle):
    out = tmp_path / "never"
    given = {"--frequency-hz": "485,495", "--amplitude-n": "1e-4"}
    for k in given:
        if k in args:
            given[k] = args[args.index(k) + 1]
            args = args[: args.index(k)] + args[args.index(k) + 2:]
    full = [*BASE, *args, *sum(([k, v] for k, v in given.items()), []), "--out", str(out)]
    assert main(full) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and needle in err[0]
    assert not out.exists()


def test_run_without_analysis_h5_exit_2_naming_the_file(tmp_path, capsys):
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    (run_dir / "summary.json").write_text("{}")
    out = tmp_path / "never"
    args = [*BASE, "--frequency-hz", "485,495", "--amplitude-n", "1e-4", "--run", str(run_dir),
            "--out", str(out)]
    assert main(args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: --run: ")
    assert str(run_dir / "analysis.h5") in err[0]
    assert not out.exists() and sorted(p.name for p in run_dir.iterdir()) == ["summary.json"]
