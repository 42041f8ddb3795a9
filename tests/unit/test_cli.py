"""The command-line contract (docs/config.md): outputs, exit status, errors."""

import json
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from slipdamp.cli import main

ROOT = Path(__file__).resolve().parents[2]


def run(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "slipdamp", *args], capture_output=True, text=True, cwd=cwd
    )


def test_init_prints_valid_toml_for_every_case(capsys):
    for name in ("pristine", "transverse-20", "size-5"):
        assert main(["init", "--case", name]) == 0
        data = tomllib.loads(capsys.readouterr().out)
        assert data["geometry"]["length_mm"] == 300.0


def test_modes_writes_schema(tmp_path, capsys):
    cfg = tmp_path / "t.toml"
    assert main(["init", "--case", "transverse-20"]) == 0
    cfg.write_text(capsys.readouterr().out)
    out = tmp_path / "out"
    args = ["modes", str(cfg), "--out", str(out), "--no-figure", "--set", "modes.count=8"]
    assert main(args) == 0
    data = json.loads((out / "modes.json").read_text())
    assert [m["index"] for m in data["modes"]] == list(range(1, 9))
    assert {"index", "frequency_hz", "label", "kind"} <= set(data["modes"][0])
    assert all(m["kind"] in {"bending", "lateral", "torsion", "axial", "other"}
               for m in data["modes"] + data["modes_open"])
    assert data["modes"][0]["label"] == "B1"
    assert data["model"]["n_contact_pairs"] == 77
    assert data["shift_open"]["T1"] < data["shift_open"]["B1"] < 0


@pytest.mark.parametrize(
    "args, needle",
    [
        (["validate", "missing.toml"], "missing.toml"),
        (["validate", "--case", "pristine", "--set", "mesh.nx=0"], "mesh.nx"),
        (["validate", "--case", "pristine", "--set", "nonsense"], "--set"),
        (["modes", "--case", "pristine", "--set", "geometry.layers_mm=[1,1,1]", "--out", "o"],
         "mesh.nz_per_layer"),
        (["validate"], "CONFIG"),
        (["validate", "--case", "nope"], "--case"),
        (["frobnicate"], "frobnicate"),
    ],
)
def test_invalid_input_one_line_exit_2_nothing_written(tmp_path, args, needle):
    r = run(*args, cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:") and needle in lines[0], r.stderr
    assert "Traceback" not in r.stderr
    assert list(tmp_path.iterdir()) == []


def test_export_inp_refuses_wrong_suffix(tmp_path):
    r = run("export-inp", "--case", "pristine", "--out", str(tmp_path / "deck.txt"))
    assert r.returncode == 2 and r.stderr.startswith("error:")
    assert list(tmp_path.iterdir()) == []


def test_ci_runs_exactly_the_readme_test_command():
    readme = (ROOT / "README.md").read_text().splitlines()
    block = readme[readme.index("```sh") + 1 : readme.index("```", readme.index("```sh") + 1)]
    commands = [line for line in block if line and not line.startswith("#")]
    assert len(commands) == 2
    assert commands[1] in (ROOT / ".ci" / "run").read_text()


def test_the_cli_choices_are_those_of_their_modules():
    """The CLI spells some choices itself (so that it starts without importing the
    solvers); they must be the modules' own."""
    from slipdamp import cli
    from slipdamp.interop.inp import INTERFACES, STEPS
    from slipdamp.solver import KINDS
    from slipdamp.studies import BUILTIN

    assert cli.INP_STEPS == STEPS and cli.INP_INTERFACES == INTERFACES
    assert cli.SOLVER_KINDS == KINDS
    assert set(cli.BUILTIN_STUDIES) == set(BUILTIN)
