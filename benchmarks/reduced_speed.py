"""Benchmark: the reduced-order solver against the explicit solver, same case, same run.

Runs the whole sweep of ``--case`` (default transverse-20, 2 s) with
``solver.kind = "reduced"`` through ``slipdamp.jobs.run.run`` (set-up, time loop,
record, summary, analysis: the wall time a user waits).  Then compares the
two time loops interleaved: the reduced sweep again, in windows of
``--window`` s, and after each window the explicit kernel of the same case
for ``--explicit-samples`` output samples; the explicit full run is
projected from its mean us/step.  This machine's speed drifts by up to 2x
over seconds (docs/performance.md); interleaving puts both solvers through
the same drift.  Prints the wall time, both time loops and two ratios: of
the time loops, and of the explicit time loop to the whole reduced run
(set-up and analysis included, which leaves out the explicit run's own).
``--explicit-full`` runs the explicit sweep whole instead.  Usage::

    python benchmarks/reduced_speed.py [--case transverse-20] [--window 0.2] \
        [--explicit-samples 200]
"""

from __future__ import annotations

import argparse
import os
import platform
import tempfile
import time
from pathlib import Path

from slipdamp.config import case_config
from slipdamp.jobs.run import run
from slipdamp.model import build_model
from slipdamp.solver import explicit, reduced


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--case", default="transverse-20")
    ap.add_argument("--set", action="append", default=[], help="extra KEY=VALUE overrides")
    ap.add_argument("--window", type=float, default=0.2, help="reduced window (s simulated)")
    ap.add_argument("--explicit-samples", type=int, default=200, help="explicit samples per window")
    ap.add_argument("--explicit-full", action="store_true", help="run the explicit sweep whole")
    args = ap.parse_args()
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, {platform.python_version()}")

    with tempfile.TemporaryDirectory() as tmp:
        cfg_r = case_config(args.case, [*args.set, 'solver.kind="reduced"'])
        # compile (or load the numba cache) on a short run first: not part of the timing
        warm = [*args.set, 'solver.kind="reduced"', "excitation.duration_s=0.01"]
        run(case_config(args.case, warm), Path(tmp) / "warm", progress=False, analyze=False)
        t0 = time.perf_counter()
        s = run(cfg_r, Path(tmp) / "reduced", progress=False).summary
        wall_r = time.perf_counter() - t0
        d = s["solver_details"]
        print(
            f"reduced : {d['n_modes']} modes below {d['mode_cutoff_hz']:.0f} Hz, "
            f"{s['n_steps']} steps of {s['dt_s']:.4g} s, "
            f"{d['newton_iterations_per_step']:.2f} Newton iterations/step"
        )
        print(
            f"          wall {wall_r:.1f} s (time loop {s['integration_wall_time_s']:.1f} s, "
            f"{s['us_per_step']:.1f} us/step), balance {100 * s['energy_balance_error']:.3f} %"
        )
        cfg_e = case_config(args.case, args.set)
        if args.explicit_full:
            t0 = time.perf_counter()
            se = run(cfg_e, Path(tmp) / "explicit", progress=False).summary
            whole_e = time.perf_counter() - t0
            loop_e = se["integration_wall_time_s"]
            print(f"explicit: {se['n_steps']} steps, wall {whole_e:.1f} s "
                  f"(time loop {loop_e:.1f} s)")
            print(f"ratio of the time loops (explicit / reduced): "
                  f"{loop_e / s['integration_wall_time_s']:.1f}x")
            print(f"ratio of the whole runs: {whole_e / wall_r:.1f}x")
            return

    loop_r, us_e, n_e, dt_e, steps_e = _interleaved(cfg_r, case_config(args.case, args.set),
                                                    args.window, args.explicit_samples)
    loop_e = us_e * 1e-6 * n_e
    print(f"interleaved: reduced time loop {loop_r:.1f} s; explicit {us_e:.1f} us/step over "
          f"{steps_e} steps ({n_e} steps of {dt_e:.4g} s) -> time loop of the full run "
          f"{loop_e:.0f} s (projected)")
    print(f"ratio of the time loops (explicit / reduced): {loop_e / loop_r:.1f}x")
    print(f"ratio explicit time loop / reduced whole run: {loop_e / wall_r:.1f}x")


def _interleaved(cfg_r, cfg_e, window: float, explicit_samples: int):
    """Both time loops through the same stretch of machine time (see the module docstring)."""
    model_e = build_model(cfg_e)
    pe = explicit.prepare(cfg_e, model_e)
    se = explicit.initial_state(model_e, pe)
    explicit.advance(pe, se, 2)  # compile (or load the numba cache)
    model = build_model(cfg_r)
    pr = reduced.prepare(cfg_r, model)
    sr = reduced.initial_state(model, pr)
    n_win = max(1, round(window * pr.grid.sample_rate))
    loop_r = 0.0
    time_e = 0.0
    steps_e = 0
    while sr.sample < pr.grid.n_samples:
        t0 = time.perf_counter()
        reduced.advance(pr, sr, n_win)
        loop_r += time.perf_counter() - t0
        s0 = se.step
        t0 = time.perf_counter()
        explicit.advance(pe, se, explicit_samples)
        time_e += time.perf_counter() - t0
        steps_e += se.step - s0
    return loop_r, 1e6 * time_e / steps_e, pe.grid.n_steps, pe.grid.dt, steps_e


if __name__ == "__main__":
    main()
