"""Benchmark: this version's time loops against another version's, interleaved in one process.

``OLD`` is the ``src`` folder of another checkout (``git worktree add
/tmp/old REV``, then ``/tmp/old/src``).  Its ``slipdamp`` package is copied
under another name into a temporary folder, so that both versions load in
one process.  Both advance the same case alternately, in windows, so that
both go through the same drift of the machine's speed:

* reduced solver: the whole sweep of ``--case`` in windows of ``--window`` s;
* explicit solver: ``--explicit-windows`` windows of ``--explicit-samples``
  samples from the start of the same case.

Prints, for each version and solver, the time spent in its time loop (and
us/step), and checks on the way that both versions computed the same record
(bit for bit).  Usage::

    python benchmarks/ab.py /tmp/old/src [--case transverse-20] [--window 0.05] [--set KEY=VALUE]
"""

from __future__ import annotations

import argparse
import importlib
import os
import platform
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


class Version:
    """One version of slipdamp and one solver, behind the API that version has."""

    def __init__(self, pkg: str, kind: str, case: str, sets: list[str]):
        config = importlib.import_module(pkg + ".config")
        model_mod = importlib.import_module(pkg + ".model")
        self.name = pkg
        self.cfg = config.case_config(case, [*sets, f'solver.kind="{kind}"'])
        self.model = model_mod.build_model(self.cfg)
        solver = importlib.import_module(pkg + ".solver")
        if hasattr(solver, "get_solver"):  # a Solver object; grid and chunks named
            self.solver = solver.get_solver(kind)
            self.new_api = True
        else:  # a module per solver, flat problem, records
            self.solver = importlib.import_module(f"{pkg}.solver.{kind}")
            self.new_api = False
        self.problem = self.solver.prepare(self.cfg, self.model)
        self.state = self.solver.initial_state(self.model, self.problem)
        self.loop_s = 0.0
        self.steps = 0
        self.advance(2)  # compile (or load the numba cache)
        self.loop_s, self.steps = 0.0, 0

    @property
    def sample_rate(self) -> float:
        p = self.problem
        return p.grid.sample_rate if self.new_api else p.sample_rate

    @property
    def n_samples(self) -> int:
        p = self.problem
        return p.grid.n_samples if self.new_api else p.n_samples

    def advance(self, n: int) -> np.ndarray:
        """Advance n samples; return their energy rows."""
        s0 = self.state.step
        t0 = time.perf_counter()
        rec = self.solver.advance(self.problem, self.state, n)
        self.loop_s += time.perf_counter() - t0
        self.steps += self.state.step - s0
        return rec.buffers.energy if self.new_api else rec.energy


def _interleave(versions: list[Version], window: int, n_windows: int | None) -> bool:
    """Advance every version alternately; True if their energies agreed bit for bit."""
    same = True
    k = 0
    while versions[0].state.sample < versions[0].n_samples and (n_windows is None
                                                                  or k < n_windows):
        rows = [v.advance(window) for v in versions]
        same &= all(np.array_equal(rows[0], r) for r in rows[1:])
        k += 1
    return same


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("old", type=Path, help="src folder of the other version")
    ap.add_argument("--case", default="transverse-20")
    ap.add_argument("--window", type=float, default=0.05, help="reduced: s simulated per window")
    ap.add_argument("--explicit-samples", type=int, default=40, help="explicit: samples a window")
    ap.add_argument("--explicit-windows", type=int, default=10)
    ap.add_argument("--set", action="append", default=[], help="KEY=VALUE override, repeatable")
    ap.add_argument("--skip-explicit", action="store_true")
    ap.add_argument("--skip-reduced", action="store_true")
    args = ap.parse_args()
    if not (args.old / "slipdamp" / "__init__.py").is_file():
        sys.exit(f"error: {args.old}: no slipdamp package in it")
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, python "
          f"{platform.python_version()}; case {args.case}")
    with tempfile.TemporaryDirectory() as tmp:
        shutil.copytree(args.old / "slipdamp", Path(tmp) / "slipdamp_old",
                        ignore=shutil.ignore_patterns("__pycache__"))
        sys.path.insert(0, tmp)
        pkgs = ("slipdamp_old", "slipdamp")
        if not args.skip_explicit:
            explicit = [Version(p, "explicit", args.case, args.set) for p in pkgs]
            same_e = _interleave(explicit, args.explicit_samples, args.explicit_windows)
            for v in explicit:
                print(f"explicit {v.name:13s} {1e6 * v.loop_s / v.steps:7.1f} us/step "
                      f"({v.steps} steps)")
            print(f"explicit: records identical: {same_e}; ratio old / new "
                  f"{explicit[0].loop_s / explicit[1].loop_s:.3f}")
        if args.skip_reduced:
            return
        reduced = [Version(p, "reduced", args.case, args.set) for p in pkgs]
        win = max(1, round(args.window * reduced[0].sample_rate))
        same_r = _interleave(reduced, win, None)
        for v in reduced:
            print(f"reduced  {v.name:13s} time loop {v.loop_s:6.1f} s "
                  f"({1e6 * v.loop_s / v.steps:.2f} us/step)")
        print(f"reduced: records identical: {same_r}; ratio old / new "
              f"{reduced[0].loop_s / reduced[1].loop_s:.3f}")


if __name__ == "__main__":
    main()
