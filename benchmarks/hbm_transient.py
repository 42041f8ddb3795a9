"""Harmonic balance against the reduced transient solver's steady state near B1.

For each frequency, ``slipdamp run`` with the reduced solver and a harmonic
force F cos(2 pi f t) at the load point integrates until the start-up has
decayed (Rayleigh alpha damps it as exp(-alpha t / 2)); the first harmonic of
the load-point displacement over the last ``--periods`` periods is fitted by
least squares.  The same model's HBM branch (nonlinear/hbm.py, harmonics
0..H) is interpolated at those frequencies.  Prints a markdown table of both
amplitudes, their difference and the wall times, and the ratio of the
transient cost of the stepped sine to the whole HBM curve.  Usage::

    python benchmarks/hbm_transient.py [--force 1.0] [--alpha 20] \
        [--frequencies 50,52,53,54,55,56,58] [--duration 1.0]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from threadpoolctl import threadpool_limits

from slipdamp.config import case_config
from slipdamp.model import build_model
from slipdamp.nonlinear.fe import fe_system
from slipdamp.nonlinear.hbm import hbm_frf
from slipdamp.record import results


def transient_amplitude(overrides: list[str], f_hz: float, duration: float, periods: int,
                        work: Path) -> tuple[float, float]:
    """(first-harmonic amplitude of the load-point displacement (m), wall time (s))."""
    out = work / f"run_{f_hz:g}"
    sets = overrides + [
        "solver.kind='reduced'", "excitation.kind='harmonic'",
        f"excitation.frequency_hz={f_hz}", f"excitation.duration_s={duration}",
    ]
    cmd = [sys.executable, "-m", "slipdamp", "run", "--case", "transverse-20", "--out", str(out),
           "--quiet", "--overwrite"]
    for s in sets:
        cmd += ["--set", s]
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True)
    wall = time.perf_counter() - t0
    rec = results.read(out / "results.h5", ["time", "response/displacement"])
    t, u = rec["time"], rec["response/displacement"]
    keep = t >= t[-1] - periods / f_hz
    w = 2 * np.pi * f_hz
    A = np.column_stack([np.ones(keep.sum()), np.cos(w * t[keep]), np.sin(w * t[keep])])
    c = np.linalg.lstsq(A, u[keep], rcond=None)[0]
    return float(np.hypot(c[1], c[2])), wall


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--force", type=float, default=1.0, help="force amplitude (N)")
    ap.add_argument("--alpha", type=float, default=20.0, help="Rayleigh alpha (1/s)")
    ap.add_argument("--clamping-mpa", type=float, default=0.01)
    ap.add_argument("--frequencies", default="50,52,53,54,55,56,58", help="Hz, comma-separated")
    ap.add_argument("--duration", type=float, default=1.0, help="transient run length (s)")
    ap.add_argument("--periods", type=int, default=10, help="periods fitted at the end")
    ap.add_argument("--harmonics", type=int, default=3)
    ap.add_argument("--f-end-hz", type=float, default=1000.0,
                    help="excitation.f_end_hz of the transient runs (sets its sample rate)")
    args = ap.parse_args()
    freqs = [float(f) for f in args.frequencies.split(",")]
    overrides = [
        f"contact.clamping_pressure_mpa={args.clamping_mpa}",
        f"solver.rayleigh_alpha_per_s={args.alpha}",
        f"excitation.amplitude_n={args.force}",
        f"excitation.f_end_hz={args.f_end_hz}",
    ]
    cfg = case_config("transverse-20", overrides)
    model = build_model(cfg)
    t0 = time.perf_counter()
    fe = fe_system(cfg, model)
    force = np.zeros(fe.n)
    force[fe.load_index] = args.force
    w = 2 * np.pi * np.array([min(freqs) * 0.98, max(freqs) * 1.02])
    with threadpool_limits(1, user_api="blas"):
        br = hbm_frf(fe.system, force, omega_range=tuple(w), harmonics=args.harmonics)
    t_hbm = time.perf_counter() - t0
    amp = br.amplitude(fe.load_index, 1)
    f_br = br.omega / (2 * np.pi)
    if np.any(np.diff(f_br) <= 0):
        print("note: the branch folds; interpolating on its first monotonic part")
    print(f"HBM: {len(f_br)} points, {t_hbm:.1f} s (reduction included), "
          f"{int((~br.stable).sum())} unstable, folds at {np.round(f_br[br.folds], 3).tolist()} Hz")
    print()
    print("| f (Hz) | HBM tip amplitude (mm) | transient (mm) | difference | transient wall (s) |")
    print("| --- | --- | --- | --- | --- |")
    total = 0.0
    with tempfile.TemporaryDirectory() as tmp:
        for f in freqs:
            a_tr, wall = transient_amplitude(overrides, f, args.duration, args.periods, Path(tmp))
            total += wall
            a_h = float(np.interp(f, f_br, amp))
            print(f"| {f:g} | {1e3 * a_h:.5f} | {1e3 * a_tr:.5f} | {100 * (a_tr / a_h - 1):+.2f} % "
                  f"| {wall:.1f} |")
    print()
    print(f"stepped sine, {len(freqs)} frequencies: {total:.0f} s; HBM curve ({len(f_br)} points): "
          f"{t_hbm:.1f} s; ratio {total / t_hbm:.1f} for {len(freqs)} points, "
          f"{total / len(freqs) * len(f_br) / t_hbm:.0f} for as many points as the HBM curve")


if __name__ == "__main__":
    main()
