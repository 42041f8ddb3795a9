"""The analysis stage on real slipdamp records (docs/verification.md section 9)."""

import json

import numpy as np
import pytest
from helpers import DEBOND, SHORT

from slipdamp.analysis import AnalysisOptions, analyze_record, harmonic_dissipation, hysteresis_area
from slipdamp.cli import main
from slipdamp.config import case_config
from slipdamp.jobs.analyze import analyze, limit_modes
from slipdamp.jobs.run import run
from slipdamp.model import build_model
from slipdamp.record.results import load
from slipdamp.solver.explicit import prepare

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def clamped_run(tmp_path_factory):
    """Debond held shut by 0.05 MPa, 20 cycles of a 20-N, 100-Hz force: the interface
    slips once per half cycle at the forcing frequency (no contact chatter)."""
    cfg = case_config(
        "pristine",
        SHORT
        + [
            DEBOND,
            "excitation.kind='harmonic'",
            "excitation.frequency_hz=100",
            "excitation.f_end_hz=1000",
            "excitation.amplitude_n=20",
            "excitation.duration_s=0.2",
            "contact.clamping_pressure_mpa=0.05",
            "contact.mu=0.3",
            "output.sample_rate_hz=20000",
        ],
    )
    out = tmp_path_factory.mktemp("clamped") / "r"
    summary = run(cfg, out, progress=False, analyze=False).summary
    return out, summary


def test_record_work_equals_solver_dissipation(clamped_run):
    """Integral of F dg of the recorded slip and friction force (trapezoidal, and exact
    spectral) = the solver's booked tangential work (FDE + stick-branch work), 0.5 %."""
    out, s = clamped_run
    rec = load(out)
    solver = s["fde_j"] + s["stick_loss_j"]
    assert s["fraction_slip"] > 0.05 and s["fde_j"] > 1e-4
    assert hysteresis_area(rec.slip, rec.friction_force) == pytest.approx(solver, rel=5e-3)
    h = harmonic_dissipation(rec.slip, rec.friction_force, rec.sample_rate, 100.0, 6, loops=False)
    assert h.total == pytest.approx(solver, rel=5e-3)
    # per pair as well: the solver's per-pair FDE sums to its total
    assert rec.dissipation[-1].sum() == pytest.approx(s["fde_j"], rel=1e-9)


def test_parseval_bands_plus_residual_equal_record_work(clamped_run):
    """The S_n of all bands plus the residual = the record's trapezoidal integral F dg (0.5 %);
    the forcing band holds most of it (the interface slips at the forcing frequency)."""
    out, _ = clamped_run
    rec = load(out)
    h = harmonic_dissipation(rec.slip, rec.friction_force, rec.sample_rate, 100.0, 6, loops=False)
    total = hysteresis_area(rec.slip, rec.friction_force)
    assert h.areas.sum() + h.residual == pytest.approx(total, rel=5e-3)
    assert h.areas[0] > 0.85 * total


def _sweep_case(fs):
    return case_config(
        "pristine",
        SHORT
        + [
            DEBOND,
            "excitation.duration_s=0.1",
            "excitation.f_start_hz=300",
            "excitation.f_end_hz=3000",
            f"output.sample_rate_hz={fs}",
        ],
    )


def test_eta_n_invariant_to_record_sample_rate(tmp_path):
    """eta_n of the same run recorded at 4 f_end and 8 f_end (same time step, so the same
    trajectory) agree within 2 % of the largest eta_n."""
    p = prepare(_sweep_case(12000.0), build_model(_sweep_case(12000.0)))
    # rates fs and 2 fs with the same dt: an even number of steps per sample at fs >= 4 f_end
    dt_target = p.dt_stable * 0.9  # solver.time_step_safety default
    n_even = 2 * (p.grid.steps_per_sample // 2)
    fs = (1 + 1e-12) / (n_even * dt_target)
    cfg4, cfg8 = _sweep_case(fs), _sweep_case(2 * fs)
    p4, p8 = (prepare(c, build_model(c)) for c in (cfg4, cfg8))
    assert p8.grid.dt == pytest.approx(p4.grid.dt, rel=1e-12)
    assert p8.grid.steps_per_sample * 2 == n_even
    etas = []
    for name, cfg in (("fs4", cfg4), ("fs8", cfg8)):
        run(cfg, tmp_path / name, progress=False, analyze=False)
        a = analyze_record(load(tmp_path / name), limit_modes(cfg)).summary
        assert a.fde_j > 0
        etas.append(np.asarray(a.eta_n))
    scale = np.abs(etas[0]).max()
    assert np.all(np.abs(etas[1] - etas[0]) < 0.02 * scale), etas


def test_run_fills_analysis_fields_and_cli_analyze(tmp_path, capsys):
    """run() analyses at its end: summary fields filled, analysis.json, figures (PNG + SVG);
    `slipdamp analyze` with --pristine adds NSE; a bad directory is one error line, status 2."""
    cfg = _sweep_case(12000.0)
    s = run(cfg, tmp_path / "d", progress=False).summary
    assert "analysis_error" not in s
    assert len(s["eta_n"]) == 6 and s["se_rms_1"] > 0 and s["f1_hz"] > 0
    assert s["frf_peak_labels"][0] == "B1"
    figs = {p.name for p in (tmp_path / "d" / "figures").iterdir()}
    for stem in (
        "displacement",
        "frf",
        "slip_spectrum",
        "hysteresis",
        "fde",
        "eta_nse",
        "dissipation_map",
    ):
        assert {f"{stem}.png", f"{stem}.svg"} <= figs
    pristine = _sweep_case(12000.0).model_copy(update={"debond": []})
    run(pristine, tmp_path / "p", progress=False, analyze=False)
    assert (
        main(["analyze", str(tmp_path / "d"), "--pristine", str(tmp_path / "p"), "--no-figures"])
        == 0
    )
    a = json.loads((tmp_path / "d" / "analysis.json").read_text())
    assert 0.5 < a["nse"] < 2.0
    assert json.loads((tmp_path / "d" / "summary.json").read_text())["nse"] == a["nse"]
    capsys.readouterr()
    assert main(["analyze", str(tmp_path / "nothing")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error:") and "nothing" in err[0]


def test_options_pair_out_of_range(clamped_run):
    out, _ = clamped_run
    with pytest.raises(Exception, match="pair"):
        analyze(out, options=AnalysisOptions(pair=10_000), figures=False)
