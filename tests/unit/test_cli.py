"""The command-line contract (docs/config.md): outputs, exit status, errors."""

import argparse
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


def _subparsers():
    from slipdamp.cli import build_parser

    ap = build_parser()
    sub = next(a for a in ap._actions if isinstance(a, argparse._SubParsersAction))
    return sub.choices


def test_every_option_of_every_command_has_help():
    missing = [
        f"{name} {a.dest}"
        for name, p in _subparsers().items()
        for a in p._actions
        if not (a.help and a.help != argparse.SUPPRESS)
    ]
    assert missing == []
    assert {"init", "run", "analyze", "study", "nlmodes", "hbm"} <= set(_subparsers())


@pytest.mark.parametrize(
    "args, line",
    [
        # an unknown key given with --set, in a table, in a list item, at the top
        (["validate", "--case", "pristine", "--set", "mesh.nxx=3"],
         "error: mesh.nxx: unknown key (did you mean 'nx'?)"),
        (["validate", "--case", "transverse-20", "--set", "debond.0.x_m=[1,2]"],
         "error: debond[0].x_m: unknown key (did you mean 'x_mm'?)"),
        (["validate", "--case", "pristine", "--set", "excitation.duraton_s=1"],
         "error: excitation.duraton_s: unknown key (did you mean 'duration_s'?)"),
        (["validate", "--case", "pristine", "--set", "msh.nx=3"],
         "error: msh: unknown key (did you mean 'mesh'?)"),
        # nothing close: no suggestion
        (["validate", "--case", "pristine", "--set", "mesh.zzzz=3"],
         "error: mesh.zzzz: unknown key"),
    ],
)
def test_unknown_keys_get_a_suggestion(capsys, args, line):
    assert main(args) == 2
    assert capsys.readouterr().err.strip() == line


def test_an_unknown_key_of_a_toml_file_gets_a_suggestion(tmp_path, capsys):
    cfg = tmp_path / "beam.toml"
    cfg.write_text("[geometry]\nlength = 100.0\n")
    assert main(["validate", str(cfg)]) == 2
    assert capsys.readouterr().err.strip() == (
        "error: geometry.length: unknown key (did you mean 'length_mm'?)")
    study = tmp_path / "s.toml"
    study.write_text('base = "pristine"\npristin = ""\n')
    assert main(["study", str(study), "--out", str(tmp_path / "o")]) == 2
    assert capsys.readouterr().err.strip().endswith(
        "pristin: unknown study key (did you mean 'pristine'?)")
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize(
    "args, hint",
    [
        (["validate", "--case", "transverse-2"], "did you mean 'transverse-20'?"),
        (["init", "--case", "Pristine"], "did you mean 'pristine'?"),
        (["analyse", "run"], "did you mean 'analyze'?"),
        (["study", "--builtin", "cfo", "--out", "o"], "did you mean 'cof'?"),
    ],
)
def test_unknown_cases_commands_and_choices_get_a_suggestion(capsys, args, hint):
    assert main(args) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:") and hint in lines[0]


def test_case_dict_suggests_a_case():
    from slipdamp.config import case_config
    from slipdamp.errors import InputError

    with pytest.raises(InputError, match=r"unknown case 'size5' \(did you mean 'size-5'\?\)"):
        case_config("size5")


def test_mode_labels_are_case_insensitive():
    import numpy as np

    from slipdamp.config import case_config, config_hash, mode_label
    from slipdamp.errors import InputError
    from slipdamp.modes.projection import ModalBasis

    assert [mode_label(s) for s in ("b1", "B1", " t2", "l 1")] == ["B1", "B1", "T2", "L1"]
    # excitation.mode: the same config, whatever the case it is written in
    sets = ["excitation.kind=free_decay", "excitation.mode=b2"]
    lower = case_config("transverse-20", sets)
    upper = case_config("transverse-20", [sets[0], "excitation.mode=B2"])
    assert lower.excitation.mode == "B2" and config_hash(lower) == config_hash(upper)
    # the basis finds a label in any case, and suggests one for a misspelt label
    basis = ModalBasis(labels=("B1", "T1", "B1"), limits=("stuck", "stuck", "open"),
                       frequencies_hz=np.zeros(3), shapes=np.zeros((6, 3)), mass=np.ones(6))
    assert basis.column("t1") == 1 and basis.column("b1", "open") == 2
    with pytest.raises(InputError, match=r"'BB1' is not among .* \(did you mean 'B1'\?\)"):
        basis.column("bb1")


def test_argparse_estimator_in_any_case():
    from slipdamp.cli import build_parser

    args = build_parser().parse_args(["analyze", "run", "--estimator", "h2"])
    assert args.estimator == "H2"
