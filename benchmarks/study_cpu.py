"""Benchmark: CPU utilisation of a study on local workers.

Runs a built-in study (default: the quick cof study, 9 cases) into a fresh
directory and prints the wall time, the CPU time of the worker processes
(getrusage of the children, after the pool has shut down) and the
utilisation CPU / (wall x cores).  Usage::

    python benchmarks/study_cpu.py [--study cof] [--full] [--workers N] [--out DIR]
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import tempfile
import time
from pathlib import Path

from slipdamp.jobs.study import study_job
from slipdamp.studies import builtin_study, study_from_dict


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--study", default="cof")
    ap.add_argument("--full", action="store_true", help="the full study, not the quick variant")
    ap.add_argument("--workers", type=int, default=os.cpu_count())
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    out = Path(args.out or tempfile.mkdtemp(prefix="slipdamp-study-"))
    if out.exists():
        shutil.rmtree(out)
    study = study_from_dict(builtin_study(args.study, quick=not args.full), name=args.study)
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    statuses, _ = study_job(study, out, workers=args.workers, progress=True)
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    cores = os.cpu_count() or 1
    walls = [s.wall_time_s for s in statuses.values() if s.wall_time_s]
    print(
        f"study {args.study} ({'full' if args.full else 'quick'}), {len(statuses)} cases, "
        f"{args.workers} workers, {cores} cores"
    )
    print(
        f"wall time {wall:.1f} s; worker CPU time {cpu:.1f} s; "
        f"utilisation {cpu / (wall * cores):.0%} of {cores} cores"
    )
    print(
        f"case wall times: min {min(walls):.1f} s, max {max(walls):.1f} s, sum {sum(walls):.1f} s"
    )


if __name__ == "__main__":
    main()
