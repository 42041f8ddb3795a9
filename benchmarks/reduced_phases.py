"""Benchmark: where the reduced solver's time goes on the default case.

Advances the default transverse-20 sweep with ``solver.kind = "reduced"``
and reports, for a quiet window at the start of the sweep and for a window in
the clapping bursts (t = 1.3-1.35 s by default), the CPU time per step and
the Newton iterations and factorisations per step.  CPU time
(``time.process_time``), so that another job on the machine changes the
figures less than it would change wall times.  Usage::

    NUMBA_NUM_THREADS=1 python benchmarks/reduced_phases.py [--burst-start 1.3] [--window 0.05]
"""

from __future__ import annotations

import argparse
import platform
import time

from slipdamp.config import case_config
from slipdamp.model import build_model
from slipdamp.solver import reduced
from slipdamp.solver.reduced.interface_solve import FACTORIZATIONS, ITERATIONS


def _window(p, st, n_samples: int, label: str) -> None:
    s0, t0 = st.arrays.stats.copy(), time.process_time()
    reduced.advance(p, st, n_samples)
    cpu = time.process_time() - t0
    g = p.grid
    steps = n_samples * g.steps_per_sample
    d = st.arrays.stats - s0
    t = st.sample / g.sample_rate
    print(
        f"{label:6s} t = {t - n_samples / g.sample_rate:.3f}-{t:.3f} s: "
        f"{1e6 * cpu / steps:6.1f} us/step CPU, {d[ITERATIONS] / steps:.2f} Newton iterations "
        f"and {d[FACTORIZATIONS] / steps:.2f} factorisations per step"
    )


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--burst-start", type=float, default=1.3, help="s")
    ap.add_argument("--window", type=float, default=0.05, help="s")
    args = ap.parse_args()
    print(f"machine: {platform.machine()}, {platform.python_version()}")
    cfg = case_config("transverse-20", ['solver.kind="reduced"'])
    model = build_model(cfg)
    p = reduced.prepare(cfg, model)
    st = reduced.initial_state(model, p)
    reduced.advance(p, st, 2)  # compile (or load the numba cache)
    n = round(args.window * p.grid.sample_rate)
    _window(p, st, n, "quiet")
    reduced.advance(p, st, round(args.burst_start * p.grid.sample_rate) - st.sample)
    _window(p, st, n, "burst")


if __name__ == "__main__":
    main()
