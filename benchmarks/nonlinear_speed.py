"""Speed of the frequency-domain solvers on the default debonded beam.

Times, on transverse-20 with a clamping pressure (one process, BLAS on one
thread as the jobs run it):

1. the reduction of the FE model to the frequency-domain system (nonlinear/fe.py);
2. the EPMC backbone of B1 at ``--levels`` automatic amplitudes (nlmodes job);
3. the HBM forced response over B1 +/- 10 % at one force (hbm_frf);
4. one steady state of the same force at the B1 frequency by the reduced
   transient solver (``slipdamp run``, harmonic force, integrated until the
   start-up has decayed to 1e-3: 2 ln(1000) / alpha seconds), and from it
   the cost of a stepped sine with as many points as the HBM curve.

Usage::

    python benchmarks/nonlinear_speed.py [--force 0.1] [--alpha 20] [--levels 30]
"""

from __future__ import annotations

import argparse
import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from threadpoolctl import threadpool_limits

from slipdamp.config import case_config
from slipdamp.jobs.nlmodes import prepare_nlmodes, run_nlmodes
from slipdamp.model import build_model
from slipdamp.nonlinear.fe import fe_system
from slipdamp.nonlinear.hbm import hbm_frf


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--force", type=float, default=0.1, help="force amplitude (N)")
    ap.add_argument("--alpha", type=float, default=20.0, help="Rayleigh alpha (1/s)")
    ap.add_argument("--clamping-mpa", type=float, default=0.01)
    ap.add_argument("--levels", type=int, default=30)
    ap.add_argument("--harmonics", type=int, default=3)
    ap.add_argument("--skip-transient", action="store_true")
    args = ap.parse_args()
    overrides = [f"contact.clamping_pressure_mpa={args.clamping_mpa}",
                 f"solver.rayleigh_alpha_per_s={args.alpha}"]
    cfg = case_config("transverse-20", overrides)
    model = build_model(cfg)
    print(f"transverse-20, clamping {args.clamping_mpa} MPa, Rayleigh alpha {args.alpha} 1/s, "
          f"harmonics 0..{args.harmonics}")

    t0 = time.perf_counter()
    fe = fe_system(cfg, model)
    t_red = time.perf_counter() - t0
    print(f"reduction: {fe.n} coordinates ({fe.n_modes} modes, {fe.n_pairs} pairs), {t_red:.1f} s")

    setup = prepare_nlmodes(cfg, "B1", harmonics=args.harmonics, levels=args.levels, model=model)
    res = run_nlmodes(setup)
    b = res.backbone
    print(f"EPMC B1: {b.amplitude.size} levels, {int(b.converged.sum())} converged, "
          f"{res.wall_time_s:.1f} s; f {b.omega[0] / 2 / np.pi:.3f} -> "
          f"{b.omega[-1] / 2 / np.pi:.3f} Hz, zeta max {100 * b.zeta.max():.3f} %")

    w1 = float(fe.system.stuck_modes().omega[setup.mode])
    force = np.zeros(fe.n)
    force[fe.load_index] = args.force
    t0 = time.perf_counter()
    with threadpool_limits(1, user_api="blas"):
        br = hbm_frf(fe.system, force, omega_range=(0.9 * w1, 1.1 * w1),
                     harmonics=args.harmonics)
    t_hbm = time.perf_counter() - t0
    amp = br.amplitude(fe.load_index)
    i = int(np.argmax(amp))
    print(f"HBM B1 +/- 10 %, {args.force} N: {br.omega.size} points, {t_hbm:.1f} s; "
          f"peak {1e3 * amp[i]:.4f} mm at {br.omega[i] / 2 / np.pi:.3f} Hz, "
          f"{int((~br.stable).sum())} unstable points, {br.folds.size} folds")
    if args.skip_transient:
        return

    duration = 2.0 * math.log(1000.0) / args.alpha
    f_hz = w1 / (2 * np.pi)
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [sys.executable, "-m", "slipdamp", "run", "--case", "transverse-20", "--quiet",
               "--out", str(Path(tmp) / "run")]
        for s in overrides + ["solver.kind='reduced'", "excitation.kind='harmonic'",
                              f"excitation.frequency_hz={f_hz}",
                              f"excitation.amplitude_n={args.force}",
                              f"excitation.duration_s={duration}"]:
            cmd += ["--set", s]
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True)
        t_tr = time.perf_counter() - t0
    print(f"reduced transient, one steady state ({duration:.2f} s simulated at the default "
          f"sample rate, analysis included): {t_tr:.1f} s")
    print(f"stepped sine with {br.omega.size} points: {t_tr * br.omega.size:.0f} s, "
          f"{t_tr * br.omega.size / t_hbm:.0f}x the HBM curve")


if __name__ == "__main__":
    main()
