"""8-node hexahedron with incompatible modes (Wilson-Taylor, as C3D8I).

Displacement field, natural coordinates xi = (xi, eta, zeta) in [-1, 1]^3::

    u(xi) = sum_a N_a(xi) u_a + sum_{i=1..3} (1 - xi_i^2) alpha_i

with trilinear N_a and three internal bubble modes per displacement
component (9 internal unknowns alpha).  Following Taylor, Beresford and
Wilson (1976) the bubble derivatives use the Jacobian at the element centre,
dP/dx = (det J0 / det J) J0^-T dP/dxi, so the element passes the patch test
on distorted meshes.  With 2 x 2 x 2 Gauss integration::

    K_uu = sum_g w_g B_g^T D B_g det J_g          (24 x 24)
    K_ua = sum_g w_g B_g^T D G_g det J_g          (24 x 9)
    K_aa = sum_g w_g G_g^T D G_g det J_g          (9 x 9)
    K    = K_uu - K_ua K_aa^-1 K_au               (static condensation)

The condensed element reproduces pure bending exactly with one element
through the thickness (no shear locking), which is why the default mesh can
use one element in the 2-mm layer.

Mass is lumped by row sums of the consistent mass, m_a = rho sum_g w_g N_a det J_g
(for a box every node gets rho V / 8).

Everything is vectorised over elements: arrays carry a leading element axis.
"""

from __future__ import annotations

import numpy as np

from .mesh import HEX_CORNERS

_G = 1.0 / np.sqrt(3.0)
#: 2 x 2 x 2 Gauss points (natural coordinates), weights all 1
GAUSS = HEX_CORNERS * _G


def shape_functions(xi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Trilinear shape functions and their natural derivatives.

    Parameters
    ----------
    xi : (n_points, 3) natural coordinates

    Returns
    -------
    N : (n_points, 8);  dN : (n_points, 8, 3), dN[p, a, i] = dN_a / dxi_i

    >>> N, dN = shape_functions(np.zeros((1, 3)))
    >>> float(N.sum()), dN.sum(axis=1).round(12).tolist()
    (1.0, [[0.0, 0.0, 0.0]])
    """
    c = HEX_CORNERS[None, :, :]  # (1, 8, 3)
    f = 1.0 + c * xi[:, None, :]  # (p, 8, 3)
    N = 0.125 * f.prod(axis=2)
    dN = np.empty(f.shape)
    for i in range(3):
        others = [j for j in range(3) if j != i]
        dN[:, :, i] = 0.125 * c[:, :, i] * f[:, :, others[0]] * f[:, :, others[1]]
    return N, dN


def elasticity_matrix(E: float, nu: float) -> np.ndarray:
    """Isotropic 6 x 6 elasticity matrix, Voigt order xx, yy, zz, xy, yz, zx (engineering shear)."""
    lam = E * nu / ((1 + nu) * (1 - 2 * nu))
    G = E / (2 * (1 + nu))
    D = np.zeros((6, 6))
    D[:3, :3] = lam
    D[np.arange(3), np.arange(3)] += 2 * G
    D[3:, 3:] = G * np.eye(3)
    return D


def _strain_operator(dphi: np.ndarray) -> np.ndarray:
    """B for fields with physical gradients dphi (..., n, 3) -> (..., 6, 3 n).

    Column 3 a + c is component c of function a.
    """
    *lead, n, _ = dphi.shape
    B = np.zeros((*lead, 6, 3 * n))
    dx, dy, dz = dphi[..., 0], dphi[..., 1], dphi[..., 2]
    B[..., 0, 0::3] = dx
    B[..., 1, 1::3] = dy
    B[..., 2, 2::3] = dz
    B[..., 3, 0::3] = dy
    B[..., 3, 1::3] = dx
    B[..., 4, 1::3] = dz
    B[..., 4, 2::3] = dy
    B[..., 5, 0::3] = dz
    B[..., 5, 2::3] = dx
    return B


def hex8i_stiffness(X: np.ndarray, D: np.ndarray) -> np.ndarray:
    """Condensed C3D8I stiffness matrices.

    Parameters
    ----------
    X : (n_el, 8, 3) nodal coordinates in m, C3D8 order
    D : (6, 6) elasticity matrix in Pa

    Returns
    -------
    (n_el, 24, 24) element stiffness in N/m, dof order (node, component)
    """
    _, dN = shape_functions(GAUSS)  # (8g, 8a, 3)
    J = np.einsum("gai,eaj->egij", dN, X)  # J[e,g,i,j] = dx_j / dxi_i
    detJ = np.linalg.det(J)
    if np.any(detJ <= 0):
        raise ValueError("element with non-positive Jacobian (inverted or degenerate hexahedron)")
    dNdx = np.linalg.solve(J, np.swapaxes(dN, 1, 2)[None])  # (e,g,3,8)
    B = _strain_operator(np.swapaxes(dNdx, 2, 3))  # (e,g,6,24)

    # incompatible modes P_i = 1 - xi_i^2, dP_i/dxi_i = -2 xi_i, centre Jacobian
    _, dN0 = shape_functions(np.zeros((1, 3)))
    J0 = np.einsum("ai,eaj->eij", dN0[0], X)
    detJ0 = np.linalg.det(J0)
    dP = np.zeros((GAUSS.shape[0], 3, 3))  # (g, mode, i)
    for i in range(3):
        dP[:, i, i] = -2.0 * GAUSS[:, i]
    dPdx = np.einsum("eij,gmj->egmi", np.linalg.inv(J0), dP)  # J0^-1 dP/dxi
    dPdx *= (detJ0[:, None] / detJ)[:, :, None, None]
    G = _strain_operator(dPdx)  # (e,g,6,9)

    w = detJ  # Gauss weights are 1
    DB = np.einsum("ij,egjk->egik", D, B)
    DG = np.einsum("ij,egjk->egik", D, G)
    Kuu = np.einsum("eg,egik,egil->ekl", w, B, DB)
    Kua = np.einsum("eg,egik,egil->ekl", w, B, DG)
    Kaa = np.einsum("eg,egik,egil->ekl", w, G, DG)
    K = Kuu - Kua @ np.linalg.solve(Kaa, np.swapaxes(Kua, 1, 2))
    return 0.5 * (K + np.swapaxes(K, 1, 2))


def hex8_lumped_mass(X: np.ndarray, rho: float) -> np.ndarray:
    """Row-sum lumped nodal masses (n_el, 8) in kg."""
    N, dN = shape_functions(GAUSS)
    J = np.einsum("gai,eaj->egij", dN, X)
    detJ = np.linalg.det(J)
    return rho * np.einsum("eg,ga->ea", detJ, N)


def hex8_volume(X: np.ndarray) -> np.ndarray:
    """Element volumes (n_el,) in m^3."""
    return hex8_lumped_mass(X, 1.0).sum(axis=1)
