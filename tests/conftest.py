"""The test session: helpers.py for the three tiers (unit/, verification/, system/), one
compiled thread per process, and the kernels compiled once before the workers start.

The suite runs one worker per core (pytest-xdist, ``-n auto`` in pyproject.toml),
a file each at a time, the files with slow tests first.  Every process runs numba
single-threaded: the workers, each with its own solver runs and study workers,
would otherwise share the cores between their threads, and a parallel region
that waits for a descheduled thread stalls the whole step (docs/performance.md,
"Threads and a busy machine").

numba's on-disk cache is not safe for two processes compiling different
signatures of one function at the same moment (an index can end up naming
the other process's code).  So before the workers start, the controller
compiles the kernels in their standard signatures once (a few seconds with
a warm cache, about half a minute with a cold one); the workers then load
them from the cache.
"""

from __future__ import annotations

import os

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

#: the case the warm-up compiles the kernels on (a small debonded beam)
WARM_UP = [
    "geometry.length_mm=100",
    "mesh.nx=20",
    "mesh.ny=2",
    "excitation.point_mm=[100,30,6]",
    "debond=[{interface=1, x_mm=[30,80], y_mm=[0,30]}]",
    "excitation.duration_s=0.001",
]


def _compile_kernels() -> None:
    from slipdamp.config import case_config
    from slipdamp.model import build_model
    from slipdamp.solver import KINDS, get_solver

    for kind in KINDS:
        cfg = case_config("pristine", [*WARM_UP, f"solver.kind={kind}"])
        model = build_model(cfg)
        solver = get_solver(kind)
        problem = solver.prepare(cfg, model)
        solver.advance(problem, solver.initial_state(model, problem), 2)


def pytest_configure(config) -> None:
    workers = getattr(config.option, "numprocesses", None)
    if workers and not hasattr(config, "workerinput"):  # the controller of a parallel run
        _compile_kernels()


def pytest_collection_modifyitems(session, config, items) -> None:
    """Files with slow tests first: with ``--dist loadfile`` each worker takes the
    next file as it becomes free, so the long files start early and the two
    workers finish together instead of one waiting on a long last file."""
    slow_files = {item.nodeid.split("::")[0] for item in items if item.get_closest_marker("slow")}
    items.sort(key=lambda item: item.nodeid.split("::")[0] not in slow_files)
