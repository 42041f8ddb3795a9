"""Material damping of the transient solvers: Rayleigh, global and per layer, and modal ratios.

The physical (material) damping is viscous, C = sum over the layers l of::

    C_l = a_l M_l + b_l K_l,        a_l = alpha + alpha_l (1/s),   b_l = beta + beta_l (s)

with M_l, K_l the lumped mass and stiffness assembled over layer l's elements
(model/assembly.py :func:`assemble_layer_weighted`), alpha, beta the global
``solver.rayleigh_alpha_per_s``, ``solver.rayleigh_beta_s`` and alpha_l, beta_l
the per-layer ``material.rayleigh_alpha_per_s``, ``material.rayleigh_beta_s``
(0 when not given).  When every layer has the same a_l (or b_l) the sum is
a M (b K) exactly, and the solvers take that scalar path: equal per-layer
coefficients are the global Rayleigh damping bit for bit.

The reduced solver adds constant modal damping ratios zeta_i
(``solver.modal_damping_ratio``) to its kept modes, c_i = 2 zeta_i omega_i
(:func:`modal_ratios`).  The explicit solver has no modes to give them to.

The frequency-domain solvers (nlmodes, hbm: nonlinear/fe.py) take the same
damping on their reduced coordinates: C_r = T^T C T (a M_r + b K_r when every
layer has the same coefficients) plus 2 zeta_i omega_i on each kept mode.

Per mode the damping is c_jj = phi_j^T C phi_j (1/s) for a mass-normalised
phi_j (:func:`projection_damping`): results.h5 stores it for every projection
mode (``modal/damping``), and the analysis books c_jj x_j'^2 of a mode as its
material dissipation (analysis/modal_damping.py).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ..config.schema import Config
from ..errors import InputError
from ..model import Model
from ..model.assembly import assemble_layer_weighted


@dataclass(frozen=True)
class LayerRayleigh:
    """Rayleigh coefficients of every layer, the global ones included (SI units)."""

    alpha: np.ndarray  #: (n_layers,) a_l = alpha + alpha_l, mass-proportional (1/s)
    beta: np.ndarray  #: (n_layers,) b_l = beta + beta_l, stiffness-proportional (s)

    @property
    def uniform_alpha(self) -> bool:
        """Every layer has the same a_l: the mass part is a_0 M."""
        return bool(np.all(self.alpha == self.alpha[0]))

    @property
    def uniform_beta(self) -> bool:
        """Every layer has the same b_l: the stiffness part is b_0 K."""
        return bool(np.all(self.beta == self.beta[0]))

    @property
    def alpha_max(self) -> float:
        return float(self.alpha.max())

    @property
    def beta_max(self) -> float:
        return float(self.beta.max())

    @property
    def any(self) -> bool:
        """Whether there is any Rayleigh damping at all."""
        return bool(np.any(self.alpha > 0) or np.any(self.beta > 0))


def layer_rayleigh(cfg: Config, n_layers: int) -> LayerRayleigh:
    """a_l = alpha + alpha_l and b_l = beta + beta_l of the config's ``n_layers`` layers."""
    s, m = cfg.solver, cfg.material
    alpha_l = np.zeros(n_layers) if m.rayleigh_alpha_per_s is None else m.rayleigh_alpha_per_s
    beta_l = np.zeros(n_layers) if m.rayleigh_beta_s is None else m.rayleigh_beta_s
    return LayerRayleigh(
        alpha=s.rayleigh_alpha_per_s + np.asarray(alpha_l, dtype=float),
        beta=s.rayleigh_beta_s + np.asarray(beta_l, dtype=float),
    )


def model_layers(model: Model) -> int:
    """Number of layers of the model's mesh."""
    return int(model.mesh.element_layer.max()) + 1


def layer_matrices(model: Model, stiffness_weight, mass_weight) -> tuple[sp.csr_matrix,
                                                                           np.ndarray]:
    """sum_l w_l K_l (CSR, K's pattern) and sum_l v_l m_l (per dof) of the model's layers."""
    mesh = model.mesh
    return assemble_layer_weighted(
        mesh.nodes, mesh.elements, mesh.element_layer, model.layer_stiffness(),
        model.material.rho, stiffness_weight, mass_weight,
    )


def damping_matrix(model: Model, lr: LayerRayleigh) -> sp.csr_matrix:
    """C = sum_l (a_l M_l + b_l K_l) (CSR, N s/m); the uniform parts as a_0 M, b_0 K."""
    n = model.n_dofs
    if lr.uniform_beta:
        C = lr.beta[0] * model.K
    else:
        C, _ = layer_matrices(model, lr.beta, np.zeros(lr.beta.size))
    if lr.uniform_alpha:
        c_m = lr.alpha[0] * model.mass
    else:
        _, c_m = layer_matrices(model, np.zeros(lr.alpha.size), lr.alpha)
    return (C + sp.diags(c_m, shape=(n, n))).tocsr()


def modal_rayleigh(model: Model, lr: LayerRayleigh, omega2: np.ndarray,
                   phi: np.ndarray) -> np.ndarray:
    """c_i = phi_i^T C phi_i (1/s) of mass-normalised eigen-modes ``phi`` (n_dofs, n) of
    (K, M) with eigenvalues ``omega2``: a_0 + b_0 omega_i^2 for the uniform parts (exactly
    the global Rayleigh damping's), the layers' sums otherwise (the diagonal of the modal
    damping matrix; :func:`modal_coupling` measures what it leaves out)."""
    n_layers = lr.alpha.size
    if lr.uniform_alpha:
        c = lr.alpha[0] + np.zeros(omega2.size)
    else:
        _, c_m = layer_matrices(model, np.zeros(n_layers), lr.alpha)
        c = np.einsum("ij,i,ij->j", phi, c_m, phi)
    if lr.uniform_beta:
        return c + lr.beta[0] * omega2
    C_K, _ = layer_matrices(model, lr.beta, np.zeros(n_layers))
    return c + np.einsum("ij,ij->j", phi, np.asarray(C_K @ phi))


def projection_damping(C: sp.spmatrix, rows: np.ndarray, mass: np.ndarray) -> np.ndarray:
    """c_jj = phi_j^T C phi_j (1/s) of the modes whose projection rows r_j = phi_j^T M are
    ``rows`` (n_modal, n_dofs): phi_j = M^-1 r_j with the lumped mass ``mass``."""
    phi = (np.asarray(rows, dtype=float) / mass[None, :]).T
    if phi.shape[1] == 0:
        return np.zeros(0)
    return np.einsum("ij,ij->j", phi, np.asarray(C @ phi))


def modal_coupling(C: sp.spmatrix, phi: np.ndarray) -> tuple[float, tuple[int, int]]:
    """The largest |c_ij| / sqrt(c_ii c_jj), i != j, of the modal damping matrix
    Phi^T C Phi of the mass-normalised modes ``phi`` (n_dofs, n), and its (i, j): the
    coupling a diagonal modal damping leaves out (0 for Rayleigh damping of one layer)."""
    c = phi.T @ np.asarray(C @ phi)
    d = np.sqrt(np.abs(np.diag(c)))
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.abs(c) / np.outer(d, d)
    r[~np.isfinite(r)] = 0.0
    np.fill_diagonal(r, 0.0)
    k = int(np.argmax(r))
    return float(r.flat[k]), (k // r.shape[1], k % r.shape[1])


def coupling_index(C: sp.spmatrix, phi: np.ndarray, omega2: np.ndarray
                   ) -> tuple[float, tuple[int, int]]:
    """The largest eps_ij = |c_ij| max(omega_i, omega_j) / |omega_i^2 - omega_j^2|, i != j,
    of the modes ``phi`` (eigenvalues ``omega2``), and its (i, j).

    The coupling force c_ij q_j' of mode j ringing at omega_j drives mode i to
    eps_ij times q_j (first order, away from mode i's resonance): the relative
    error of the diagonal modal damping in the response.  Equal frequencies give
    inf (coupling then matters at any c_ij).
    """
    c = phi.T @ np.asarray(C @ phi)
    w = np.sqrt(omega2)
    with np.errstate(divide="ignore", invalid="ignore"):
        e = np.abs(c) * np.maximum(w[:, None], w[None, :]) / np.abs(omega2[:, None]
                                                                    - omega2[None, :])
    np.fill_diagonal(e, 0.0)
    e[np.isnan(e)] = 0.0
    k = int(np.argmax(e))
    return float(e.flat[k]), (k // e.shape[1], k % e.shape[1])


def modal_ratios(cfg: Config, n_modes: int, cutoff: str = "solver.mode_cutoff_hz"
                 ) -> np.ndarray:
    """zeta_i of the ``n_modes`` kept open-interface modes (lowest first): the one
    value for all, or the list with its last entry repeated above its end; zeros when
    ``solver.modal_damping_ratio`` is not given.  A list longer than the kept modes is
    refused (InputError naming the key; ``cutoff`` names what sets the kept modes: the
    reduced solver's ``solver.mode_cutoff_hz``, the frequency-domain jobs' ``--cutoff-hz``).
    """
    z = cfg.solver.modal_damping_ratio
    if z is None:
        return np.zeros(n_modes)
    if not isinstance(z, list):
        return np.full(n_modes, float(z))
    if len(z) > n_modes:
        raise InputError(
            "solver.modal_damping_ratio",
            f"has {len(z)} entries but {n_modes} modes are kept below {cutoff}",
        )
    out = np.full(n_modes, float(z[-1]))
    out[: len(z)] = z
    return out
