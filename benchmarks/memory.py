"""Benchmark: peak memory of a run against its simulated duration.

Runs ``slipdamp run`` on ``--case`` for each duration in a fresh process and
reports the peak resident set size (getrusage of the child) and the size of
results.h5.  A run holds only the current chunk of the record in memory, so
the peak should not grow with the duration.  Usage::

    python benchmarks/memory.py [--case transverse-20] [--solver reduced] [--durations 0.25 0.5 1 2]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--case", default="transverse-20")
    ap.add_argument("--solver", default="reduced", choices=("reduced", "explicit"))
    ap.add_argument("--durations", type=float, nargs="+", default=[0.25, 0.5, 1.0, 2.0])
    args = ap.parse_args()
    print(f"case {args.case}, solver {args.solver}, {os.cpu_count()} cores")
    print(f"{'duration (s)':>12} {'peak RSS (MB)':>14} {'results.h5 (MB)':>16}")
    with tempfile.TemporaryDirectory() as tmp:
        for d in args.durations:
            out = Path(tmp) / f"d{d}"
            cmd = [sys.executable, "-c",
                   "import resource, sys; from slipdamp.cli import main; rc = main(sys.argv[1:]); "
                   "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, file=sys.stderr); "
                   "sys.exit(rc)",
                   "run", "--case", args.case, "--set", f'solver.kind="{args.solver}"',
                   "--set", f"excitation.duration_s={d}", "--out", str(out), "--quiet"]
            p = subprocess.run(cmd, capture_output=True, text=True)
            if p.returncode != 0:
                sys.exit(p.stderr)
            kb = int(p.stderr.strip().splitlines()[-1])
            size = (out / "results.h5").stat().st_size / 1e6
            print(f"{d:>12g} {kb / 1024:>14.0f} {size:>16.1f}")


if __name__ == "__main__":
    main()
