"""Benchmark: microseconds per explicit step on the default transverse-20 model.

Measures, in the same process and on the same model:

* slipdamp's compiled kernel (contact law, BSR stiffness product in parallel,
  anti-alias filter, energies), after a warm-up call that compiles it;
* a baseline: a plain central-difference loop in Python with scipy's CSR
  product ``K @ u`` (no contact, no filter: a lower bound for that approach).

Prints us/step, the number of steps and the projected wall time of the full
2-s sweep.  Usage::

    python benchmarks/explicit_step.py [--samples 400] [--case transverse-20] [--set KEY=VALUE]

(``--set solver.numerical_damping_ratio=0`` times the undamped scheme.)
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np

from slipdamp.config import case_config
from slipdamp.model import build_model
from slipdamp.solver.explicit import advance, initial_state, prepare


def baseline_us_per_step(model, dt: float, n_steps: int) -> float:
    K = model.K.tocsr()
    minv = 1.0 / model.mass
    minv[model.fixed_dofs] = 0.0
    f = model.load_vector()
    u = np.zeros(model.n_dofs)
    v = np.zeros(model.n_dofs)
    t0 = time.perf_counter()
    for n in range(n_steps):
        a = minv * (np.sin(2 * np.pi * 50.0 * n * dt) * f - K @ u)
        v += dt * a
        u += dt * v
    return 1e6 * (time.perf_counter() - t0) / n_steps


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--case", default="transverse-20")
    ap.add_argument("--samples", type=int, default=400, help="output samples to time")
    ap.add_argument("--baseline-steps", type=int, default=20000)
    ap.add_argument("--set", action="append", default=[], help="KEY=VALUE override, repeatable")
    args = ap.parse_args()

    cfg = case_config(args.case, args.set)
    model = build_model(cfg)
    problem = prepare(cfg, model)
    state = initial_state(model, problem)
    advance(problem, state, 2)  # compile (or load the cache) and warm up
    s0 = state.step
    t0 = time.perf_counter()
    advance(problem, state, args.samples)
    kernel_us = 1e6 * (time.perf_counter() - t0) / (state.step - s0)
    base_us = baseline_us_per_step(model, problem.grid.dt, args.baseline_steps)

    n_full = problem.grid.n_steps
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, {platform.python_version()}")
    print(
        f"case {args.case}: {model.n_dofs} dofs, {model.pairs.n_pairs} pairs, K nnz {model.K.nnz}"
    )
    print(
        f"dt = {problem.grid.dt:.4g} s (stable {problem.dt_stable:.4g} s, Courant "
        f"{problem.dt_courant:.4g} s), {n_full} steps for {cfg.excitation.duration_s} s"
    )
    print(f"{'solver':<32} {'us/step':>9} {'full run':>10}")
    for name, us in (
        ("slipdamp kernel (numba, BSR)", kernel_us),
        ("baseline scipy CSR loop", base_us),
    ):
        print(f"{name:<32} {us:>9.1f} {us * n_full * 1e-6 / 60:>8.1f} min")
    print(f"speed-up over baseline: {base_us / kernel_us:.1f}x")


if __name__ == "__main__":
    main()
