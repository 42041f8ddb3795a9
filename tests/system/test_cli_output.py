"""Every command of the CLI once, as a user runs it: clean output.

Each command runs as its own process on the 100-mm test beam (tests/helpers.py)
with a 50-mm debond, a 0.05-s sweep on the reduced solver (the shortest whose
B1 band holds the analysis' 20 cycles) and no figures where a command can skip
them; the run directory of ``run`` serves ``analyze`` and both exports.  Each
must exit 0 with

* no Python warning on stderr: no line naming a ``...Warning`` (a library's
  warning, e.g. tqdm's ``TqdmWarning: clamping frac to range [0, 1]`` that an
  overshooting progress count gave at 100 %), nor ``warning:`` of slipdamp's own;
* no ``nan``, ``inf`` or ``None`` on stdout, and no unrounded float: no number
  with more than :data:`MAX_DIGITS` significant digits (a float printed by
  ``str`` shows 15 to 17, as ``32.30281514900116`` did).

``reproduce`` is left out: its smallest form (``--quick``) runs twenty cases.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from helpers import DEBOND, SHORT

pytestmark = pytest.mark.slow

#: the most significant digits a printed number may have: the modes table gives
#: frequencies in Hz to two decimals, seven digits above 10 kHz
MAX_DIGITS = 7
#: a decimal number (with a point or an exponent), not part of a word or a path
NUMBER = re.compile(r"(?<![\w.])[-+]?(?:\d+\.\d*|\.\d+|\d+(?=[eE]))(?:[eE][-+]?\d+)?(?![\w.])")
WARNING = re.compile(r"\w*Warning\b|^warning:", re.MULTILINE)

SETS = [*SHORT, DEBOND, "excitation.duration_s=0.05", "solver.kind=reduced"]

STUDY = """\
name = "tiny"
title = "Two friction coefficients"
pristine = ""
parameter = "contact.mu"

[[cases]]
label = "mu=0.3"
set = ["contact.mu=0.3"]

[[cases]]
label = "mu=0.6"
set = ["contact.mu=0.6"]

[[cases]]
label = "mu=0.3 again"
set = ["contact.mu=0.3"]
"""


def significant_digits(number: str) -> int:
    """Significant digits of a printed number: ``"0.000301"`` -> 3, ``"489.7620"`` -> 7.

    >>> significant_digits("32.30281514900116"), significant_digits("3.125e-06")
    (16, 4)
    """
    mantissa = re.split(r"[eE]", number.lstrip("+-"))[0].replace(".", "")
    return len(mantissa.lstrip("0")) or 1


def unrounded(text: str) -> list[str]:
    """The numbers in ``text`` with more than MAX_DIGITS significant digits."""
    return [m for m in NUMBER.findall(text) if significant_digits(m) > MAX_DIGITS]


def slipdamp(*args, cwd: Path) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONWARNINGS"}
    return subprocess.run([sys.executable, "-m", "slipdamp", *args], capture_output=True,
                          text=True, cwd=cwd, env=env, timeout=300)


@pytest.fixture(scope="module")
def ws(tmp_path_factory) -> Path:
    """A directory with the beam's CONFIG (from ``init``) and its run (``run``)."""
    d = tmp_path_factory.mktemp("cli")
    sets = sum((["--set", s] for s in SETS), [])
    init = slipdamp("init", "--case", "pristine", *sets, cwd=d)
    assert init.returncode == 0, init.stderr
    (d / "beam.toml").write_text(init.stdout)
    (d / "tiny.toml").write_text(STUDY.replace('name = "tiny"',
                                               'name = "tiny"\nbase_config = "beam.toml"'))
    RESULTS["init"] = init
    for i, zeta in ((1, 0.010), (2, 0.012)):  # H = 2 / (w0^2 - w^2 + 2 i zeta w0 w)
        f = np.linspace(440.0, 500.0, 121)
        w, w0 = 2 * np.pi * f, 2 * np.pi * 470.0
        H = 2.0 / (w0**2 - w**2 + 2j * zeta * w0 * w)
        (d / f"frf{i}.csv").write_text("frequency_hz,re_m_n,im_m_n\n" + "".join(
            f"{a:.17g},{h.real:.17g},{h.imag:.17g}\n" for a, h in zip(f, H, strict=True)))
    RESULTS["run"] = slipdamp("run", "beam.toml", "--out", "run", "--no-figures", cwd=d)
    return d


RESULTS: dict[str, subprocess.CompletedProcess] = {}

#: command -> its arguments (CONFIG is beam.toml, the run directory run/)
COMMANDS = {
    "init": None,  # run by the fixture
    "validate": ["validate", "beam.toml"],
    "modes": ["modes", "beam.toml", "--out", "modes", "--no-figure"],
    "show": ["show", "beam.toml", "--out", "beam.png"],
    "export-inp": ["export-inp", "beam.toml", "--out", "beam.inp"],
    "run": None,  # run by the fixture
    "analyze": ["analyze", "run", "--no-figures"],
    "export-uff": ["export", "uff", "run"],
    "export-vtk": ["export", "vtk", "run"],
    "nlmodes": ["nlmodes", "beam.toml", "--mode", "b1", "--method", "qsma", "--levels", "3",
                "--out", "nl", "--no-figure"],
    "hbm": ["hbm", "beam.toml", "--frequency-hz", "300,320", "--amplitude-n", "1",
            "--harmonics", "1", "--out", "hbm", "--no-figure"],
    "study": ["study", "tiny.toml", "--out", "study", "--workers", "1", "--no-figures"],
    # two stepped-sine levels of a 470-Hz mode (frf1.csv, frf2.csv), then the measured
    # backbone laid over the computed one of nlmodes
    "identify": ["identify", "stepped-sine", "frf1.csv", "frf2.csv", "--force-n", "1,2",
                 "--mode", "b1", "--out", "ident"],
    "compare": ["compare", "ident/backbone.json", "nl/backbone.json", "--out", "cmp"],
}


@pytest.mark.parametrize("command", list(COMMANDS))
def test_output_is_clean(ws, command):
    r = RESULTS.get(command)
    if r is None:
        r = slipdamp(*COMMANDS[command], cwd=ws)
    assert r.returncode == 0, r.stderr
    assert not WARNING.findall(r.stderr), r.stderr
    assert not unrounded(r.stdout), (unrounded(r.stdout), r.stdout)
    assert "Traceback" not in r.stderr
    assert not re.findall(r"\b(?:nan|inf|None)\b", r.stdout), r.stdout
    if command == "run":
        # a unit with each figure, eta_n by n, and the bar at exactly 100 %
        assert "eta_1 " in r.stdout and "eta_6 " in r.stdout and " s simulated" in r.stdout
        assert " J" in r.stdout and " W" in r.stdout and " Hz" in r.stdout
        assert "100%" in r.stderr.replace("\r", "\n").splitlines()[-2]
    if command == "nlmodes":  # the label in lower case is the label
        assert "mode B1 (stuck mode 1)" in r.stdout
    if command == "identify":
        assert json.loads((ws / "ident" / "backbone.json").read_text())["mode"] == "B1"
    if command == "hbm":  # the progress is on stderr, the curve's summary on stdout
        assert "F = 1 N: " in r.stdout and "all stable" in r.stdout
        assert "INCOMPLETE" not in r.stdout
    if command == "study":
        # two runs (two labels share one config) on one worker: never more than one
        # running, though the pool's queue holds a second run and the second label
        running = [int(m) for m in re.findall(r"(\d+) of 1 workers running", r.stderr)]
        assert running and max(running) == 1, r.stderr
        assert r.stdout.count("done  ") == 3


def test_nlmodes_takes_a_label_in_any_case_and_suggests_one(tmp_path, capsys):
    from slipdamp.cli import main

    base = ["nlmodes", "--case", "pristine", *sum((["--set", s] for s in SETS), []),
            "--method", "qsma", "--levels", "2", "--no-figure"]
    assert main([*base, "--mode", "BB1", "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(
        "error: --mode: no stuck mode labelled 'BB1' below the cut-off 5000 Hz "
        "(did you mean 'B1'?); there are B1, ")
    assert not (tmp_path / "x").exists()
    assert main([*base, "--mode", "t1", "--out", str(tmp_path / "t1")]) == 0
    assert "mode T1 (stuck mode" in capsys.readouterr().out


def test_a_free_decay_of_an_unknown_mode_gets_a_suggestion_and_writes_nothing(tmp_path,
                                                                             capsys):
    """excitation.mode (any case, tests/unit/test_cli.py) is checked against the modes
    before the run directory is made."""
    from slipdamp.cli import main

    base = ["run", "--case", "pristine", *sum((["--set", s] for s in SETS), []),
            "--set", "excitation.kind=free_decay", "--quiet", "--no-figures"]
    assert main([*base, "--set", "excitation.mode=bb1", "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: excitation.mode: 'BB1' is not among "
                                               "the stuck limit's lowest 10 modes (did you "
                                               "mean 'B1'?) (A1, B1, "), err
    assert not (tmp_path / "x").exists()
