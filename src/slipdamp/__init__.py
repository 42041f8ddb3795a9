"""slipdamp: friction-induced modal dissipation in laminated beams with debonding.

The command line (``slipdamp``) is a thin layer over the jobs in
:mod:`slipdamp.jobs`; the layers below them (model, modes, solver, analysis,
record) are plain functions and dataclasses a notebook can call directly.
"""

from ._numba_cache import configure as _configure_numba_cache
from ._version import __version__

_configure_numba_cache()


def load(run_dir):
    """A run's record as an xarray Dataset.

    Parameters
    ----------
    run_dir : str or Path
        A run directory (``slipdamp run ... --out DIR``).

    Returns
    -------
    xarray.Dataset
        Every dataset of DIR/results.h5 as a variable named by its path with
        ``/`` replaced by ``_``, with its dimensions and units
        (:mod:`slipdamp.record.xr`).
    """
    from .record.xr import load as _load

    return _load(run_dir)


__all__ = ["__version__", "load"]
