"""The harmonics nlmodes chooses, against harmonics 0..11, and what the choice costs.

For each case (default transverse-20 and cfrp-transverse-20, both at a clamping
pressure of 0.05 MPa) and mode (default B1, B2, T1) the nlmodes job runs with
its defaults (automatic levels, EPMC with the harmonics chosen,
nonlinear/truncation.py) and its wall time is measured (BLAS on one thread, as
the job runs it).  The reference is harmonics 0..11 (N = 176) at the level of
the default's damping peak and at its neighbour of larger damping, each solved
from the default's solution there; its peak is the larger of the two.  Printed
as a markdown table: the default's peak damping ratio, the harmonic set it
chose there, its estimated truncation error, the reference's peak and the
relative difference, the scan's own (0..3) value there against the
reference, and the wall and CPU times (the CPU time of the job, one thread:
its wall time on an idle machine; the wall time depends on the load).

Usage::

    python benchmarks/harmonic_choice.py [--cases transverse-20 cfrp-transverse-20]
        [--modes B1 B2 T1] [--clamping-mpa 0.05] [--reference 11]
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np
from threadpoolctl import threadpool_limits

from slipdamp.config import case_config
from slipdamp.jobs.nlmodes import prepare_nlmodes, run_nlmodes
from slipdamp.model import build_model
from slipdamp.nonlinear.epmc import Start, epmc
from slipdamp.nonlinear.fe import fe_system


def set_name(orders) -> str:
    o = list(orders)
    if o == list(range(o[-1] + 1)):
        return f"0..{o[-1]}"
    return "0..3, odd to " + str(o[-1]) if o[:4] == [0, 1, 2, 3] else ",".join(map(str, o))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", nargs="+", default=["transverse-20", "cfrp-transverse-20"])
    ap.add_argument("--modes", nargs="+", default=["B1", "B2", "T1"])
    ap.add_argument("--clamping-mpa", type=float, default=0.05)
    ap.add_argument("--reference", type=int, default=11, help="reference harmonics 0..H")
    args = ap.parse_args()
    print(f"# Harmonics chosen by nlmodes against 0..{args.reference} ({platform.node()}, "
          f"{os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f} at the start)\n")
    rows = []
    for case in args.cases:
        cfg = case_config(case, [f"contact.clamping_pressure_mpa={args.clamping_mpa}"])
        model = build_model(cfg)
        fe = fe_system(cfg, model)
        print(f"{case}: {fe.n} coordinates, {fe.n_pairs} pairs", flush=True)
        for label in args.modes:
            setup = prepare_nlmodes(cfg, label, model=model, fe=fe)
            c0 = time.process_time()
            res = run_nlmodes(setup)
            cpu = time.process_time() - c0
            b = res.backbone
            z_ok = np.where(b.converged, b.zeta, -np.inf)
            k = int(np.argmax(z_ok))
            nb = [i for i in (k - 1, k + 1) if 0 <= i < b.amplitude.size and b.converged[i]]
            levels = [k] + ([max(nb, key=lambda i: b.zeta[i])] if nb else [])
            t0 = time.perf_counter()
            ref = []
            with threadpool_limits(1, user_api="blas"):
                for i in levels:
                    hs = b.level_harmonics[i]
                    st = Start(b.harmonics, b.X[i], float(b.omega[i]),
                               2.0 * float(b.omega[i] * b.zeta[i]))
                    r = epmc(fe.system, mode=setup.mode, amplitudes=b.amplitude[i:i + 1],
                             harmonics=args.reference, start=st)
                    ref.append((i, float(r.zeta[0]), float(r.omega[0]), bool(r.converged[0]),
                                hs))
            t_ref = time.perf_counter() - t0
            ok_ref = [x for x in ref if x[3]]
            i_r, z_r, w_r, _, _ = max(ok_ref, key=lambda x: x[1]) if ok_ref else ref[0]
            scan_peak = None
            if b.zeta_error is not None:
                # the scan's (0..3) value at the peak level, solved again from the result
                scan = epmc(fe.system, mode=setup.mode, amplitudes=b.amplitude[k:k + 1],
                            harmonics=3, start=Start(b.harmonics, b.X[k], float(b.omega[k]),
                                                     2.0 * float(b.omega[k] * b.zeta[k])))
                scan_peak = float(scan.zeta[0])
            e = b.zeta_error[k] if b.zeta_error is not None else float("nan")
            rows.append([
                case, label, f"{b.amplitude.size}", f"{int(b.converged.sum())}", str(k),
                f"{b.zeta[k]:.5e}", set_name(b.level_harmonics[k]), f"{100 * e:.2f} %",
                f"{z_r:.5e} (level {i_r})", f"{100 * (b.zeta[k] / z_r - 1):+.2f} %",
                "-" if scan_peak is None else f"{100 * (scan_peak / z_r - 1):+.1f} %",
                f"{(b.omega[k] / w_r - 1):+.1e}" if i_r == k else "-",
                f"{res.wall_time_s:.1f}", f"{cpu:.1f}", f"{t_ref:.0f}",
            ])
            print("| " + " | ".join(rows[-1]) + " |", flush=True)
    print()
    head = ["case", "mode", "levels", "converged", "peak level", "zeta (default)",
            "harmonics there", "estimated error", f"zeta (0..{args.reference})",
            "default vs ref", "0..3 there vs ref", "f vs ref", "nlmodes wall [s]",
            "nlmodes CPU [s]", "reference wall [s]"]
    print("| " + " | ".join(head) + " |")
    print("|" + "|".join("---" for _ in head) + "|")
    for r in rows:
        print("| " + " | ".join(r) + " |")
    print(f"\nload average at the end {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
