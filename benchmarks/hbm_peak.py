"""Peak of a friction-damped forced response: fixed-step against controlled continuation.

For Jenkins oscillators x'' + c x' + k x + f_J = f cos(omega t) (m = 1, k = 1,
kt = 1), the forced response over 0.8-2.0 rad/s by ``hbm_frf``

* with the fixed step rule of earlier versions (StepControl.fixed(): first
  step 0.02, growth 1.5 after an easy corrector, at most 0.1, no error
  control), its peak the largest computed point;
* with the default step control (continuation.py) and the located peak;

against the peak of a converged time integration (tests/jenkins_steady.py:
event-located stick/slip phases, shooting to the periodic steady state,
first harmonic by Fourier projection), maximised over the frequency by
Brent's method to 1e-6 rad/s.  Prints a markdown table: points, wall time,
peak amplitude and frequency errors of each rule.  Usage::

    python benchmarks/hbm_peak.py [--harmonics 7]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
from scipy.optimize import minimize_scalar
from threadpoolctl import threadpool_limits

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from jenkins_steady import Oscillator, steady_first_harmonic  # noqa: E402

from slipdamp.nonlinear import Jenkins, System, hbm_frf  # noqa: E402
from slipdamp.nonlinear.continuation import StepControl  # noqa: E402

BAND = (0.8, 2.0)
#: (name, oscillator): the test's (tests/verification/test_hbm_continuation.py), and
#: two with lighter viscous damping (all with fs = 0.05 N: k = 1, kt = 1)
CASES = [
    ("c = 0.05, f = 0.04", Oscillator(1.0, 1.0, 0.05, 0.05, 0.04)),
    ("c = 0.02, f = 0.02", Oscillator(1.0, 1.0, 0.05, 0.02, 0.02)),
    ("c = 0.01, f = 0.04", Oscillator(1.0, 1.0, 0.05, 0.01, 0.04)),
]


def system(osc: Oscillator) -> System:
    k, kt, fs, c, _ = osc
    return System(np.eye(1), k * np.eye(1), C=c * np.eye(1)).add(Jenkins([1.0], kt, fs))


def trace(osc: Oscillator, harmonics: int, control: StepControl | None):
    """(branch, wall time) of hbm_frf with the given step control (None: defaults)."""
    t0 = time.perf_counter()
    kw = {} if control is None else {"step_control": control}
    br = hbm_frf(system(osc), np.array([osc.f]), omega_range=BAND, harmonics=harmonics, **kw)
    return br, time.perf_counter() - t0


def sampled_peak(br) -> tuple[float, float, int]:
    """(omega, amplitude) of the largest computed point, the located peaks left out,
    and the number of points without them."""
    keep = np.setdiff1d(np.arange(br.omega.size), [p.index for p in br.peaks])
    a = br.amplitude(0)[keep]
    i = int(np.argmax(a))
    return float(br.omega[keep][i]), float(a[i]), int(keep.size)


def reference(osc: Oscillator, omega: float) -> float:
    """|X_1| of the time integration's steady state (RuntimeError unless periodic to 1e-9)."""
    a, res = steady_first_harmonic(osc, omega)
    if not res < 1e-9:
        raise RuntimeError(f"no periodic steady state at {omega} rad/s (residual {res:.2g})")
    return a


def reference_peak(osc: Oscillator, omega_guess: float) -> tuple[float, float]:
    """(omega, |X_1|) of the time integration's peak near ``omega_guess``."""
    res = minimize_scalar(lambda w: -reference(osc, w),
                          bounds=(0.97 * omega_guess, 1.03 * omega_guess), method="bounded",
                          options={"xatol": 1e-6})
    return float(res.x), float(-res.fun)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--harmonics", type=int, default=7, help="harmonics 0..H of both rules")
    args = ap.parse_args()
    rows = []
    with threadpool_limits(1, user_api="blas"):
        for name, osc in CASES:
            old, t_old = trace(osc, args.harmonics, StepControl.fixed())
            w_old, a_old, n_old = sampled_peak(old)
            new, t_new = trace(osc, args.harmonics, None)
            pk = max(new.peaks, key=lambda p: p.amplitude)
            t0 = time.perf_counter()
            w_ref, a_ref = reference_peak(osc, pk.omega)
            t_ref = time.perf_counter() - t0
            rows.append((name, n_old, t_old, a_old / a_ref - 1, w_old / w_ref - 1,
                         new.omega.size, t_new, pk.amplitude / a_ref - 1, pk.omega / w_ref - 1,
                         w_ref, a_ref, t_ref))
            print(f"{name}: reference peak {a_ref:.6g} at {w_ref:.6f} rad/s ({t_ref:.1f} s)",
                  flush=True)
    print()
    print(f"harmonics 0..{args.harmonics}, band {BAND[0]}-{BAND[1]} rad/s")
    print()
    print("| oscillator | fixed step: points, time | peak amplitude | peak frequency "
          "| controlled: points, time | peak amplitude | peak frequency |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for (name, n_o, t_o, ea_o, ew_o, n_n, t_n, ea_n, ew_n, *_) in rows:
        print(f"| {name} | {n_o}, {t_o:.1f} s | {100 * ea_o:+.2f} % | {100 * ew_o:+.3f} % "
              f"| {n_n}, {t_n:.1f} s | {100 * ea_n:+.3f} % | {100 * ew_n:+.3f} % |")


if __name__ == "__main__":
    main()
