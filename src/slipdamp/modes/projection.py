"""The modes a transient run projects its response on: modal coordinates in both limits.

For a mass-normalised mode phi_j (phi_j^T M phi_j = 1) of either linear limit
of the interface, the modal coordinate of a displacement field u is::

    q_j = phi_j^T M u        (sqrt(kg) m)

and, for a motion of that mode alone at angular frequency omega with
amplitude A_j, the mode's energy is U_j = 1/2 omega^2 A_j^2 (J).  The
limits' modes are not the eigen-modes of the nonlinear beam, but a debond
that sticks moves in the stuck shape and one that is open in the open
shape: projecting on both and keeping, per label, the limit whose coordinate
carries more energy (analysis/modal_damping.py) follows the mode between
them.  The transient solvers record q_j at every sample (``modal/coordinate``
in results.h5) with the rows r_j = phi_j^T M of :attr:`ModalBasis.rows`.

A free decay starts from one of these shapes (:func:`initial_displacement`):
u(0) = a phi_j with a scaled so that the load point's displacement along the
load direction is the requested amplitude.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..config import mode_label
from ..errors import InputError, did_you_mean
from ..model import Model
from .eigen import LABELLED_MODES, solve_modes


@dataclass(frozen=True)
class ModalBasis:
    """Mass-normalised modes of the stuck and the open limit, side by side."""

    labels: tuple[str, ...]  #: mode labels (B1, T1, ...), one per column
    limits: tuple[str, ...]  #: "stuck" or "open", one per column
    frequencies_hz: np.ndarray  #: (n,) eigen-frequencies of the limit
    shapes: np.ndarray  #: (n_dofs, n) mass-normalised shapes phi_j
    mass: np.ndarray  #: (n_dofs,) the lumped mass M (kg)

    @property
    def n_modes(self) -> int:
        return len(self.labels)

    @property
    def rows(self) -> np.ndarray:
        """(n, n_dofs) projection rows phi_j^T M: q = rows @ u."""
        return np.ascontiguousarray((self.shapes * self.mass[:, None]).T)

    def column(self, label: str, limit: str = "stuck") -> int:
        """The column of mode ``label`` (any case) of ``limit``; InputError if there is none."""
        label = mode_label(label)
        for j, (lab, lim) in enumerate(zip(self.labels, self.limits, strict=True)):
            if lab == label and lim == limit:
                return j
        known = sorted({lab for lab, lim in zip(self.labels, self.limits, strict=True)
                        if lim == limit})
        raise InputError("excitation.mode", f"{label!r} is not among the {limit} limit's "
                         f"lowest {LABELLED_MODES} modes{did_you_mean(label, known)} "
                         f"({', '.join(known)})")


def modal_basis(model: Model, n_modes: int = LABELLED_MODES) -> ModalBasis:
    """The lowest ``n_modes`` modes of the stuck limit and, with contact pairs, the open one."""
    limits = ("stuck", "open") if model.pairs.n_pairs else ("stuck",)
    results = [solve_modes(model, n_modes, lim) for lim in limits]
    return ModalBasis(
        labels=tuple(lab for r in results for lab in r.labels),
        limits=tuple(r.limit for r in results for _ in r.labels),
        frequencies_hz=np.concatenate([r.frequencies_hz for r in results]),
        shapes=np.hstack([r.shapes for r in results]),
        mass=np.asarray(model.mass, dtype=float),
    )


def initial_displacement(model: Model, basis: ModalBasis, label: str,
                         amplitude_m: float) -> np.ndarray:
    """u(0) = a phi_j of the stuck-limit mode ``label``, with d . u_load = ``amplitude_m``.

    The stuck shape moves the twins of a debond together, so the interface
    starts closed and at zero slip; the free decay then finds its own state.
    """
    phi = basis.shapes[:, basis.column(label, "stuck")]
    dofs = 3 * model.load_node + np.arange(3)
    along = float(model.load_direction @ phi[dofs])
    if abs(along) < 1e-9 * np.abs(phi).max():
        raise InputError("excitation.mode", f"{label!r} does not move the load point along "
                         "the load direction; choose another mode or excitation.direction")
    return phi * (amplitude_m / along)
