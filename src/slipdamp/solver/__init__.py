"""Transient solvers: explicit central difference (explicit.py, kernel.py) and the
reduced-order solver (reduced.py, reduced_kernel.py, interface_solve.py), with one interface:
``prepare(cfg, model)``, ``initial_state(model, problem)``, ``advance(problem,
state, n_samples)`` and the state type ``STATE``."""

from __future__ import annotations

from types import ModuleType


def solver_module(kind: str) -> ModuleType:
    """The module implementing ``solver.kind`` = ``kind``."""
    if kind == "reduced":
        from . import reduced

        return reduced
    from . import explicit

    return explicit
