"""Benchmark: what the reduced solver's Newton tolerance does to a run, over time.

Each RUN is a finished, analysed run of one case (``slipdamp run ... --set
solver.newton_tolerance=TOL --out DIR``); the first is the reference.  The
final FDE alone cannot tell a tolerance's effect from round-off (the
clapping bursts at the end of the default sweep amplify any difference to
1-3 %), so this prints, per run, the FDE (``energy/friction``) against the
reference's at ``--times``, then the final FDE, eta_1, the energy balance
and the Newton iterations and factorisations per step, and the bound on a
converged step's pair-force error, tol x ||W^-1||_inf (rigid contact on
every pair; W of the reference's model); last, the largest pair friction
force of the reference's record.  Usage::

    python benchmarks/tolerance_study.py REF RUN [RUN ...] [--times 0.8 1.0 1.2]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from slipdamp.config.loader import read_toml, validate
from slipdamp.model import build_model
from slipdamp.record import results
from slipdamp.solver import reduced


def _run(d: Path) -> dict:
    s = json.loads((d / "summary.json").read_text())
    a = json.loads((d / "analysis.json").read_text())
    rec = results.read(d / "results.h5", ["time", "energy/friction"])
    return {"summary": s, "eta_1": a["eta_n"][0], "t": rec["time"],
            "fde": rec["energy/friction"]}


def w_inverse_norm(d: Path) -> float:
    """||W^-1||_inf (N/m) of the interface compliance of run ``d``'s model."""
    cfg = validate(read_toml(d / "config.toml"))
    p = reduced.prepare(cfg, build_model(cfg))
    return float(np.abs(np.linalg.inv(p.ops.W)).sum(axis=1).max())


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("runs", nargs="+", type=Path, help="run folders, the reference first")
    ap.add_argument("--times", nargs="+", type=float,
                    default=[0.8, 1.0, 1.2, 1.4, 1.6, 1.8, 1.9], help="s")
    args = ap.parse_args()
    ref = _run(args.runs[0])
    at = [int(np.searchsorted(ref["t"], t)) for t in args.times]
    norm = w_inverse_norm(args.runs[0])
    times = ", ".join(f"{t:g}" for t in args.times)
    print(f"| run | tolerance (m) | FDE against the first at t = {times} s | FDE at the end | "
          "eta_1 | balance | Newton iterations, factorisations per step | force error bound |")
    print("| --- " * 8 + "|")
    for d in args.runs:
        r = _run(d)
        s = r["summary"]
        det = s["solver_details"]
        rel = ", ".join(f"{100 * (r['fde'][i] / ref['fde'][i] - 1):+.2f} %" for i in at)
        print(f"| {d.name} | {det['newton_tolerance_m']:.3g} | {rel} | {1e3 * s['fde_j']:.4g} mJ | "
              f"{r['eta_1']:.4g} | {100 * s['energy_balance_error']:.3f} % | "
              f"{det['newton_iterations_per_step']:.3f}, "
              f"{det['factorizations'] / s['n_steps']:.3f} | "
              f"{det['newton_tolerance_m'] * norm:.2g} N |")
    friction = results.read(args.runs[0] / "results.h5", ["contact/friction_force"])
    print(f"\nlargest pair friction force of {args.runs[0].name}: "
          f"{np.abs(friction['contact/friction_force']).max():.3g} N")


if __name__ == "__main__":
    main()
