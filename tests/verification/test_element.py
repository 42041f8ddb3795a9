"""Verification of the C3D8I element (slipdamp.model.hex8i).

Each test compares the element with a closed form or with a property that a
wrong element violates:

* an independent loop-based re-implementation of the element (plain
  trilinear, Wilson incompatible modes, Wilson-Taylor incompatible modes) so
  that the package's vectorised code is checked entry by entry, and so that
  the discriminating power of each test can be shown on the variants that
  must fail it;
* rigid-body modes (6 zero eigenvalues, the rest positive);
* patch tests (a linear displacement field gives a constant stress and
  K u = the nodal forces of that stress) on a box, on a mildly distorted
  element, on a distorted 2 x 2 x 2 patch and on the MacNeal-Harder 7-element
  patch;
* pure bending reproduced exactly with one element through the thickness,
  where the trilinear element locks;
* objectivity (rotating the element rotates K) and the lumped mass.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
import scipy.sparse as sp

from slipdamp.model.assembly import assemble
from slipdamp.model.hex8i import (
    elasticity_matrix,
    hex8_lumped_mass,
    hex8_volume,
    hex8i_stiffness,
)
from slipdamp.model.mesh import HEX_CORNERS

# ---------------------------------------------------------------------------
# independent reference element (loops, one element at a time)
# ---------------------------------------------------------------------------


def _dN_dxi(xi):
    """(8, 3) natural derivatives of the trilinear shape functions at one point."""
    out = np.empty((8, 3))
    for a, (ca, cb, cc) in enumerate(HEX_CORNERS):
        fx, fy, fz = 1 + ca * xi[0], 1 + cb * xi[1], 1 + cc * xi[2]
        out[a] = 0.125 * np.array([ca * fy * fz, cb * fx * fz, cc * fx * fy])
    return out


def _N(xi):
    return np.array([0.125 * np.prod(1 + c * xi) for c in HEX_CORNERS])


def _B(grads):
    """Strain operator (Voigt xx yy zz xy yz zx, engineering shear) of gradients (n, 3)."""
    B = np.zeros((6, 3 * len(grads)))
    for a, (gx, gy, gz) in enumerate(grads):
        c = 3 * a
        B[0, c] = gx
        B[1, c + 1] = gy
        B[2, c + 2] = gz
        B[3, c], B[3, c + 1] = gy, gx
        B[4, c + 1], B[4, c + 2] = gz, gy
        B[5, c], B[5, c + 2] = gz, gx
    return B


def _gauss(n):
    x, w = np.polynomial.legendre.leggauss(n)
    for i, j, k in itertools.product(range(n), repeat=3):
        yield np.array([x[i], x[j], x[k]]), w[i] * w[j] * w[k]


def ref_stiffness(X, D, modes="taylor"):
    """Element stiffness of one hexahedron X (8, 3).

    modes: "none" (plain trilinear C3D8, 2x2x2 full integration), "wilson"
    (incompatible modes with the Jacobian of the Gauss point) or "taylor"
    (incompatible modes with the centre Jacobian scaled by det J0 / det J).
    """
    J0 = _dN_dxi(np.zeros(3)).T @ X
    Kuu = np.zeros((24, 24))
    Kua = np.zeros((24, 9))
    Kaa = np.zeros((9, 9))
    for xi, w in _gauss(2):
        dN = _dN_dxi(xi)
        J = dN.T @ X  # J[i, j] = dx_j / dxi_i
        detJ = np.linalg.det(J)
        B = _B(dN @ np.linalg.inv(J).T)
        dP = np.diag(-2.0 * xi)  # row m: dP_m / dxi
        if modes == "taylor":
            dPdx = (np.linalg.det(J0) / detJ) * dP @ np.linalg.inv(J0).T
        else:
            dPdx = dP @ np.linalg.inv(J).T
        G = _B(dPdx)
        Kuu += w * detJ * B.T @ D @ B
        Kua += w * detJ * B.T @ D @ G
        Kaa += w * detJ * G.T @ D @ G
    if modes == "none":
        return Kuu
    return Kuu - Kua @ np.linalg.solve(Kaa, Kua.T)


def uniform_stress_forces(X, sigma):
    """Nodal forces f_a = int B_a^T sigma dV of a uniform stress (Voigt, (6,))."""
    f = np.zeros(24)
    for xi, w in _gauss(2):
        dN = _dN_dxi(xi)
        J = dN.T @ X
        f += w * np.linalg.det(J) * _B(dN @ np.linalg.inv(J).T).T @ sigma
    return f


def box(a=1.0, b=1.0, c=1.0, origin=(0.0, 0.0, 0.0)):
    return (0.5 * (HEX_CORNERS + 1.0)) * np.array([a, b, c]) + np.asarray(origin)


#: a mildly distorted hexahedron: every node moved by up to ~12 % of the edge,
#: faces warped (not planar), not a parallelepiped
DISTORTED = box(2.0, 1.5, 1.0) + np.array(
    [
        [0.10, -0.05, 0.02],
        [-0.15, 0.08, -0.04],
        [0.12, 0.10, 0.05],
        [-0.05, -0.12, -0.03],
        [0.04, 0.06, -0.08],
        [0.20, -0.10, 0.06],
        [-0.10, 0.05, 0.10],
        [0.08, 0.12, -0.05],
    ]
)

E0, NU0 = 69e9, 0.3
D0 = elasticity_matrix(E0, NU0)


def linear_field(X, grad, u0):
    """Nodal values (24,) of u(x) = u0 + grad @ x."""
    return (u0 + X @ grad.T).ravel()


def voigt_strain(grad):
    eps = 0.5 * (grad + grad.T)
    return np.array(
        [eps[0, 0], eps[1, 1], eps[2, 2], 2 * eps[0, 1], 2 * eps[1, 2], 2 * eps[0, 2]]
    )


def rigid_vectors(X):
    """(24, 6) translations and infinitesimal rotations of the nodes X."""
    R = np.zeros((len(X), 3, 6))
    R[:, :, :3] = np.eye(3)
    for k, axis in enumerate(np.eye(3)):
        R[:, :, 3 + k] = np.cross(axis, X - X.mean(axis=0))
    return R.reshape(-1, 6)


# ---------------------------------------------------------------------------
# the element against the reference implementation
# ---------------------------------------------------------------------------


def test_elasticity_matrix_closed_form():
    E, nu = 2.0e11, 0.25
    D = elasticity_matrix(E, nu)
    # uniaxial stress: eps = (1, -nu, -nu, 0, 0, 0) sigma / E gives sigma_xx only
    eps = np.array([1.0, -nu, -nu, 0, 0, 0]) / E
    np.testing.assert_allclose(D @ eps, [1, 0, 0, 0, 0, 0], atol=1e-12)
    # pure shear: tau = G gamma
    np.testing.assert_allclose(D[3, 3], E / (2 * (1 + nu)))
    np.testing.assert_allclose(D, D.T)


@pytest.mark.parametrize(
    "X", [box(), box(3.0, 0.5, 0.2), DISTORTED], ids=["cube", "slab", "distorted"]
)
def test_stiffness_matches_reference(X):
    K = hex8i_stiffness(X[None], D0)[0]
    Kref = ref_stiffness(X, D0, "taylor")
    np.testing.assert_allclose(K, Kref, rtol=0, atol=1e-10 * np.abs(Kref).max())
    np.testing.assert_allclose(K, K.T, rtol=0, atol=1e-13 * np.abs(K).max())


def test_vectorised_over_elements():
    """A batch gives the same matrices as one element at a time."""
    Xs = np.stack([box(), DISTORTED, box(0.5, 2.0, 1.0, origin=(3, 4, 5))])
    K = hex8i_stiffness(Xs, D0)
    for e, X in enumerate(Xs):
        np.testing.assert_allclose(K[e], hex8i_stiffness(X[None], D0)[0], atol=1e-6)


def test_inverted_element_refused():
    X = box()[[4, 5, 6, 7, 0, 1, 2, 3]]  # top and bottom swapped: det J < 0
    with pytest.raises(ValueError, match="Jacobian"):
        hex8i_stiffness(X[None], D0)


# ---------------------------------------------------------------------------
# rigid-body modes
# ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    "X", [box(), box(5.0, 1.0, 0.5), DISTORTED], ids=["cube", "slab", "distorted"]
)
def test_six_rigid_modes_rest_positive(X):
    K = hex8i_stiffness(X[None], D0)[0]
    lam = np.linalg.eigvalsh(K)
    scale = lam.max()
    assert np.all(np.abs(lam[:6]) < 1e-11 * scale)
    assert lam[6] > 1e-4 * scale, lam[6] / scale  # exactly 6, not 7 (no hourglass)
    # and the null space is spanned by the rigid motions
    R = rigid_vectors(X)
    assert np.abs(K @ R).max() < 1e-11 * scale * np.abs(R).max()


def test_trilinear_reference_also_has_six_rigid_modes():
    lam = np.linalg.eigvalsh(ref_stiffness(DISTORTED, D0, "none"))
    assert np.all(np.abs(lam[:6]) < 1e-11 * lam.max()) and lam[6] > 1e-4 * lam.max()


# ---------------------------------------------------------------------------
# patch tests
# ---------------------------------------------------------------------------

GRAD = np.array([[1.0, 0.3, -0.2], [0.5, -0.7, 0.4], [-0.1, 0.6, 0.9]]) * 1e-3
U0 = np.array([1e-4, -2e-4, 3e-4])


@pytest.mark.parametrize(
    "X", [box(), box(2.0, 0.5, 0.3, origin=(1, 2, 3)), DISTORTED], ids=["cube", "slab", "distorted"]
)
def test_single_element_patch(X):
    """K u_lin equals the nodal forces of the uniform stress D eps(u_lin)."""
    K = hex8i_stiffness(X[None], D0)[0]
    u = linear_field(X, GRAD, U0)
    sigma = D0 @ voigt_strain(GRAD)
    f = uniform_stress_forces(X, sigma)
    np.testing.assert_allclose(K @ u, f, rtol=0, atol=1e-10 * np.abs(f).max())


def test_patch_discriminates_taylor_modification():
    """Without Taylor's correction the distorted element fails the patch test."""
    u = linear_field(DISTORTED, GRAD, U0)
    f = uniform_stress_forces(DISTORTED, D0 @ voigt_strain(GRAD))
    err = np.abs(ref_stiffness(DISTORTED, D0, "wilson") @ u - f).max() / np.abs(f).max()
    assert err > 1e-3, err
    # ...while on a parallelepiped (constant Jacobian) Wilson and Taylor agree
    P = box(2.0, 1.0, 1.0) @ np.array([[1, 0.2, 0.1], [0, 1, 0.3], [0, 0, 1.0]])
    np.testing.assert_allclose(
        ref_stiffness(P, D0, "wilson"), hex8i_stiffness(P[None], D0)[0], atol=1e-8 * E0
    )


def _solve_patch(nodes, elements, E, nu, grad, u0):
    """Prescribe the linear field on the boundary nodes, solve for the interior ones."""
    K, _ = assemble(nodes, elements, E, nu, 1.0)
    u_exact = (u0 + nodes @ grad.T).ravel()
    lo, hi = nodes.min(axis=0), nodes.max(axis=0)
    on_boundary = np.any(np.isclose(nodes, lo) | np.isclose(nodes, hi), axis=1)
    fixed = np.flatnonzero(np.repeat(on_boundary, 3))
    free = np.flatnonzero(~np.repeat(on_boundary, 3))
    assert free.size > 0
    K = K.tocsr()
    u = u_exact.copy()
    rhs = -K[free][:, fixed] @ u_exact[fixed]
    u[free] = sp.linalg.spsolve(K[free][:, free].tocsc(), rhs)
    return K, u, u_exact, free


def _stresses(nodes, elements, u, D):
    """Stress at every Gauss point of every element (from the compatible part)."""
    out = []
    for el in elements:
        X = nodes[el]
        ue = u.reshape(-1, 3)[el].ravel()
        for xi, _ in _gauss(2):
            dN = _dN_dxi(xi)
            out.append(D @ _B(dN @ np.linalg.inv(dN.T @ X).T) @ ue)
    return np.array(out)


def test_distorted_2x2x2_patch():
    """Mildly distorted 2x2x2 patch: interior node reproduces the linear field."""
    g = np.linspace(0.0, 1.0, 3)
    idx = {}
    nodes = []
    for i, j, k in itertools.product(range(3), repeat=3):
        idx[i, j, k] = len(nodes)
        nodes.append([g[i], g[j], g[k]])
    nodes = np.array(nodes)
    nodes[idx[1, 1, 1]] += [0.08, -0.06, 0.05]  # interior node
    nodes[idx[1, 1, 0]] += [0.05, 0.04, 0.0]  # boundary nodes moved in-plane
    nodes[idx[0, 1, 1]] += [0.0, -0.05, 0.07]
    elements = []
    for i, j, k in itertools.product(range(2), repeat=3):
        elements.append([idx[i + (a + 1) // 2, j + (b + 1) // 2, k + (c + 1) // 2]
                         for a, b, c in HEX_CORNERS.astype(int)])
    elements = np.array(elements)
    _, u, u_exact, free = _solve_patch(nodes, elements, E0, NU0, GRAD, U0)
    np.testing.assert_allclose(u[free], u_exact[free], rtol=0, atol=1e-12)
    s = _stresses(nodes, elements, u, D0)
    np.testing.assert_allclose(s, np.tile(D0 @ voigt_strain(GRAD), (len(s), 1)),
                               rtol=0, atol=1e-8 * np.abs(s).max())


#: MacNeal & Harder (1985) 3-D patch: unit cube, interior nodes in C3D8 corner order
_MH_INNER = np.array(
    [
        [0.249, 0.342, 0.192],
        [0.826, 0.288, 0.288],
        [0.850, 0.649, 0.263],
        [0.273, 0.750, 0.230],
        [0.320, 0.186, 0.643],
        [0.677, 0.305, 0.683],
        [0.788, 0.693, 0.644],
        [0.165, 0.745, 0.702],
    ]
)


def _macneal_harder_patch():
    nodes = np.vstack([box(), _MH_INNER])
    O, In = np.arange(8), 8 + np.arange(8)
    faces = [[0, 1, 2, 3], [4, 5, 6, 7], [0, 1, 5, 4], [3, 2, 6, 7], [0, 3, 7, 4], [1, 2, 6, 5]]
    elements = [list(In)]
    for f in faces:
        elements.append(list(O[f]) + list(In[f]))
    elements = np.array(elements)
    # orient every element positively (swap its two faces if det J0 < 0)
    for e, el in enumerate(elements):
        J0 = _dN_dxi(np.zeros(3)).T @ nodes[el]
        if np.linalg.det(J0) < 0:
            elements[e] = el[[4, 5, 6, 7, 0, 1, 2, 3]]
    return nodes, elements


def test_macneal_harder_patch():
    nodes, elements = _macneal_harder_patch()
    vol = hex8_volume(nodes[elements])
    assert np.all(vol > 0)
    np.testing.assert_allclose(vol.sum(), 1.0, rtol=1e-12)
    K, u, u_exact, free = _solve_patch(nodes, elements, E0, NU0, GRAD, U0)
    np.testing.assert_allclose(u[free], u_exact[free], rtol=0, atol=1e-12)
    # the same patch with Wilson's (uncorrected) incompatible modes fails it
    Kw = sp.lil_matrix(K.shape)
    for el in elements:
        d = (3 * el[:, None] + np.arange(3)).ravel()
        Kw[np.ix_(d, d)] += ref_stiffness(nodes[el], D0, "wilson")
    Kw = Kw.tocsr()
    fixed = np.setdiff1d(np.arange(K.shape[0]), free)
    uw = sp.linalg.spsolve(Kw[free][:, free].tocsc(), -Kw[free][:, fixed] @ u_exact[fixed])
    assert np.abs(uw - u_exact[free]).max() > 1e-3 * np.abs(u_exact).max()


# ---------------------------------------------------------------------------
# pure bending with one element through the thickness
# ---------------------------------------------------------------------------


def _strip(n, a, b, h):
    """n elements a x b x h along x, one across the width and one through the thickness."""
    x = np.arange(n + 1) * a
    nodes = np.array([[xi, y, z] for xi in x for y in (0, b) for z in (0, h)])

    def g(i, j, k):
        return (i * 2 + j) * 2 + k

    elements = np.array(
        [[g(i + (p + 1) // 2, (q + 1) // 2, (r + 1) // 2) for p, q, r in HEX_CORNERS.astype(int)]
         for i in range(n)]
    )
    return nodes, elements


def _end_moment_forces(nodes, b, h, M, x_end):
    """Consistent nodal forces of sigma_xx = M (z - h/2) / I on the face x = x_end.

    A linear traction over an edge of length h gives nodal forces h (2 t_a + t_b) / 6 and
    h (t_a + 2 t_b) / 6; uniform over the width, each of the two nodes of an edge gets b / 2.
    """
    I = b * h**3 / 12
    t_bot, t_top = -M * (h / 2) / I, M * (h / 2) / I
    f = np.zeros(nodes.size)
    for n in np.flatnonzero(np.isclose(nodes[:, 0], x_end)):
        top = np.isclose(nodes[n, 2], h)
        ta, tb = (t_top, t_bot) if top else (t_bot, t_top)
        f[3 * n] = (b / 2) * h * (2 * ta + tb) / 6
    return f


def _bending_assembly(nodes, elements, E, nu, modes):
    D = elasticity_matrix(E, nu)
    K = np.zeros((nodes.size, nodes.size))
    for el in elements:
        d = (3 * el[:, None] + np.arange(3)).ravel()
        if modes == "package":
            Ke = hex8i_stiffness(nodes[el][None], D)[0]
        else:
            Ke = ref_stiffness(nodes[el], D, modes)
        K[np.ix_(d, d)] += Ke
    return K


def _cantilever_tip(modes, n=10, a=2.0, b=1.0, h=1.0, E=1000.0, M=1.0):
    nodes, elements = _strip(n, a, b, h)
    K = _bending_assembly(nodes, elements, E, 0.0, modes)
    f = _end_moment_forces(nodes, b, h, M, n * a)
    fixed = np.flatnonzero(np.repeat(np.isclose(nodes[:, 0], 0.0), 3))
    free = np.setdiff1d(np.arange(nodes.size), fixed)
    u = np.zeros(nodes.size)
    u[free] = np.linalg.solve(K[np.ix_(free, free)], f[free])
    tip = np.isclose(nodes[:, 0], n * a)
    return u.reshape(-1, 3), nodes, tip, M * (n * a) ** 2 / (2 * E * b * h**3 / 12)


def test_cantilever_pure_bending_exact_with_one_element_through_thickness():
    """nu = 0, end moment as a linear traction: tip u_z = -M L^2 / (2 E I) exactly.

    Exactness is a property of K, checked where round-off cannot hide or fake it: the
    exact field u_ex (u_x = kappa x (z - h/2), u_y = 0, u_z = -kappa x^2 / 2) satisfies
    the discrete equations, |K u_ex - f| <= n_row eps |K| |u_ex| (the round-off of
    forming the product, n_row = 81 entries per row of a hexahedral mesh).  The solved
    field then differs from u_ex only by the solve's own round-off: a backward-stable
    LU solve of a system of condition number c has forward error up to about c eps of
    |u| (c = 7.4e5 here, so 1.6e-10 of |u|; measured 2e-12 of the tip deflection).
    """
    n, a, b, h, E, M = 10, 2.0, 1.0, 1.0, 1000.0, 1.0
    nodes, elements = _strip(n, a, b, h)
    K = _bending_assembly(nodes, elements, E, 0.0, "package")
    f = _end_moment_forces(nodes, b, h, M, n * a)
    free = np.flatnonzero(~np.repeat(np.isclose(nodes[:, 0], 0.0), 3))
    delta = M * (n * a) ** 2 / (2 * E * b * h**3 / 12)
    kappa = 2 * delta / (n * a) ** 2
    x, z = nodes[:, 0], nodes[:, 2]
    exact = np.column_stack([kappa * x * (z - 0.5 * h), 0.0 * x, -0.5 * kappa * x**2]).ravel()
    eps = np.finfo(float).eps
    K_free = K[np.ix_(free, free)]
    residual = (K @ exact - f)[free]
    scale = np.abs(K_free).sum(axis=1).max() * np.abs(exact).max()
    assert np.abs(residual).max() <= 81 * eps * scale, np.abs(residual).max() / scale

    u, _, tip, delta_tip = _cantilever_tip("package", n=n, a=a, b=b, h=h, E=E, M=M)
    assert delta_tip == pytest.approx(delta, rel=1e-15)
    solve_tol = np.linalg.cond(K_free) * eps * np.abs(exact).max()
    np.testing.assert_allclose(u[tip, 2], -delta, rtol=0, atol=solve_tol)
    np.testing.assert_allclose(u.ravel(), exact, rtol=0, atol=solve_tol)


def test_trilinear_element_locks_in_bending():
    """The plain trilinear element (same mesh) recovers only 1 / (1 + (a/h)^2 / 2).

    Parasitic shear of the bilinear field u_x = kappa x z in an a x h element adds
    (a/h)^2 / 2 of the bending energy for nu = 0 (the Q4 locking ratio); with
    a/h = 2 the tip deflection is 1/3 of the exact one.
    """
    u, _, tip, delta = _cantilever_tip("none")
    ratio = -u[tip, 2].mean() / delta
    np.testing.assert_allclose(ratio, 1.0 / (1.0 + 0.5 * 2.0**2), rtol=1e-10)
    # a = h / 4 slenderness is needed before the trilinear element gets within 1 %
    u, _, tip, delta = _cantilever_tip("none", n=80, a=0.25)
    assert -u[tip, 2].mean() / delta == pytest.approx(1 / (1 + 0.5 * 0.25**2), rel=1e-10)


@pytest.mark.parametrize("nu", [0.0, 0.3])
def test_free_pure_bending_reproduces_3d_solution(nu):
    """Equal and opposite end moments on a free strip: the exact 3-D field, anticlastic
    curvature included (u_y = -nu kappa y z, u_z = -kappa x^2/2 + nu kappa (y^2 - z^2)/2,
    with y, z from the centroid), is reproduced at every node.  Rigid motions are
    removed by prescribing the exact solution at 6 dofs (a statically determinate support).
    """
    n, a, b, h, E, M = 6, 2.0, 1.5, 1.0, 1000.0, 1.0
    nodes, elements = _strip(n, a, b, h)
    K = _bending_assembly(nodes, elements, E, nu, "package")
    L = n * a
    f = _end_moment_forces(nodes, b, h, M, L) - _end_moment_forces(nodes, b, h, M, 0.0)
    kappa = M / (E * b * h**3 / 12)
    x, y, z = nodes[:, 0], nodes[:, 1] - b / 2, nodes[:, 2] - h / 2
    exact = np.column_stack(
        [kappa * x * z, -nu * kappa * y * z, -0.5 * kappa * x**2 + 0.5 * nu * kappa * (y**2 - z**2)]
    ).ravel()
    n0 = 0  # (0, 0, 0)
    n1 = int(np.flatnonzero(np.isclose(x, L) & np.isclose(y, -b / 2) & np.isclose(z, -h / 2))[0])
    n2 = int(np.flatnonzero(np.isclose(x, 0) & np.isclose(y, b / 2) & np.isclose(z, -h / 2))[0])
    fixed = np.array([3 * n0, 3 * n0 + 1, 3 * n0 + 2, 3 * n1 + 1, 3 * n1 + 2, 3 * n2 + 2])
    free = np.setdiff1d(np.arange(nodes.size), fixed)
    u = exact.copy()
    rhs = f[free] - K[np.ix_(free, fixed)] @ exact[fixed]
    u[free] = np.linalg.solve(K[np.ix_(free, free)], rhs)
    np.testing.assert_allclose(u, exact, rtol=0, atol=1e-10 * np.abs(exact).max())
    # the support carries no load: the applied forces are self-equilibrated
    np.testing.assert_allclose((K @ u - f)[fixed], 0.0, atol=1e-10)


# ---------------------------------------------------------------------------
# objectivity and mass
# ---------------------------------------------------------------------------


def _rotation(angles):
    cx, cy, cz = np.cos(angles)
    sx, sy, sz = np.sin(angles)
    Rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    Ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    Rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


def test_rotated_element_stiffness_is_rotated():
    """K(R X) = Q K(X) Q^T with Q = diag(R, ..., R) for an isotropic material."""
    R = _rotation([0.3, -0.7, 1.1])
    Q = np.kron(np.eye(8), R)
    K = hex8i_stiffness(DISTORTED[None], D0)[0]
    Kr = hex8i_stiffness((DISTORTED @ R.T)[None], D0)[0]
    np.testing.assert_allclose(Kr, Q @ K @ Q.T, rtol=0, atol=1e-10 * np.abs(K).max())


def test_box_lumped_mass_is_one_eighth_each():
    X = box(0.005, 0.005, 0.002)
    m = hex8_lumped_mass(X[None], 2766.0)[0]
    np.testing.assert_allclose(m, 2766.0 * 0.005 * 0.005 * 0.002 / 8, rtol=1e-14)


def test_distorted_lumped_mass_is_row_sum_of_consistent_mass():
    """m_a = rho int N_a dV, checked with 5-point Gauss (exact for the trilinear map)."""
    rho = 7.0
    m = hex8_lumped_mass(DISTORTED[None], rho)[0]
    ref = np.zeros(8)
    for xi, w in _gauss(5):
        ref += rho * w * np.linalg.det(_dN_dxi(xi).T @ DISTORTED) * _N(xi)
    np.testing.assert_allclose(m, ref, rtol=1e-12)
    assert np.all(m > 0)
    # the volume of a parallelepiped is |det(edges)|
    A = np.array([[1.0, 0.2, 0.1], [0.0, 2.0, 0.3], [0.0, 0.1, 0.5]])
    np.testing.assert_allclose(hex8_volume((box() @ A.T)[None])[0], abs(np.linalg.det(A)))
