"""Benchmark: peak memory of a run against its simulated duration.

Runs ``--case`` for each duration in a fresh process, once without and once
with the analysis stage, and reports the peak resident set size (getrusage
in the child) and the size of results.h5.  The time loop holds only the
current chunk of the record in memory, so its peak should not grow with the
duration; the analysis reads the whole record.  Usage::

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
    print(f"{'duration (s)':>12} {'time loop only (MB)':>20} {'with analysis (MB)':>19} "
          f"{'results.h5 (MB)':>16}")
    child = (
        "import resource, sys; from pathlib import Path; from slipdamp.config import case_config; "
        "from slipdamp.jobs.run import run; cfg = case_config(sys.argv[1], sys.argv[4:]); "
        "run(cfg, Path(sys.argv[2]), progress=False, analyze=sys.argv[3] == '1'); "
        "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)"
    )
    with tempfile.TemporaryDirectory() as tmp:
        for d in args.durations:
            peaks = []
            for analyze in ("0", "1"):
                out = Path(tmp) / f"d{d}-{analyze}"
                sets = [f'solver.kind="{args.solver}"', f"excitation.duration_s={d}"]
                p = subprocess.run([sys.executable, "-c", child, args.case, str(out), analyze,
                                    *sets], capture_output=True, text=True)
                if p.returncode != 0:
                    sys.exit(p.stderr)
                peaks.append(int(p.stdout.strip().splitlines()[-1]) / 1024)
            size = (out / "results.h5").stat().st_size / 1e6
            print(f"{d:>12g} {peaks[0]:>20.0f} {peaks[1]:>19.0f} {size:>16.1f}")

if __name__ == "__main__":
    main()
