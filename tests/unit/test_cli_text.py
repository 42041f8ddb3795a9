"""What the commands print: rounded summaries, a progress bar that ends at 100 %,
a study overview whose running runs never outnumber the workers."""

from __future__ import annotations

import io
import json
import re
import warnings

import pytest

from slipdamp.jobs import console
from slipdamp.jobs.run import _progress, _reached
from slipdamp.jobs.study import CaseStatus, _Overview

#: a summary as jobs/summary.py writes it (the values of a real 0.05-s run)
SUMMARY = {
    "n_dofs": 1827, "n_contact_pairs": 21, "dt_s": 3.125e-06, "n_steps": 16016,
    "t_end_s": 0.05, "integration_wall_time_s": 32.30281514900116,
    "us_per_step": 3489.473416895613, "fde_j": 5.005466277920796e-07,
    "afdp_w": 1.0010932555841592e-05, "energy_balance_error": 1.552461941994429e-06,
    "fraction_open": 0.5822154036439751, "fraction_stick": 0.26150932400932403,
    "fraction_slip": 0.1562752723467009, "f1_hz": 485.8297566479725,
    "frf_peaks_hz": [485.8297566479725, 2918.2970], "frf_peak_labels": ["B1", "T1"],
    "eta_n": [2.82, 0.0216, 0.00182, 3.05e-05, 0.00266, 0.228],
}


def test_the_run_summary_is_rounded_with_units_and_eta_by_n():
    text = console.run_text(SUMMARY)
    assert "32.3 s" in text and "3.49e+03 us per step" in text
    assert "5.005e-07 J" in text and "1.001e-05 W" in text and "0.00016 %" in text
    assert "3.125 us, 16016 steps, 0.05 s simulated" in text
    assert "58.2 % open, 26.2 % stick, 15.6 % slip" in text
    assert "485.83 Hz" in text and "T1 2918.30 Hz" in text
    assert ("eta_1 2.82, eta_2 0.0216, eta_3 0.00182, eta_4 3.05e-05, eta_5 0.00266, "
            "eta_6 0.228") in text
    assert "32.30281514900116" not in text and "485.8297" not in text


def test_a_pristine_run_without_analysis_prints_no_contact_line():
    s = {**SUMMARY, "n_contact_pairs": 0, "fraction_open": None, "fraction_stick": None,
         "fraction_slip": None, "eta_n": None, "us_per_step": None, "afdp_w": None}
    text = console.run_text(s)
    assert "contact pair-steps" not in text and "eta_1" not in text
    assert "mean power AFDP: -" in text and "per step" not in text
    json.dumps(s)  # the summary itself is untouched


@pytest.mark.parametrize("chunks", [[20, 31, 50], [1] * 101, [101]])
def test_the_progress_bar_ends_at_exactly_its_total(chunks, capsys):
    """101 samples at 1 kHz: 0.1 s; the bar counts sample intervals (sample 0 is
    t = 0), so it ends at 100 counts whatever the chunks (summing their sample
    counts overshot to 101 and tqdm warned, clamping frac)."""
    bar = _progress(101, 1000.0, True)
    sample = 0
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with bar:
            bar.update(_reached(sample))
            for c in chunks:
                sample = min(101, sample + c)
                bar.update(_reached(sample) - bar.n)
            assert bar.n == bar.total == 100
    assert "100%" in capsys.readouterr().err.split("\r")[-1] and "0.100/0.100 s" in bar.__str__()


def test_the_overview_counts_started_runs_not_labels(capsys):
    """Three labels, two sharing a config (one run): the run counts once."""
    statuses = {
        "a": CaseStatus("a", "h1", "running"),
        "a again": CaseStatus("a again", "h1", "running"),
        "b": CaseStatus("b", "h2", "pending"),
        "c": CaseStatus("c", "h3", "done"),
    }
    _Overview(4, 1, True).show(statuses)
    line = capsys.readouterr().err
    assert "1/4 cases done" in line and "1 of 1 workers running" in line
    assert "1 queued" in line
    _Overview(4, 2, True, cluster=True).show(statuses)
    assert re.search(r"1 runs on the cluster", capsys.readouterr().err)


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def test_the_hbm_progress_line_is_erased_on_a_terminal():
    """On a terminal the line is rewritten in place and erased by close (each curve's
    summary and an interrupt call it), so no partial line is left; in a log each
    progress line is whole and close writes nothing."""
    from slipdamp.jobs.hbm import ProgressLine

    term, out = _Terminal(), io.StringIO()
    line = ProgressLine(term, interval_s=0.0, out=out)
    line.point(1.0, 12, 301.5)
    line.point(1.0, 14, 302.25)
    line.close()
    line.close()  # nothing left to erase
    assert term.getvalue() == ("\r\033[KF = 1 N: 12 points, 301.500 Hz"
                               "\r\033[KF = 1 N: 14 points, 302.250 Hz\r\033[K")
    assert out.getvalue() == ""
    log = io.StringIO()
    line = ProgressLine(log, log_interval_s=0.0)
    line.point(1.0, 12, 301.5)
    line.close()
    assert log.getvalue() == "F = 1 N: 12 points, 301.500 Hz\n"
