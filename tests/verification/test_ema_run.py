"""Modal identification of a real run against the damping put in (analysis/ema.py).

A pristine 100-mm beam, reduced solver, global Rayleigh damping (alpha 100 /s,
beta 8e-7 s), loaded at the middle of its tip (no torsion) by a log sweep
300 Hz -> 30 kHz in 0.1 s, recorded at 240 kHz (omega dt = 0.22 at B3, where the
midpoint rule's warping of the damping ratio is below 1 %).  Its modes are
uncoupled, so each has the modal damping ratio

    zeta_n = alpha / (2 omega_n) + beta omega_n / 2

(B1 1.741 %, B2 1.024 %, B3 2.179 %).  `slipdamp run` identifies the modes of the
point FRF (analysis.json `ema`) on an exponentially windowed FRF, e^(-2 t / T),
and adds the window's decay rate 2 / T = 20 /s back to each pole.  Measured:
B1 +0.08 %, B2 -0.25 %, B3 +1.4 %; without the correction the window's 20 /s
is 0.65 % of damping at B1 (+37 %), and on the Hann-windowed FRF of the
analysis the identification is off by -92 % (B1), +7.1 % (B2), +2.6 % (B3).
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from helpers import SHORT, sweep

from slipdamp.config import case_config
from slipdamp.jobs.run import run
from slipdamp.record import results

ALPHA, BETA = 100.0, 8e-7  # 1/s, s
DURATION = 0.1  # s


@pytest.mark.slow
def test_identified_damping_is_the_rayleigh_input(tmp_path):
    cfg = case_config("pristine", [
        *SHORT, "excitation.point_mm=[100,15,6]", 'solver.kind="reduced"',
        f"solver.rayleigh_alpha_per_s={ALPHA}", f"solver.rayleigh_beta_s={BETA}",
        *sweep(DURATION, 300, 30000), "output.sample_rate_hz=240000",
        "solver.mode_cutoff_hz=40000",
    ])
    run(cfg, tmp_path, progress=False, figures=False)
    ema = {m["label"]: m for m in json.loads((tmp_path / "analysis.json").read_text())["ema"]}
    rec = results.load(tmp_path)
    f = dict(zip(rec.modal_label, rec.modal_frequency, strict=True))
    c = dict(zip(rec.modal_label, rec.modal_damping_per_s, strict=True))
    for label in ("B1", "B2", "B3"):
        m = ema[label]
        assert m["status"] == "identified", m
        w = 2 * np.pi * f[label]
        zeta = ALPHA / (2 * w) + BETA * w / 2
        assert c[label] / (2 * w) == pytest.approx(zeta, rel=1e-9)  # uncoupled Rayleigh
        # the correction of the window e^(-2 t / T): 2 / T per second
        assert m["window_decay_per_s"] == pytest.approx(2.0 / DURATION, rel=0.01)
        assert m["damping_ratio"] == pytest.approx(zeta, rel=0.03), label
        assert m["frequency_hz"] == pytest.approx(f[label], rel=1e-3), label
