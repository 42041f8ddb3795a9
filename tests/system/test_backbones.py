"""The backbone stage of ``reproduce`` (jobs/backbones.py) on one quick case.

transverse-20 on its quick mesh, held shut by the stage's clamping pressure,
QSMA backbones of B1, B2, B3 and T1: each backbone softens from the stuck
limit towards the open one and never past it (friction can only release the
interface), damps (zeta > 0 once the pairs slip), and a second invocation
reuses the backbone files instead of tracing them again.
"""

from __future__ import annotations

import json

import pytest

from slipdamp.jobs.backbones import MODES, run_backbones


@pytest.fixture(scope="module")
def stage(tmp_path_factory):
    out = tmp_path_factory.mktemp("bb")
    return out, run_backbones(out, ("transverse-20",), quick=True)


def test_backbones_soften_towards_the_open_limit(stage):
    _, b = stage
    assert [r.mode for r in b.rows] == list(MODES) and not b.skipped
    for r in b.rows:
        assert r.method == "qsma" and r.converged
        assert r.open_hz is not None and r.open_hz < r.stuck_hz  # the debond softens
        # the backbone ends between the stuck and the open limit (5e-3 % of slack for
        # the open limit of the full model against the reduction's, exact to 1e-13)
        assert r.shift_pct - 5e-3 <= r.drop_pct <= 0.0
        assert r.zeta_max > 0.0


def test_the_stage_writes_its_figure_and_table_and_reuses_backbones(stage):
    out, b = stage
    root = out / "nlmodes"
    assert b.figure is not None and b.figure.is_file()
    table = (root / "backbones.md").read_text()
    assert all(f"| transverse-20 | {m} | QSMA |" in table for m in MODES)
    before = {m: (root / "transverse-20" / m / "backbone.json").stat().st_mtime_ns for m in MODES}
    again = run_backbones(out, ("transverse-20",), quick=True)
    after = {m: (root / "transverse-20" / m / "backbone.json").stat().st_mtime_ns for m in MODES}
    assert before == after and again.rows == b.rows
    d = json.loads((root / "transverse-20" / "B1" / "backbone.json").read_text())
    assert d["mode"] == "B1" and len(d["frequency_hz"]) == len(d["amplitude"])
