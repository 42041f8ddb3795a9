"""Speed of the AFT evaluation of the contact forces: the Python march against the compiled one.

On transverse-20 with a clamping pressure (default 0.05 MPa), the reduced
system of nonlinear/fe.py (one ContactPairs element), at the motion
X_0 = static equilibrium, X_1c = a phi_B1 with a the B1 level of largest pair
slip 2 gamma_crit (partly slipping pairs): the wall time of one
``aft.evaluate`` with its Jacobian (what a fresh Newton step costs in forces)
and without (a chord step), by the Python march (``compiled=False``: sample
Jacobian, then E+ . E and the sparse map through Q) and by the compiled one,
for harmonics 0..H at the default N = max(64, 16 H).  Each figure is the
CPU time of this process (one thread: its wall time on an idle machine, and
much less sensitive to the load of a shared one), the best of ``--repeat``
calls after one warm-up call (which compiles, or loads the compiled code
from the cache); the largest difference between the two (forces relative to
max |F|, Jacobian relative to max |J|) is printed too.

With ``--backbone`` the B1 EPMC backbone at harmonics 0..3 over the
automatic levels is timed with each march as well (minutes with the Python
march).

Usage::

    python benchmarks/aft_speed.py [--harmonics 3 7 11] [--repeat 3] [--backbone]
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np
from threadpoolctl import threadpool_limits

from slipdamp.config import case_config
from slipdamp.model import build_model
from slipdamp.nonlinear import Harmonics, aft, epmc
from slipdamp.nonlinear.fe import SLIP_LOW, default_amplitudes, fe_system, mode_index


def best(fun, repeat: int) -> float:
    fun()
    times = []
    for _ in range(repeat):
        t0 = time.process_time()
        fun()
        times.append(time.process_time() - t0)
    return min(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--clamping-mpa", type=float, default=0.05)
    ap.add_argument("--harmonics", type=int, nargs="+", default=[3, 7, 11])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--backbone", action="store_true")
    args = ap.parse_args()
    cfg = case_config("transverse-20", [f"contact.clamping_pressure_mpa={args.clamping_mpa}"])
    model = build_model(cfg)
    fe = fe_system(cfg, model)
    s = fe.system
    i = mode_index(fe, model, "B1")
    a_levels = default_amplitudes(fe, i)
    a = a_levels[0] * 2.0 / SLIP_LOW  # linear largest pair slip 2 gamma_crit
    x0, _, _ = s.static_equilibrium()
    phi = s.stuck_modes().shapes[:, i]
    print(f"# AFT speed ({platform.node()}, {os.cpu_count()} cores, load average "
          f"{os.getloadavg()[0]:.1f}; BLAS 1 thread)\n")
    print(f"transverse-20 at {args.clamping_mpa:g} MPa: {fe.n} coordinates, {fe.n_pairs} "
          f"pairs; B1 at a = {a:.3e} kg^0.5 m\n")
    rows = []
    with threadpool_limits(1, user_api="blas"):
        for h in args.harmonics:
            H = Harmonics.of(h)
            X = np.zeros((H.n_coeff, s.n))
            X[0] = x0
            c1, _ = H.index(1)
            X[c1] = a * phi
            py = aft.evaluate(s, H, X, True, compiled=False)
            nb = aft.evaluate(s, H, X, True, compiled=True)
            dF = np.abs(py.F - nb.F).max() / np.abs(py.F).max()
            dJ = np.abs(py.J - nb.J).max() / np.abs(py.J).max()
            t = {}
            for comp in (False, True):
                for jac in (True, False):
                    t[comp, jac] = best(
                        lambda H=H, X=X, comp=comp, jac=jac: aft.evaluate(s, H, X, jac,
                                                                          compiled=comp),
                        args.repeat)
            rows.append([f"0..{h}", str(H.n_time), f"{t[False, True]:.3f}",
                         f"{t[True, True]:.4f}",
                         f"{t[False, True] / t[True, True]:.0f}x", f"{t[False, False]:.3f}",
                         f"{t[True, False]:.4f}", f"{t[False, False] / t[True, False]:.0f}x",
                         f"{dF:.1e}", f"{dJ:.1e}"])
            print("| " + " | ".join(rows[-1]) + " |", flush=True)
    head = ["harmonics", "N", "with J, Python [s CPU]", "with J, compiled [s CPU]", "speed-up",
            "forces only, Python [s CPU]", "compiled [s CPU]", "speed-up", "dF / max|F|",
            "dJ / max|J|"]
    print()
    print("| " + " | ".join(head) + " |")
    print("|" + "|".join("---" for _ in head) + "|")
    for r in rows:
        print("| " + " | ".join(r) + " |")
    if args.backbone:
        print()
        evaluate = aft.evaluate
        for comp in (False, True):
            aft.evaluate = lambda *p, comp=comp, **k: evaluate(*p, compiled=comp, **k)
            t0, c0 = time.perf_counter(), time.process_time()
            with threadpool_limits(1, user_api="blas"):
                b = epmc(s, mode=i, amplitudes=a_levels, harmonics=3)
            aft.evaluate = evaluate
            print(f"B1 backbone, harmonics 0..3, {a_levels.size} levels "
                  f"({int(b.converged.sum())} converged), {'compiled' if comp else 'Python'} "
                  f"march: CPU {time.process_time() - c0:.1f} s, wall "
                  f"{time.perf_counter() - t0:.1f} s, peak zeta {b.zeta.max():.5e}", flush=True)
    print(f"\nload average at the end {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
