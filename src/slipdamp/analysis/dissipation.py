"""Frictional dissipated energy, its power, and hysteresis-loop areas.

* FDE E_f(t): cumulative frictional work, sum over pairs of the traction
  times the slip increment, elastic slip excluded (ABAQUS's ALLFD); the
  solver books it in ``energy/friction`` (J).
* AFDP = E_f(T) / T (paper Eq. 23), W.
* Loop area W = integral F dg over a record of tangential relative
  displacement g (m) and friction force F (N) on the upper face along g:
  the work absorbed by the interface (J), positive when energy is
  dissipated.  Over closed loops the elastic slip stores nothing and W is
  the frictional work; over an open record W also holds the change of the
  energy stored in the elastic slip.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError


def afdp(fde: np.ndarray | float, duration_s: float) -> float:
    """Average frictional dissipated power E_f(T) / T (Eq. 23), W.

    Parameters
    ----------
    fde : array or float
        The FDE history E_f(t) (J; its last value is used) or E_f(T) itself.
    duration_s : float
        T, the record's duration (s).

    >>> afdp([0.0, 1e-3, 4.3e-3], 2.0)
    0.00215
    """
    if not duration_s > 0:
        raise InputError("duration_s", f"must be > 0, got {duration_s}")
    e = np.asarray(fde, float)
    if e.size == 0 or not np.isfinite(e.reshape(-1)[-1]):
        raise InputError("fde", "empty or not finite")
    return float(e.reshape(-1)[-1] / duration_s)


def hysteresis_area(slip: np.ndarray, force: np.ndarray) -> float:
    """Signed loop area sum_k (F_k + F_k+1)/2 (g_k+1 - g_k), J (trapezoidal integral of F dg).

    ``slip`` and ``force`` have time on axis 0 and equal shapes; trailing axes
    (components, pairs) are summed: the total work.
    """
    g = np.asarray(slip, float)
    F = np.asarray(force, float)
    if g.shape != F.shape:
        raise InputError("slip, force", f"shapes differ ({g.shape} vs {F.shape})")
    if g.ndim < 1 or g.shape[0] < 2:
        raise InputError("slip, force", "need at least two samples")
    if not (np.all(np.isfinite(g)) and np.all(np.isfinite(F))):
        raise InputError("slip, force", "contain NaN or infinite values")
    return float(np.sum(0.5 * (F[1:] + F[:-1]) * np.diff(g, axis=0)))
