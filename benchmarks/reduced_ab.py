"""Benchmark: two versions of the reduced solver over the same sweep, interleaved.

``OLD`` is the ``src`` folder of another checkout (``git worktree add
/tmp/old REV``, then ``/tmp/old/src``).  Its ``slipdamp`` package is copied
under another name into a temporary folder, so that both versions load in
one process; they advance the same case alternately in windows of
``--window`` s, so both go through the same drift of the machine's speed
(benchmarks/machine_drift.py).  Prints, for each, the time loop, its split
over the four quarters of the sweep, Newton iterations and factorisations
per step, FDE and the energy balance, then the ratio.  Usage::

    python benchmarks/reduced_ab.py /tmp/old/src [--case transverse-20] [--window 0.01]
"""

from __future__ import annotations

import argparse
import importlib
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


def _load(pkg: str, case: str):
    config = importlib.import_module(pkg + ".config")
    model_mod = importlib.import_module(pkg + ".model")
    red = importlib.import_module(pkg + ".solver.reduced")
    cfg = config.case_config(case, ['solver.kind="reduced"'])
    model = model_mod.build_model(cfg)
    p = red.prepare(cfg, model)
    st = red.initial_state(model, p)
    red.advance(p, st, 2)  # compile (or load the numba cache)
    return red, p, st


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("old", type=Path, help="src folder of the other version")
    ap.add_argument("--case", default="transverse-20")
    ap.add_argument("--window", type=float, default=0.01, help="s simulated")
    args = ap.parse_args()
    if not (args.old / "slipdamp" / "__init__.py").is_file():
        sys.exit(f"error: {args.old}: no slipdamp package in it")
    with tempfile.TemporaryDirectory() as tmp:
        shutil.copytree(args.old / "slipdamp", Path(tmp) / "slipdamp_old",
                        ignore=shutil.ignore_patterns("__pycache__"))
        sys.path.insert(0, tmp)
        runs = {name: [*_load(name, args.case), 0.0, np.zeros(4), None]
                for name in ("slipdamp_old", "slipdamp")}
        p = runs["slipdamp"][1]
        win = max(1, round(args.window * p.sample_rate))
        while runs["slipdamp"][2].sample < p.n_samples:
            for v in runs.values():
                red, pp, st = v[0], v[1], v[2]
                t0 = time.perf_counter()
                v[5] = red.advance(pp, st, win)
                dt = time.perf_counter() - t0
                v[3] += dt
                v[4][min(int(4 * st.sample / pp.n_samples), 3)] += dt
    for name, (_, _, st, loop, quarters, rec) in runs.items():
        e = rec.energy[-1]
        balance = (e[4] - e[:4].sum() - e[5] - e[7]) / e[4]
        split = " ".join(f"{x:.1f}" for x in quarters)
        print(f"{name:13s} time loop {loop:.1f} s (quarters {split}),"
              f" {st.stats[0] / st.step:.3f} iterations and {st.stats[1] / st.step:.3f} "
              f"factorisations per step, FDE {1e3 * e[3]:.4f} mJ, balance {100 * balance:.4f} %")
    print(f"ratio old / new: {runs['slipdamp_old'][3] / runs['slipdamp'][3]:.2f}")


if __name__ == "__main__":
    main()
