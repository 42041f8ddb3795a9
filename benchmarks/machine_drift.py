"""Benchmark: how steady this machine's speed is.

Times a compiled loop that stays in the L1 cache (20,000 multiply-adds,
2,000 times) every 0.5 s and prints the times in ms.  On a steady machine
they agree to a few per cent; on the 2-core VM of docs/performance.md they
take one of two values about 1.9x apart and switch within seconds, which is
why benchmarks/reduced_speed.py interleaves the solvers it compares.
Usage::

    python benchmarks/machine_drift.py [--count 30]
"""

from __future__ import annotations

import argparse
import time

import numba
import numpy as np


@numba.njit(cache=True)
def _work(a, reps):
    s = 0.0
    for _ in range(reps):
        for i in range(a.shape[0]):
            s += a[i] * 1.0000001
    return s


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--count", type=int, default=30)
    args = ap.parse_args()
    a = np.ones(20_000)
    _work(a, 1)
    times = []
    for _ in range(args.count):
        t0 = time.perf_counter()
        _work(a, 2000)
        times.append(1e3 * (time.perf_counter() - t0))
        time.sleep(0.5)
    print("ms:", " ".join(f"{t:.0f}" for t in times))
    lo, hi = min(times), max(times)
    print(f"min {lo:.1f} ms, max {hi:.1f} ms, max/min {hi / lo:.2f}")


if __name__ == "__main__":
    main()
