"""``slipdamp nlmodes``: the backbone of a nonlinear mode of the 100-mm test beam.

The beam of tests/helpers.py with its 50-mm debond held shut by 0.01 MPa: at
the smallest amplitude the pairs stick and the frequency is the stuck one; a
few levels into micro-slip the damping ratio grows and the frequency falls
towards the open limit.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from helpers import DEBOND, SHORT, cli_sets

from slipdamp import cli
from slipdamp.cli import main
from slipdamp.jobs import nlmodes as job
from slipdamp.nonlinear import fe

CLAMPED = cli_sets([*SHORT, DEBOND, "contact.clamping_pressure_mpa=0.01"])
BASE = ["nlmodes", "--case", "pristine", *CLAMPED]

KEYS = {
    "mode", "method", "amplitude", "tip_amplitude_mm", "frequency_hz", "damping_ratio",
    "stuck_frequency_hz", "open_frequency_hz", "bonded_frequency_hz", "converged",
    "harmonics", "cutoff_hz", "dissipation_j",
}


def test_the_parser_spells_the_sources_defaults():
    assert cli.NLMODES_METHODS == job.METHODS
    assert cli.NLMODES_HARMONICS == job.DEFAULT_HARMONICS
    assert cli.NLMODES_CUTOFF_HZ == fe.DEFAULT_CUTOFF_HZ
    assert cli.NLMODES_LEVELS == fe.DEFAULT_LEVELS


def test_epmc_backbone_of_b1(tmp_path, capsys):
    out = tmp_path / "b1"
    assert main([*BASE, "--mode", "B1", "--amplitudes", "1e-8,1e-6,1.5e-6", "--out",
                 str(out)]) == 0
    printed = capsys.readouterr().out
    assert f"wrote {out / 'backbone.json'}" in printed and "mode B1" in printed
    assert (out / "backbone.png").stat().st_size > 0
    d = json.loads((out / "backbone.json").read_text())
    assert KEYS <= set(d)
    assert d["mode"] == "B1" and d["method"] == "epmc"
    # the harmonics chosen: raised at the peak (the last level here) until zeta changes by
    # less than the tolerance; its neighbour, far below it, left at 0..3
    assert d["harmonics_choice"] == "adaptive"
    sets, err = d["harmonic_sets"], d["damping_ratio_truncation_error"]
    assert sets[:2] == [[0, 1, 2, 3]] * 2 and err[:2] == [None, None]
    assert sets[2][-1] >= 7
    assert set(d["harmonics"]) == set(sets[0]) | set(sets[2])
    assert 0 <= err[2] <= d["harmonics_tolerance"]
    assert d["peak"]["index"] == 2 and d["peak"]["truncation_error"] == err[2]
    assert d["amplitude"] == [1e-8, 1e-6, 1.5e-6] and all(d["converged"])
    f, zeta = np.array(d["frequency_hz"]), np.array(d["damping_ratio"])
    stuck, open_, bonded = (d[k] for k in ("stuck_frequency_hz", "open_frequency_hz",
                                           "bonded_frequency_hz"))
    # stuck at the smallest amplitude (the interface held shut by the clamping pressure)
    assert abs(f[0] / stuck - 1) < 0.01
    assert f[0] == pytest.approx(stuck, rel=1e-5)
    assert open_ < stuck < bonded and abs(stuck / bonded - 1) < 0.01
    # micro-slip: the damping rises, the frequency falls towards the open limit
    assert np.all(zeta >= -1e-12) and np.all(np.diff(zeta) > 0) and zeta[-1] > 1e-3
    assert np.all(np.diff(f) < 0) and f[-1] > open_
    tip = np.array(d["tip_amplitude_mm"])
    assert np.all(np.diff(tip) > 0)
    assert tip[1] / tip[0] == pytest.approx(100, rel=0.01)  # linear below slip


def test_qsma_backbone_with_automatic_amplitudes(tmp_path, capsys):
    out = tmp_path / "q"
    args = [*BASE, "--mode", "B1", "--method", "qsma", "--levels", "6", "--no-figure",
            "--out", str(out)]
    assert main(args) == 0
    d = json.loads((out / "backbone.json").read_text())
    assert not (out / "backbone.png").exists()
    assert d["method"] == "qsma" and d["harmonics"] is None and len(d["amplitude"]) == 6
    f, zeta = np.array(d["frequency_hz"]), np.array(d["damping_ratio"])
    assert f[0] == pytest.approx(d["stuck_frequency_hz"], rel=1e-4)
    assert np.all(zeta >= 0) and zeta.max() > 1e-3
    assert d["open_frequency_hz"] < f[-1] < 0.99 * f[0]  # towards gross slip


@pytest.mark.parametrize(
    "args, needle",
    [
        (["--mode", "B7"], "--mode: no stuck mode labelled 'B7'"),
        (["--mode", "B1", "--amplitudes", "1e-6,abc"], "--amplitudes"),
        (["--mode", "B1", "--amplitudes", "-1e-6"], "--amplitudes"),
        (["--mode", "B1", "--amplitudes", "2e-6,1e-6"], "--amplitudes"),
        (["--mode", "B1", "--harmonics", "0"], "--harmonics"),
        (["--mode", "B1", "--method", "qsma", "--harmonics", "3"], "--harmonics"),
        (["--mode", "B1", "--amplitudes", "1e-6,2e-6", "--levels", "4"], "--levels"),
        (["--mode", "B1", "--cutoff-hz", "-5"], "--cutoff-hz"),
        (["--mode", "B1", "--set", "debond=[]"], "debond"),
    ],
)
def test_bad_input_one_line_exit_2_nothing_written(tmp_path, capsys, args, needle):
    out = tmp_path / "never"
    assert main([*BASE, *args, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and needle in err[0]
    assert not out.exists()
