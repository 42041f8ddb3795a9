"""Speed and memory of `identify ring-down` on a long free decay.

A 10-minute decay sampled at 10 kHz (6 M samples: a 40-Hz mode with the
micro-slip backbone of tests/unit/test_measure.py, a second mode and noise 40 dB
below the start) is identified in memory (TimeSeries in, Backbone out) and from a
binary UFF 58 file written by pyuff (read + identify, as the command does).
Each in a fresh process, so that its peak memory (ru_maxrss) is its own.

    python benchmarks/identify_speed.py
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

FS, DURATION, F0 = 10_000.0, 600.0, 40.0


def signal(n: int) -> tuple[np.ndarray, np.ndarray]:
    """x(t) (m) of a decay whose damping ratio rises from 0.2 % at rest to 0.5 % near
    2 mm, its frequency 2 % lower at large amplitude (closed-form phase integral by
    a fine cumulative sum: the benchmark measures the identification, not this)."""
    t = np.arange(n) / FS
    a = np.empty(n)
    a_k, dt = 10.0, 1.0 / FS
    # amplitude by an exponential step per sample (exact for a constant rate)
    zeta = lambda a: 0.002 + 0.003 * a / (a**2 / 4 + 1.0)  # noqa: E731
    omega = lambda a: 2 * np.pi * F0 * (1 - 0.02 * a / (a + 1.0))  # noqa: E731
    block = 1000
    for s in range(0, n, block):
        e = min(n, s + block)
        a[s:e] = a_k * np.exp(-zeta(a_k) * omega(a_k) * dt * np.arange(e - s))
        a_k = a[e - 1] * np.exp(-zeta(a[e - 1]) * omega(a[e - 1]) * dt)
    theta = np.cumsum(omega(a)) * dt
    x = 1e-3 * a * np.cos(theta)
    x += 2e-3 * np.exp(-0.004 * 2 * np.pi * 150 * t) * np.cos(2 * np.pi * 150 * t)
    x += np.random.default_rng(0).normal(0, 1e-3 * 10 / np.sqrt(2) * 1e-2, n)
    return t, x


def child(kind: str, path: str) -> None:
    from slipdamp.measure import TimeSeries, identify_ring_down, read_measurement, select_channel

    if kind == "memory":
        t, x = signal(int(FS * DURATION))
        t0 = time.perf_counter()
        b = identify_ring_down(TimeSeries(t, x, "displacement", name="x"))
    else:
        t0 = time.perf_counter()
        series = select_channel(read_measurement(path), None, TimeSeries)
        b = identify_ring_down(series)
    wall = time.perf_counter() - t0
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # MB (Linux: kB)
    print(json.dumps({"kind": kind, "wall_s": wall, "peak_mb": peak,
                      "points": int(b.amplitude_mm.size),
                      "amplitude_mm": [float(b.amplitude_mm.min()), float(b.amplitude_mm.max())]}))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--child", nargs=2, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        child(*args.child)
        return
    import pyuff

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "decay.uff"
        t, x = signal(int(FS * DURATION))
        pyuff.UFF(str(path)).write_sets([pyuff.prepare_58(
            binary=1, func_type=1, id1="tip displacement", rsp_node=1, rsp_dir=3, ref_node=1,
            ref_dir=3, data=x, x=t, abscissa_spec_data_type=17, abscissa_axis_units_lab="s",
            ordinate_spec_data_type=8, ordinate_len_unit_exp=1, ordinate_axis_units_lab="m",
            orddenom_spec_data_type=0, z_axis_spec_data_type=0)], mode="add")
        del t, x
        print(f"{int(FS * DURATION):,} samples ({DURATION:g} s at {FS:g} Hz); "
              f"UFF 58b file {path.stat().st_size / 1e6:.0f} MB")
        for kind in ("memory", "file"):
            out = subprocess.run([sys.executable, __file__, "--child", kind, str(path)],
                                 check=True, capture_output=True, text=True).stdout
            r = json.loads(out.strip().splitlines()[-1])
            print(f"{kind:>7}: {r['wall_s']:.2f} s, peak memory {r['peak_mb']:.0f} MB "
                  f"(the process), {r['points']} points from {r['amplitude_mm'][1]:.3g} to "
                  f"{r['amplitude_mm'][0]:.3g} mm")


if __name__ == "__main__":
    main()
