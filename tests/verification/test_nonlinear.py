"""Verification of the frequency-domain nonlinear solvers (slipdamp.nonlinear).

What is verified, and against what:

1. Jacobians.  The AFT Jacobian dF/dX (aft.py, the derivative of the marched
   hysteresis) of a system holding all three element kinds, at a motion where
   Jenkins sliders stick and slip, gap springs open and close and contact pairs
   stick, slip, hit the stiffness cap and open, against central finite
   differences; the derivatives f_u, f_s, s_u, s_s of ContactPairs.step at
   stick, slip, capped and open points; the residual Jacobians of EPMC and of
   the HBM corrector (closures inside epmc/hbm_frf, caught by wrapping their
   Newton solver) and the pieces they are made of (dynamic stiffness and its
   omega derivative, the harmonic derivative) against finite differences.
2. ContactPairs.step against the transient code's compiled pair law
   (slipdamp.contact.law.pair_law): forces and the new elastic slip agree to
   1e-12 over stick, slip, capped, open and frictionless inputs.
3. The 1-DOF Jenkins oscillator: the EPMC backbone (one harmonic) against the
   describing-function closed form (frequency, damping ratio, dissipation);
   QSMA against its secant closed form; the energy balance of a multi-harmonic
   EPMC solution.
4. Linear limits: the small-amplitude EPMC mode of a clamped contact pair is
   the stuck linear mode with zero damping; Rayleigh damping gives
   zeta = alpha / (2 omega) + beta omega / 2 at every amplitude.
5. The bilinear (gap-0 unilateral spring) oscillator: the EPMC frequency is the
   exact 2 w1 w2 / (w1 + w2) at every amplitude.
6. HBM forced responses against steady states of time integration
   (scipy.integrate.solve_ivp, rtol 1e-10) for a gap oscillator and a Jenkins
   oscillator, both viscously damped: first-harmonic amplitude and peak
   displacement.
7. The jump of a hardening gap oscillator: Hill's method marks the middle
   branch between the two folds unstable; time integration from the upper and
   lower HBM solutions at one frequency stays on two different steady states,
   and from the middle one drifts to one of them.

The measured errors (docs/verification.md) are quoted in the comments next to
each tolerance.
"""

from __future__ import annotations

import importlib

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline

from slipdamp.contact.law import FrictionLaw, PairConstants, pair_law
from slipdamp.contact.normal import LINEAR_LAW
from slipdamp.nonlinear import (
    ContactPairs,
    Harmonics,
    Jenkins,
    System,
    UnilateralSpring,
    aft,
    epmc,
    hbm_frf,
    qsma,
)
from slipdamp.nonlinear.qsma import qsma_with_work
from slipdamp.nonlinear.stability import hill

# the submodules (``slipdamp.nonlinear.epmc`` the attribute is the function)
EPMC_MODULE = importlib.import_module("slipdamp.nonlinear.epmc")
HBM_MODULE = importlib.import_module("slipdamp.nonlinear.hbm")

#: time-integration tolerances of every reference steady state
RTOL, ATOL = 1e-10, 1e-12


# --------------------------------------------------------------------------- helpers


def fd_jacobian(fun, x, h):
    """Central differences d fun / d x (fun: vector -> vector), step h (scalar or per x)."""
    h = np.broadcast_to(h, x.shape)
    cols = []
    for k in range(x.size):
        xp, xm = x.copy(), x.copy()
        xp[k] += h[k]
        xm[k] -= h[k]
        cols.append((fun(xp) - fun(xm)) / (2.0 * h[k]))
    return np.column_stack(cols)


def hb_point(system, H, omega, X0, force):
    """The harmonic-balance solution at the fixed frequency ``omega`` by Newton from X0.

    R(X) = S(omega) X + F_nl(X) - F_ext (the residual of hbm.py, assembled from the
    public pieces).  Returns (X, dR/dX) at the solution.
    """
    F_ext = np.zeros_like(X0)
    F_ext[H.index(1)[0]] = force
    X = X0.copy()
    S = H.dynamic_stiffness(system.M, system.C, system.K, omega)
    for _ in range(30):
        r = aft.evaluate(system, H, X)
        R = S @ X.ravel() + r.F.ravel() - F_ext.ravel()
        if np.abs(R).max() <= 1e-13 * np.abs(force).max():
            return X, S + r.J
        X = X - np.linalg.solve(S + r.J, R).reshape(X.shape)
    raise AssertionError(f"no harmonic-balance solution at {omega} rad/s")


def on_segment(branch, seg, omega):
    """The branch's harmonics at ``omega``, cubic-interpolated on a monotone segment."""
    w, X = branch.omega[seg], branch.X[seg]
    order = np.argsort(w)
    return CubicSpline(w[order], X[order], axis=0)(omega)


def last_period(sol, omega, periods, n=256):
    """First-harmonic amplitude and peak of x_0 over the last period of ``sol``."""
    T = 2.0 * np.pi / omega
    t = (periods - 1) * T + np.arange(n) * T / n
    X = Harmonics.of([1], n).analysis @ sol(t)
    fine = sol((periods - 1) * T + np.linspace(0.0, T, 4001))
    return float(np.hypot(X[0], X[1])), float(fine.max())


def first_harmonic(H, X):
    """|X_1| of coordinate 0."""
    return float(H.amplitude(X, 1)[0])


def peak(H, X):
    """max_t x_0(t) of the series X, on 4000 samples."""
    return float((Harmonics.of(H.orders, 4000).synthesis @ X[:, 0]).max())


# ------------------------------------------------------------------- 1. Jacobians

#: friction law of the contact pairs of the Jacobian tests (mu_S = mu_D)
LAW = FrictionLaw(gamma=0.2, mu_static=0.5, mu_dynamic=0.5, decay=0.0)


def mixed_system(rng, n=4):
    """Random 4-DOF system with two Jenkins, two gap springs (gaps +0.2, -0.3) and two
    contact pairs (gaps +0.1, -0.2; pair 2 capped at eps_T,max = 1)."""
    s = System(np.eye(n), 3.0 * np.eye(n))
    s.add(Jenkins(rng.normal(size=(2, n)), kt=[2.0, 3.0], fs=[0.3, 0.5]))
    s.add(UnilateralSpring(rng.normal(size=(2, n)), k=[1.5, 2.0], gap=[0.2, -0.3]))
    s.add(ContactPairs(rng.normal(size=(6, n)), area=[1.0, 0.7], eps_n=[4.0, 6.0],
                       eps_t_max=[5.0, 1.0], law=LAW, gap=[0.1, -0.2]))
    return s


def test_aft_jacobian_matches_finite_differences():
    rng = np.random.default_rng(1)
    s = mixed_system(rng)
    H = Harmonics.of([0, 1, 2, 3], 64)
    X = 0.5 * rng.normal(size=(H.n_coeff, s.n))
    res = aft.evaluate(s, H, X)

    # the motion visits every regime of every element
    jen, gap, pairs = res.cycles
    fj = np.abs(jen.f[..., 0])
    assert np.any(fj < 0.99 * s.elements[0].fs) and np.any(np.isclose(fj, s.elements[0].fs))
    assert np.any(gap.u[..., 0] > s.elements[1].gap) and np.any(gap.u[..., 0] < s.elements[1].gap)
    cp = s.elements[2]
    pn = -pairs.f[..., 0] / cp.area
    tau = np.hypot(pairs.f[..., 1], pairs.f[..., 2]) / cp.area
    closed = pn > 0
    slip = closed & np.isclose(tau, cp.mu * pn)
    stick = closed & ~slip
    capped = closed & (cp.mu * pn / LAW.gamma > cp.eps_t_max)
    assert (~closed).any() and slip.any() and stick.any() and (capped & stick).any()

    # central differences of the forces; the law is piecewise smooth, and no sample
    # sits within the step of a switch for this seed.  Measured: 1.7e-9 of max |J|.
    def forces(x):
        return aft.evaluate(s, H, x.reshape(X.shape), jacobian=False).F.ravel()

    J_fd = fd_jacobian(forces, X.ravel(), 1e-7)
    assert np.abs(res.J - J_fd).max() <= 1e-6 * np.abs(res.J).max()


def contact_points(cp, case, rng, m):
    """u (m, 3) and state (m, 2) of ContactPairs ``cp`` in regime ``case``.

    Stick radius of the elastic slip |e| = g_T - w: mu p_N / k_T (gamma uncapped).
    """
    if case == "open":
        g = rng.uniform(0.05, 1.0, m)
    elif case.endswith("capped"):  # k_T free = mu eps_N |g| / gamma > eps_T,max
        g = -rng.uniform(1.5, 3.0, m) * cp.eps_t_max * LAW.gamma / (cp.mu * cp.eps_n)
    else:
        g = -rng.uniform(0.2, 0.6, m) * cp.eps_t_max * LAW.gamma / (cp.mu * cp.eps_n)
    kt = np.minimum(cp.mu * cp.eps_n * np.abs(g) / LAW.gamma, cp.eps_t_max)
    radius = cp.mu * cp.eps_n * np.abs(g) / kt
    factor = rng.uniform(0.2, 0.8, m) if case.startswith("stick") else rng.uniform(1.3, 3.0, m)
    phi = rng.uniform(0, 2 * np.pi, m)
    e = (factor * radius)[:, None] * np.column_stack([np.cos(phi), np.sin(phi)])
    gt = rng.normal(size=(m, 2))
    return np.column_stack([g - cp.gap, gt]), gt - e


@pytest.mark.parametrize("case", ["stick", "slip", "stick capped", "slip capped", "open"])
def test_contact_step_derivatives(case):
    rng = np.random.default_rng(7)
    m = 6
    cp = ContactPairs(np.zeros((3 * m, 1)), area=rng.uniform(0.5, 2.0, m),
                      eps_n=rng.uniform(1.0, 3.0, m), eps_t_max=rng.uniform(0.5, 2.0, m),
                      law=LAW, gap=rng.uniform(-0.1, 0.1, m))
    u, w = contact_points(cp, case, rng, m)
    st = cp.step(u, w)
    # the points are in the intended regime
    pn = -st.f[:, 0] / cp.area
    tau = np.hypot(st.f[:, 1], st.f[:, 2]) / cp.area
    if case == "open":
        assert np.all(st.f == 0.0)
    else:
        assert np.all(pn > 0)
        assert np.allclose(tau, cp.mu * pn) == case.startswith("slip")
    # each pair's derivatives: the pairs are independent, so perturb all at once
    h = 1e-6
    for k in range(3):
        du = np.zeros_like(u)
        du[:, k] = h
        p, q = cp.step(u + du, w), cp.step(u - du, w)
        # central differences of smooth pieces, no switch within the step: measured
        # <= 2.6e-10
        np.testing.assert_allclose(st.f_u[:, :, k], (p.f - q.f) / (2 * h), atol=1e-8)
        np.testing.assert_allclose(st.s_u[:, :, k], (p.state - q.state) / (2 * h), atol=1e-8)
    for k in range(2):
        dw = np.zeros_like(w)
        dw[:, k] = h
        p, q = cp.step(u, w + dw), cp.step(u, w - dw)
        np.testing.assert_allclose(st.f_s[:, :, k], (p.f - q.f) / (2 * h), atol=1e-8)
        np.testing.assert_allclose(st.s_s[:, :, k], (p.state - q.state) / (2 * h), atol=1e-8)


def test_dynamic_stiffness_and_derivative():
    """S(omega) is the coefficient map of M x'' + C x' + K x, dS/domega its derivative."""
    rng = np.random.default_rng(3)
    n = 3
    A = rng.normal(size=(3, n, n))
    M, C, K = (a @ a.T + n * np.eye(n) for a in A)
    H = Harmonics.of([0, 1, 2, 3], 64)
    w = 1.7
    # harmonic derivative against differentiating the synthesised series in time
    X = rng.normal(size=(H.n_coeff, n))
    t = H.tau / w
    dt = 1e-6

    def series(tt):
        cols = [np.ones_like(tt)] if H.has_zero else []
        for h in H.positive:
            cols += [np.cos(h * w * tt), np.sin(h * w * tt)]
        return np.column_stack(cols) @ X

    xdot_fd = (series(t + dt) - series(t - dt)) / (2 * dt)
    D = H.derivative(w)
    np.testing.assert_allclose(H.synthesis @ (D @ X), xdot_fd, atol=1e-7)
    # S X = coefficients of M x'' + C x' + K x (x' = D X, x'' = D^2 X)
    SX = (H.dynamic_stiffness(M, C, K, w) @ X.ravel()).reshape(X.shape)
    np.testing.assert_allclose(SX, D @ D @ X @ M.T + D @ X @ C.T + X @ K.T, atol=1e-12)
    # dS/domega: S is quadratic in omega, so central differences are exact to round-off
    h = 1e-4
    dS_fd = (H.dynamic_stiffness(M, C, K, w + h) - H.dynamic_stiffness(M, C, K, w - h)) / (2 * h)
    np.testing.assert_allclose(H.dynamic_stiffness_domega(M, C, K, w), dS_fd, atol=1e-9)


class _Captured(Exception):
    def __init__(self, fun, z0):
        self.fun, self.z0 = fun, z0


def capture_solve(monkeypatch, module, call):
    """Make ``module.solve`` raise _Captured with the residual closure of its ``call``-th call."""
    real = module.solve
    calls = []

    def spy(fun, z0, *args, **kwargs):
        calls.append(1)
        if len(calls) == call:
            raise _Captured(fun, np.array(z0, dtype=float))
        return real(fun, z0, *args, **kwargs)

    monkeypatch.setattr(module, "solve", spy)


def clamped_system(extra_elements=True):
    """2 DOF: dof 0 slides along the interface, dof 1 moves normal to it, coupled by K;
    a contact pair (normal = dof 1, tangent = dof 0) closed by the clamping load 1 N.
    With ``extra_elements``, a third DOF carrying a Jenkins and a gap spring."""
    law = FrictionLaw(gamma=0.5, mu_static=0.4, mu_dynamic=0.4, decay=0.0)
    if not extra_elements:
        M = np.diag([1.0, 1.5])
        K = np.array([[2.0, -0.5], [-0.5, 1.0]])
        Q = np.array([[0.0, 1.0], [1.0, 0.0], [0.0, 0.0]])
        s = System(M, K, static_force=np.array([0.0, -1.0]))
        return s.add(ContactPairs(Q, area=1.0, eps_n=50.0, eps_t_max=1e9, law=law))
    M = np.diag([1.0, 1.5, 0.8])
    K = np.array([[2.0, -0.5, -0.3], [-0.5, 1.0, 0.0], [-0.3, 0.0, 1.5]])
    Q = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    s = System(M, K, C=0.01 * K, static_force=np.array([0.0, -1.0, 0.0]))
    s.add(ContactPairs(Q, area=1.0, eps_n=50.0, eps_t_max=20.0, law=law))
    s.add(Jenkins([1.0, 0.0, -1.0], kt=1.0, fs=0.05))
    s.add(UnilateralSpring([0.0, 0.0, 1.0], k=2.0, gap=0.05))
    return s


def test_epmc_residual_jacobian(monkeypatch):
    s = clamped_system()
    H = Harmonics.of([0, 1, 2], 64)
    a = 0.3
    capture_solve(monkeypatch, EPMC_MODULE, 1)
    with pytest.raises(_Captured) as caught:
        epmc(s, amplitudes=[a], harmonics=H)
    fun = caught.value.fun
    # a point away from the solution where the contact sticks, slips and opens
    rng = np.random.default_rng(5)
    x0, _, _ = s.static_equilibrium()
    X = np.zeros((H.n_coeff, s.n))
    X[0] = x0
    X[1:] = rng.normal(size=(H.n_coeff - 1, s.n)) * [0.6, 0.02, 0.1]
    z = np.concatenate([X.ravel() / a, [1.05, 0.02]])
    _, J = fun(z, True)
    J_fd = fd_jacobian(lambda y: fun(y, False)[0], z, 1e-7)
    # measured: 1.0e-9 of max |J|
    assert np.abs(J - J_fd).max() <= 1e-6 * np.abs(J).max()
    # the frequency and xi columns, checked alone (the closure scales them by omega_l)
    assert np.abs(J[:, -2:] - J_fd[:, -2:]).max() <= 1e-6 * np.abs(J[:, -2:]).max()


def test_hbm_corrector_jacobian(monkeypatch):
    s = clamped_system()
    H = Harmonics.of([0, 1, 2], 64)
    capture_solve(monkeypatch, HBM_MODULE, 2)  # call 1: the first point; call 2: a corrector
    with pytest.raises(_Captured) as caught:
        hbm_frf(s, np.array([0.02, 0.0, 0.0]), omega_range=(0.5, 3.0), harmonics=H)
    fun, y0 = caught.value.fun, caught.value.z0
    rng = np.random.default_rng(6)
    y = y0 + 0.3 * np.abs(y0[:-1]).max() * np.append(rng.normal(size=y0.size - 1), 0.0)
    y[-1] = 1.3
    _, J = fun(y, True)
    J_fd = fd_jacobian(lambda v: fun(v, False)[0], y, 1e-7)
    # measured: 7.5e-11 of max |J|; the omega column 5.9e-10 of its max
    assert np.abs(J - J_fd).max() <= 1e-6 * np.abs(J).max()
    assert np.abs(J[:, -1] - J_fd[:, -1]).max() <= 1e-6 * np.abs(J[:, -1]).max()


# ------------------------------------------------ 2. ContactPairs against pair_law


def _compare_with_pair_law(law, gn, gt, ge, gtp, eps_n, eps_t_max, gap=None,
                           normal_law=LINEAR_LAW):
    """ContactPairs.step (area 1, w = g_T,prev - g_e,prev) against pair_law (gap 0 unless
    given, the linear normal law unless given)."""
    m = gn.size
    gap = np.zeros(m) if gap is None else gap
    cp = ContactPairs(np.zeros((3 * m, 1)), area=1.0, eps_n=eps_n, eps_t_max=eps_t_max,
                      law=law, gap=gap, normal_law=normal_law)
    st = cp.step(np.column_stack([gn, gt]), gtp - ge)
    states = []
    for p in range(m):
        pn, t1, t2, e1, e2, state, capped, _ = pair_law(
            gn[p], gt[p, 0], gt[p, 1], ge[p, 0], ge[p, 1], gtp[p, 0], gtp[p, 1], 0.0,
            PairConstants(eps_n[p], eps_t_max[p], gap[p]), law, normal_law)
        f_ref = np.array([-pn, t1, t2])
        g_e = gt[p] - st.state[p]  # the new elastic slip of ContactPairs
        scale = max(np.abs(f_ref).max(), 1e-300)
        assert np.abs(st.f[p] - f_ref).max() <= 1e-12 * scale, (p, st.f[p], f_ref)
        g_scale = max(np.abs(gt[p]).max(), np.abs(ge[p]).max(), 1e-300)
        assert np.abs(g_e - [e1, e2]).max() <= 1e-12 * g_scale, (p, g_e, (e1, e2))
        states.append((int(state), int(capped)))
    return states


def test_contact_pairs_match_transient_law():
    from slipdamp.contact.states import OPEN, SLIP, STICK

    rng = np.random.default_rng(11)
    m = 400
    eps_n = rng.uniform(1.0, 3.0, m)
    gamma = LAW.gamma
    # normal gaps from open to deep (capped above |g| = eps_T,max gamma / (mu eps_N))
    eps_t_max = rng.uniform(0.5, 2.0, m)
    g_cap = eps_t_max * gamma / (LAW.mu_dynamic * eps_n)
    gn = rng.uniform(-3.0, 1.0, m) * g_cap
    # trial elastic slips from well inside to well outside the stick circle
    ge = rng.normal(size=(m, 2)) * gamma
    gtp = rng.normal(size=(m, 2))
    gt = gtp + rng.normal(size=(m, 2)) * gamma
    states = _compare_with_pair_law(LAW, gn, gt, ge, gtp, eps_n, eps_t_max)
    seen = set(states)
    assert {(OPEN, 0), (STICK, 0), (SLIP, 0), (STICK, 1), (SLIP, 1)} <= seen


@pytest.mark.parametrize("stick", ["elastic_slip", "mindlin"])
@pytest.mark.parametrize("law_name", ["linear", "exponential", "rough"])
def test_contact_pairs_match_transient_law_normal_laws_and_gaps(law_name, stick):
    """The same comparison with every normal law (contact/normal.py), Mindlin's stick
    stiffness and random gaps: open, stick, slip and capped states all visited."""
    from slipdamp.contact.normal import exponential_law, normal_arrays, rough_law
    from slipdamp.contact.states import OPEN, SLIP, STICK

    rng = np.random.default_rng(21)
    m = 400
    normal = {
        "linear": LINEAR_LAW,
        "exponential": exponential_law(2.0, 0.5, 40.0),  # p0, c0, k_max: linear past h = 0.43
        "rough": rough_law(0.3, 50.0, 0.2, 100.0, 40.0),  # linear past h = 0.16
    }[law_name]
    ratio = 0.8 if stick == "mindlin" else 0.0
    law = FrictionLaw(gamma=0.2, mu_static=0.5, mu_dynamic=0.5, decay=0.0, stick_ratio=ratio)
    eps_n = rng.uniform(1.0, 3.0, m)
    gap = rng.uniform(0.0, 0.3, m)
    h = rng.uniform(-0.8, 2.0, m)  # overclosures from open to past the linear continuation
    gn = -h - gap
    _, pn, kn, _, _ = normal_arrays(gn + gap, eps_n, normal)
    kt = ratio * kn if ratio else 0.5 * pn / law.gamma
    eps_t_max = kt * rng.choice([0.5, 2.0], m) + 1e-3  # half capped
    radius = 0.5 * pn / np.maximum(np.minimum(kt, eps_t_max), 1e-300)
    ge = rng.normal(size=(m, 2)) * 0.1
    gtp = rng.normal(size=(m, 2))
    e = (radius * rng.uniform(0.2, 3.0, m))[:, None] * rng.normal(size=(m, 2))
    gt = gtp - ge + e
    states = _compare_with_pair_law(law, gn, gt, ge, gtp, eps_n, eps_t_max, gap, normal)
    assert {(OPEN, 0), (STICK, 0), (SLIP, 0), (STICK, 1), (SLIP, 1)} <= set(states)


@pytest.mark.parametrize("stick", ["elastic_slip", "mindlin"])
@pytest.mark.parametrize("law_name", ["exponential", "rough"])
def test_contact_step_derivatives_normal_laws(law_name, stick):
    """ContactPairs' derivatives with the exponential and rough laws (and Mindlin's stick
    stiffness) against central differences, at states in stick, slip, capped and past
    the linear continuation (pairs that switch state within the step are left out)."""
    from slipdamp.contact.normal import exponential_law, normal_arrays, rough_law

    rng = np.random.default_rng(31)
    m = 60
    normal = {"exponential": exponential_law(2.0, 0.5, 40.0),
              "rough": rough_law(0.3, 50.0, 0.2, 100.0, 40.0)}[law_name]
    ratio = 0.8 if stick == "mindlin" else 0.0
    law = FrictionLaw(gamma=0.2, mu_static=0.5, mu_dynamic=0.5, decay=0.0, stick_ratio=ratio)
    gap = rng.uniform(0.0, 0.3, m)
    h = rng.uniform(0.05, 1.5, m)  # every pair closed, some past the linear continuation
    _, pn, kn, _, _ = normal_arrays(-h, np.ones(m), normal)
    kt = ratio * kn if ratio else 0.5 * pn / law.gamma
    eps_t_max = kt * rng.choice([0.5, 2.0], m)
    cp = ContactPairs(np.zeros((3 * m, 1)), area=rng.uniform(0.5, 2.0, m), eps_n=1.0,
                      eps_t_max=eps_t_max, law=law, gap=gap, normal_law=normal)
    radius = 0.5 * pn / np.minimum(kt, eps_t_max)
    e = (radius * rng.uniform(0.2, 3.0, m))[:, None] * rng.normal(size=(m, 2))
    gt = rng.normal(size=(m, 2))
    u, w = np.column_stack([-h - gap, gt]), gt - e
    st = cp.step(u, w)
    step = 1e-7

    def on_cone(s):  # slipping: |tau| = mu p_N
        return np.isclose(np.hypot(*s.f[:, 1:].T), 0.5 * -s.f[:, 0], rtol=1e-12)

    def same(p, q):
        return (on_cone(st) == on_cone(p)) & (on_cone(st) == on_cone(q))

    kept = np.ones(m, dtype=bool)
    for k in range(3):
        du = np.zeros_like(u)
        du[:, k] = step
        p, q = cp.step(u + du, w), cp.step(u - du, w)
        ok = same(p, q)
        kept &= ok
        scale = np.abs(st.f_u).max()
        np.testing.assert_allclose(st.f_u[ok, :, k], ((p.f - q.f) / (2 * step))[ok],
                                   atol=1e-6 * scale)
        np.testing.assert_allclose(st.s_u[ok, :, k], ((p.state - q.state) / (2 * step))[ok],
                                   atol=1e-6)
    for k in range(2):
        dw = np.zeros_like(w)
        dw[:, k] = step
        p, q = cp.step(u, w + dw), cp.step(u, w - dw)
        ok = same(p, q)
        np.testing.assert_allclose(st.f_s[ok, :, k], ((p.f - q.f) / (2 * step))[ok],
                                   atol=1e-6 * np.abs(st.f_s).max())
        np.testing.assert_allclose(st.s_s[ok, :, k], ((p.state - q.state) / (2 * step))[ok],
                                   atol=1e-6)
    assert kept.sum() > 0.8 * m


def test_contact_pairs_frictionless_match_transient_law():
    law = FrictionLaw(gamma=0.2, mu_static=0.0, mu_dynamic=0.0, decay=0.0)
    rng = np.random.default_rng(12)
    m = 20
    gn = rng.uniform(-1.0, 1.0, m)
    _compare_with_pair_law(law, gn, rng.normal(size=(m, 2)), rng.normal(size=(m, 2)),
                           rng.normal(size=(m, 2)), np.full(m, 2.0), np.full(m, 1.0))


def test_contact_pairs_static_mu_without_decay():
    law = FrictionLaw(gamma=0.2, mu_static=0.6, mu_dynamic=0.4, decay=0.0)
    rng = np.random.default_rng(13)
    m = 50
    _compare_with_pair_law(law, rng.uniform(-1.0, 0.0, m), rng.normal(size=(m, 2)),
                           rng.normal(size=(m, 2)) * 0.2, rng.normal(size=(m, 2)),
                           np.full(m, 2.0), np.full(m, 1e9))


# ------------------------------------------------------- 3. the Jenkins oscillator

K_J, KT_J, FS_J = 1.0, 2.0, 0.1  # N/m, N/m, N: spring, Jenkins stiffness, slip force
XS_J = FS_J / KT_J  # m, the slip displacement x_s


def jenkins_system(k=K_J, kt=KT_J, fs=FS_J, c=None):
    C = None if c is None else c * np.eye(1)
    return System(np.eye(1), k * np.eye(1), C=C).add(Jenkins([1.0], kt, fs))


def jenkins_closed_form(X):
    """One-harmonic EPMC of m = 1, k, Jenkins (kt, fs), amplitude X (describing function).

    Past slip (X > x_s) the slider sticks for the phase theta* = arccos(1 - 2 x_s / X)
    after each reversal; the in-phase first harmonic of the hysteresis gives the
    stiffness k_J = (kt / pi)(theta* - sin(2 theta*) / 2), the loop area
    D = 4 fs (X - x_s), and the modal damping ratio D / (2 pi omega^2 X^2).  Below x_s
    the element is a spring kt: omega^2 = k + kt, no dissipation.
    """
    X = np.asarray(X, dtype=float)
    slip = X > XS_J
    th = np.arccos(1.0 - 2.0 * XS_J / np.where(slip, X, XS_J))
    k_j = np.where(slip, KT_J / np.pi * (th - np.sin(2 * th) / 2), KT_J)
    w2 = K_J + k_j
    D = np.where(slip, 4.0 * FS_J * (X - XS_J), 0.0)
    return np.sqrt(w2), D / (2 * np.pi * w2 * X**2), D


def test_jenkins_epmc_matches_closed_form():
    s = jenkins_system()
    a = np.geomspace(0.2 * XS_J, 50 * XS_J, 25)  # m = 1: modal amplitude = displacement
    b = epmc(s, amplitudes=a, harmonics=[1], n_time=512)
    assert b.converged.all()
    w, zeta, D = jenkins_closed_form(a)
    slip = a > XS_J
    # the AFT samples the stick-slip switches on a grid of 512 points per period:
    # measured max relative errors 1.9e-6 (omega), 2.4e-5 (zeta), 3.8e-5 (D)
    np.testing.assert_allclose(b.omega, w, rtol=1e-5)
    np.testing.assert_allclose(b.zeta[slip], zeta[slip], rtol=2e-4)
    np.testing.assert_allclose(b.dissipation[slip], D[slip], rtol=2e-4)
    # below x_s: a linear spring kt, undamped (measured |zeta| < 1e-16, omega exact)
    np.testing.assert_allclose(b.omega[~slip], np.sqrt(K_J + KT_J), rtol=1e-12)
    assert np.abs(b.zeta[~slip]).max() < 1e-12
    assert np.abs(b.dissipation[~slip]).max() < 1e-12
    assert b.stuck_omega == pytest.approx(np.sqrt(K_J + KT_J), rel=1e-14)


def test_jenkins_qsma_matches_secant_closed_form():
    s = jenkins_system()
    # levels in stick, at the slip onset (x_s itself not among them: the work of each load
    # step is the element's closed form, so the kink at x_s needs no load step of its own)
    # and in macroslip
    onset = XS_J * np.array([0.999, 1.0001, 1.001, 1.01, 1.1])
    a = np.sort(np.r_[np.geomspace(0.2 * XS_J, 50 * XS_J, 12), onset])
    b = qsma(s, amplitudes=a)
    slip = a > XS_J
    # secant stiffness of the virgin curve: k + min(kt, fs / X); Masing's dissipation
    # D = 4 fs (X - x_s), as for the harmonic loop.  Measured: omega 2.2e-16, D 4.2e-13
    # (at 1.0001 x_s: D is 8 [W - X alpha / 2], a difference 1e-4 of W, so the round-off
    # of W, ~1e-16 W, is ~1e-12 of D there)
    w2 = K_J + np.minimum(KT_J, FS_J / a)
    D = np.where(slip, 4.0 * FS_J * (a - XS_J), 0.0)
    np.testing.assert_allclose(b.omega, np.sqrt(w2), rtol=1e-12)
    np.testing.assert_allclose(b.dissipation[slip], D[slip], rtol=1e-11)
    np.testing.assert_allclose(b.zeta[slip], D[slip] / (2 * np.pi * w2[slip] * a[slip] ** 2),
                               rtol=1e-11)
    # before the slider slips: no dissipation, exactly
    assert np.all(b.dissipation[~slip] == 0.0) and np.all(b.zeta[~slip] == 0.0)


def test_qsma_adds_the_viscous_work_of_the_cycle():
    """With C = c: at stick zeta = c / (2 omega) exactly (pi omega c X^2 per cycle), and past
    slip the friction's D = 4 fs (X - x_s) on top; EPMC's viscous part is the same."""
    c = 0.02
    a = XS_J * np.array([0.3, 0.8, 2.0, 10.0])
    b = qsma(jenkins_system(c=c), amplitudes=a)
    w = np.sqrt(K_J + np.minimum(KT_J, FS_J / a))
    D = np.pi * w * c * a**2 + np.where(a > XS_J, 4.0 * FS_J * (a - XS_J), 0.0)
    np.testing.assert_allclose(b.dissipation, D, rtol=1e-12)
    np.testing.assert_allclose(b.zeta[a < XS_J], c / (2 * w[a < XS_J]), rtol=1e-12)
    e = epmc(jenkins_system(c=c), amplitudes=a[:1], harmonics=1)
    assert e.zeta[0] == pytest.approx(b.zeta[0], rel=1e-6)


def test_qsma_exact_at_any_number_of_load_steps():
    """One load step per level, the slip onset inside a step: still the closed form
    (the trapezoidal rule on alpha(q) with 4 sub-steps was 1.8 % low near the onset)."""
    a = XS_J * np.array([0.5, 1.05, 1.3, 3.0, 20.0])
    b = qsma(jenkins_system(), amplitudes=a, substeps=1)
    D = np.where(a > XS_J, 4.0 * FS_J * (a - XS_J), 0.0)
    np.testing.assert_allclose(b.dissipation, D, rtol=1e-12, atol=0.0)  # measured 6.7e-16


# ---- microslip: Jenkins elements of different slip forces in parallel (an Iwan model)

IWAN_KT = np.array([1.0, 0.6, 0.4])  # N/m
IWAN_FS = np.array([0.02, 0.03, 0.06])  # N: slip at x_s = 0.02, 0.05, 0.15 m


def iwan_system():
    return System(np.eye(1), K_J * np.eye(1)).add(Jenkins(np.ones((3, 1)), IWAN_KT, IWAN_FS))


def iwan_closed_forms(X):
    """QSMA's secant and EPMC's one-harmonic (describing function) closed forms.

    Each element i slips past x_i = fs_i / kt_i: secant force min(kt_i X, fs_i),
    first-harmonic stiffness (kt_i / pi)(theta_i - sin(2 theta_i) / 2) with
    theta_i = arccos(1 - 2 x_i / X), loop area 4 fs_i (X - x_i); Masing's loop of the
    sum is the sum of the loops.  Returns (omega_qsma, omega_epmc, D).
    """
    X = np.asarray(X, float)[:, None]
    xi = IWAN_FS / IWAN_KT
    slip = X > xi
    th = np.arccos(1.0 - 2.0 * xi / np.where(slip, X, xi))
    k_df = np.where(slip, IWAN_KT / np.pi * (th - np.sin(2 * th) / 2), IWAN_KT).sum(axis=1)
    f_sec = np.minimum(IWAN_KT * X, IWAN_FS).sum(axis=1)
    D = np.where(slip, 4.0 * IWAN_FS * (X - xi), 0.0).sum(axis=1)
    X = X[:, 0]
    return np.sqrt(K_J + f_sec / X), np.sqrt(K_J + k_df), D


#: stick, the first element's onset, microslip (one or two of three slipping), macroslip
IWAN_LEVELS = np.array([0.005, 0.0199, 0.0201, 0.022, 0.03, 0.049, 0.051, 0.08, 0.14,
                        0.16, 0.3, 1.0, 3.0])


def test_iwan_qsma_matches_closed_form_through_microslip():
    a = IWAN_LEVELS
    b = qsma(iwan_system(), amplitudes=a)
    w, _, D = iwan_closed_forms(a)
    zeta = D / (2 * np.pi * w**2 * a**2)
    # measured: omega 2.2e-16, D and zeta 1.4e-13 (largest just past an onset)
    np.testing.assert_allclose(b.omega, w, rtol=1e-12)
    slip = D > 0
    np.testing.assert_allclose(b.dissipation[slip], D[slip], rtol=1e-11)
    np.testing.assert_allclose(b.zeta[slip], zeta[slip], rtol=1e-11)
    assert np.all(b.dissipation[~slip] == 0.0) and np.all(b.zeta[~slip] == 0.0)


@pytest.mark.slow
def test_iwan_epmc_matches_closed_form_through_microslip():
    """EPMC with one harmonic against the describing function: within 0.1 % in frequency
    and 0.5 % in damping over stick, microslip and macroslip (measured 1.1e-6, 1.8e-5:
    the AFT's 512 samples per period place each stick-slip switch to 1/512 of it)."""
    a = IWAN_LEVELS
    b = epmc(iwan_system(), amplitudes=a, harmonics=[1], n_time=512)
    assert b.converged.all()
    _, w, D = iwan_closed_forms(a)
    zeta = D / (2 * np.pi * w**2 * a**2)
    np.testing.assert_allclose(b.omega, w, rtol=1e-3)
    slip = D > 0
    np.testing.assert_allclose(b.zeta[slip], zeta[slip], rtol=5e-3)
    assert np.abs(b.zeta[~slip]).max() < 1e-12


def test_contact_pair_qsma_is_the_jenkins_closed_form():
    """A contact pair with its stick stiffness capped (k_T = eps_T,max) under a constant
    normal load is a Jenkins element kt = A eps_T,max, fs = mu p_N A: QSMA through the
    contact pair's adaptive work integration (masing.py) gives the closed form.

    2 DOF, uncoupled: dof 0 tangential (k = 1), dof 1 normal (k = 1, pressed by 1 N
    into eps_N = 50); the mode is dof 0 alone, so g_N stays at the static value."""
    law = FrictionLaw(gamma=0.05, mu_static=0.4, mu_dynamic=0.4, decay=0.0)
    Q = np.array([[0.0, 1.0], [1.0, 0.0], [0.0, 0.0]])
    s = System(np.eye(2), np.diag([1.0, 1.0]), static_force=np.array([0.0, -1.0]))
    s.add(ContactPairs(Q, area=1.0, eps_n=50.0, eps_t_max=2.0, law=law))
    x0, _, _ = s.static_equilibrium()
    p_n = -50.0 * x0[1]  # Pa (area 1): the normal force that balances the load and K
    kt, fs = 2.0, 0.4 * p_n
    assert kt < 0.4 * p_n / 0.05  # the cap acts: k_T = eps_T,max
    xs = fs / kt
    a = xs * np.array([0.3, 0.9, 1.001, 1.02, 1.5, 4.0, 30.0])
    b, work = qsma_with_work(s, mode=0, amplitudes=a)
    D = np.where(a > xs, 4.0 * fs * (a - xs), 0.0)
    w2 = 1.0 + np.minimum(kt, fs / a)
    # measured: omega 2.2e-16, D 3.3e-13; the estimated error of the work <= 1e-15 of
    # it (every regime change located, the stick and slip pieces linear)
    np.testing.assert_allclose(b.omega, np.sqrt(w2), rtol=1e-12)
    slip = a > xs
    np.testing.assert_allclose(b.dissipation[slip], D[slip], rtol=1e-9)
    assert np.all(b.dissipation[~slip] == 0.0)
    assert np.all(work.slipped == slip)
    assert np.all(work.error <= 1e-9 * np.abs(work.work))


def _multi_harmonic_jenkins():
    a = np.geomspace(1.5 * XS_J, 50 * XS_J, 8)
    b = epmc(jenkins_system(), amplitudes=a, harmonics=[1, 3, 5])  # n_time 80 by default
    assert b.converged.all()
    H = b.harmonics
    # xi pi omega sum_h h^2 |X_h|^2: the work per cycle of the negative damping
    # -xi M x' (m = 1) on the motion, with xi = 2 zeta omega
    x_norm = np.array([sum(h * h * H.amplitude(X, h)[0] ** 2 for h in H.positive) for X in b.X])
    D_xi = 2.0 * b.zeta * b.omega * np.pi * b.omega * x_norm
    return b, D_xi


def test_jenkins_epmc_energy_balance():
    """The harmonic-balance solution dissipates in the slider what -xi M x' supplies.

    The element's work per cycle from the AFT samples and the motion's derivative,
    oint f du = (2 pi / N) sum_j f_j (du/dtau)_j, exact for the truncated motion.
    """
    b, D_xi = _multi_harmonic_jenkins()
    H = b.harmonics
    s = jenkins_system()
    for X, d in zip(b.X, D_xi, strict=True):
        f = aft.evaluate(s, H, X, jacobian=False).cycles[0].f[:, 0, 0]
        du = H.synthesis @ (H.derivative(1.0) @ X)[:, 0]
        work = float(f @ du) * 2 * np.pi / H.n_time
        assert work == pytest.approx(d, rel=1e-6)  # measured: 2.6e-11 (Newton's tolerance)


def test_jenkins_epmc_dissipation_is_the_balanced_work():
    b, D_xi = _multi_harmonic_jenkins()
    np.testing.assert_allclose(b.dissipation, D_xi, rtol=1e-6)


# ------------------------------------------------------------- 4. linear limits


def test_clamped_contact_small_amplitude_is_the_stuck_mode():
    s = clamped_system(extra_elements=False)
    x0, _, KT = s.static_equilibrium()
    assert x0[1] < 0  # the clamping load closes the pair: g_N < 0
    modes = s.stuck_modes()
    # the tangent is not symmetric: k_T depends on g_N and the static tangential
    # displacement is not zero, so d tau / d g_N = (dk_T / dg_N) e != 0.  The exact
    # small-amplitude limit is the eigenvalue of the tangent itself; stuck_modes
    # takes its symmetric part (relative difference here 1.9e-5 and 1.6e-6)
    w_exact = np.sqrt(np.sort(np.linalg.eigvals(np.linalg.solve(s.M, KT)).real))
    a = [1e-6, 1e-5, 1e-4]  # << gamma = 0.5 and the static penetration 0.02
    for mode in (0, 1):
        b = epmc(s, mode=mode, amplitudes=a, harmonics=[0, 1, 2, 3])
        assert b.converged.all()
        # measured: 8.9e-11 from the tangent's eigenvalue, |zeta| < 1e-12
        np.testing.assert_allclose(b.omega, w_exact[mode], rtol=1e-9)
        np.testing.assert_allclose(b.omega, modes.omega[mode], rtol=1e-4)
        assert np.abs(b.zeta).max() < 1e-6


def test_rayleigh_damping_at_every_amplitude():
    M = np.diag([1.0, 2.0])
    K = np.array([[3.0, -1.0], [-1.0, 2.0]])
    alpha, beta = 0.02, 0.003
    s = System(M, K, C=alpha * M + beta * K)
    a = [1e-6, 1e-2, 1.0, 1e3]
    for mode, w in enumerate(s.stuck_modes().omega):
        b = epmc(s, mode=mode, amplitudes=a, harmonics=3)
        assert b.converged.all()
        # modal damping of a proportionally damped mode (measured: exact to 2e-16)
        np.testing.assert_allclose(b.omega, w, rtol=1e-12)
        np.testing.assert_allclose(b.zeta, alpha / (2 * w) + beta * w / 2, rtol=1e-12)
        # and the viscous work per cycle is 2 pi omega^2 a^2 zeta (one harmonic)
        np.testing.assert_allclose(b.dissipation, 2 * np.pi * w**2 * np.square(a) * b.zeta,
                                   rtol=1e-12)


# ------------------------------------------------------- 5. the bilinear oscillator


def test_bilinear_oscillator_frequency():
    k1, k2 = 1.0, 3.0
    s = System(np.eye(1), k1 * np.eye(1)).add(UnilateralSpring([1.0], k2, 0.0))
    w1, w2 = np.sqrt(k1), np.sqrt(k1 + k2)
    # half a period on each side of the gap: T = pi / w1 + pi / w2
    w_exact = 2 * w1 * w2 / (w1 + w2)
    b = epmc(s, amplitudes=[1e-3, 0.1, 1.0, 10.0], harmonics=9, n_time=256)
    assert b.converged.all()
    assert b.stuck_omega == pytest.approx(w1)  # the tangent at u = 0: the spring off
    # measured 4.9e-7 (harmonics 0..9; 4.3e-8 with 0..15); the problem is homogeneous
    # of degree one, so the frequency is amplitude-independent to round-off
    np.testing.assert_allclose(b.omega, w_exact, rtol=1e-5)
    assert np.ptp(b.omega) < 1e-9  # the solver's relative tolerance (newton.TOLERANCE)
    assert np.abs(b.zeta).max() < 1e-10  # conservative: zero to the solver's tolerance


# --------------------------------------- 6. HBM against time integration (steady states)

#: gap oscillator: m = 1, k = 1, c = 0.1 (zeta 5 %), spring 4 N/m past the gap 0.5 m,
#: force 0.1 N: the linear response grazes the gap near 0.91 rad/s, the resonance bends
#: to about 1.165 rad/s, and between the folds (1.09-1.165 rad/s) three solutions coexist
GAP = dict(c=0.1, k2=4.0, gap=0.5, force=0.1)


def gap_system():
    c, k2, gap = GAP["c"], GAP["k2"], GAP["gap"]
    return System(np.eye(1), np.eye(1), C=c * np.eye(1)).add(UnilateralSpring([1.0], k2, gap))


def gap_time_series(omega, y0, periods):
    """x'' + c x' + x + k2 max(0, x - gap) = f cos(omega t)."""
    c, k2, gap, f = GAP["c"], GAP["k2"], GAP["gap"], GAP["force"]

    def rhs(t, y):
        x, v = y
        return [v, f * np.cos(omega * t) - c * v - x - (k2 * (x - gap) if x > gap else 0.0)]

    T = 2 * np.pi / omega
    sol = solve_ivp(rhs, (0.0, periods * T), y0, method="DOP853", rtol=RTOL, atol=ATOL,
                    dense_output=True)
    return lambda t: sol.sol(t)[0]


@pytest.fixture(scope="module")
def gap_branch():
    s = gap_system()
    br = hbm_frf(s, np.array([GAP["force"]]), omega_range=(0.5, 2.0), harmonics=7)
    return s, br


@pytest.mark.parametrize("omega", [1.0, 1.05, 1.3])
def test_gap_oscillator_hbm_matches_time_integration(gap_branch, omega):
    s, br = gap_branch
    H = br.harmonics
    # a single-valued part of the branch: below the lower fold (in contact) or above
    # the upper one (out of contact)
    seg = slice(0, br.folds[0]) if omega < br.omega[br.folds[-1]] else slice(br.folds[-1], None)
    assert br.stable[seg].all()
    X_branch = on_segment(br, seg, omega)
    X, J = hb_point(s, H, omega, X_branch, np.array([GAP["force"]]))
    assert hill(s.M, s.C, H, omega, J).stable
    # from rest, 80 periods: the transient decays as exp(-c t / 2), to < 1e-8
    a_ti, peak_ti = last_period(gap_time_series(omega, [0.0, 0.0], 80), omega, 80)
    # harmonics 0..7 truncate the contact force's kinks: measured relative errors of
    # the first harmonic 1.8e-5 (1.0 rad/s), 1.5e-4 (1.05), 3e-9 (1.3, no contact);
    # of the peak 1.2e-4, 6.5e-4, 4e-9
    assert first_harmonic(H, X) == pytest.approx(a_ti, rel=1e-3)
    assert peak(H, X) == pytest.approx(peak_ti, rel=2e-3)
    # the branch's own points, interpolated (cubic) at omega: measured 6.7e-4, 3.2e-4,
    # 2.6e-6
    assert first_harmonic(H, X_branch) == pytest.approx(a_ti, rel=5e-3)


#: Jenkins oscillator: m = 1, k = 1, kt = 1, fs = 0.05 N, c = 0.05, force 0.04 N: the
#: slider slips over most of the range and the resonance softens from sqrt(2) to 1.19
JEN = dict(k=1.0, kt=1.0, fs=0.05, c=0.05, force=0.04)


def jenkins_time_series(omega, periods):
    """x'' + c x' + k x + f_J = f cos(omega t) with the exact Jenkins law, from rest.

    Integrated phase by phase: stick (f_J' = kt x') until |f_J| reaches fs, slip
    (f_J = +-fs) until the velocity reverses; each phase is smooth.
    """
    k, kt, fs, c, f = (JEN[n] for n in ("k", "kt", "fs", "c", "force"))
    T = 2 * np.pi / omega
    t_end = periods * T

    def stick(t, y):
        return [y[1], f * np.cos(omega * t) - c * y[1] - k * y[0] - y[2], kt * y[1]]

    def slip(t, y):
        return [y[1], f * np.cos(omega * t) - c * y[1] - k * y[0] - y[2], 0.0]

    def to_pos(t, y):
        return y[2] - fs

    def to_neg(t, y):
        return y[2] + fs

    def reversal(t, y):
        return y[1]

    for ev, d in ((to_pos, 1), (to_neg, -1)):
        ev.terminal, ev.direction = True, d
    reversal.terminal = True
    t, y, mode, pieces = 0.0, np.zeros(3), 0, []  # mode 0 stick, +-1 slip
    while t < t_end:
        if mode == 0:
            sol = solve_ivp(stick, (t, t_end), y, method="DOP853", rtol=RTOL, atol=ATOL,
                            events=[to_pos, to_neg], dense_output=True)
        else:
            reversal.direction = -mode
            sol = solve_ivp(slip, (t, t_end), y, method="DOP853", rtol=RTOL, atol=ATOL,
                            events=[reversal], dense_output=True)
        pieces.append((t, sol.t[-1], sol.sol))
        t, y = sol.t[-1], sol.y[:, -1].copy()
        if sol.status == 1:  # a switch
            if mode == 0:
                mode = 1 if sol.t_events[0].size else -1
                y[2] = mode * fs
            else:
                mode, y[1] = 0, 0.0

    def x(tt):
        out = np.empty_like(tt)
        for a, b, piece in pieces:
            m = (tt >= a) & (tt <= b)
            if m.any():
                out[m] = piece(tt[m])[0]
        return out

    return x


@pytest.fixture(scope="module")
def jenkins_branch():
    s = jenkins_system(JEN["k"], JEN["kt"], JEN["fs"], JEN["c"])
    br = hbm_frf(s, np.array([JEN["force"]]), omega_range=(0.6, 2.0), harmonics=7)
    return s, br


@pytest.mark.parametrize("omega", [1.1, 1.2, 1.3])
def test_jenkins_hbm_matches_time_integration(jenkins_branch, omega):
    s, br = jenkins_branch
    H = br.harmonics
    assert br.folds.size == 0 and br.stable.all()
    X_branch = on_segment(br, slice(None), omega)
    X, J = hb_point(s, H, omega, X_branch, np.array([JEN["force"]]))
    assert hill(s.M, s.C, H, omega, J).stable
    # from rest, 100 periods (viscous decay exp(-c t / 2) <= 6e-6 of the initial
    # transient, friction damping besides)
    a_ti, peak_ti = last_period(jenkins_time_series(omega, 100), omega, 100)
    # harmonics 0..7 (n_time 112): measured relative errors of the first harmonic
    # 1.4e-5, 2.3e-4, 4.4e-4 and of the peak 2.2e-5, 2.7e-4, 4.4e-4 at 1.1, 1.2, 1.3 rad/s
    assert first_harmonic(H, X) == pytest.approx(a_ti, rel=2e-3)
    assert peak(H, X) == pytest.approx(peak_ti, rel=2e-3)
    # the branch's points are coarse here (x_ref, the stuck linear peak, is 5x the
    # response): cubic interpolation measured 4.3e-3, 6.2e-3, 4.2e-4
    assert first_harmonic(H, X_branch) == pytest.approx(a_ti, rel=2e-2)


# ------------------------------------------------------- 7. the jump (two folds)


def test_gap_oscillator_folds_and_middle_branch_unstable(gap_branch):
    s, br = gap_branch
    assert br.folds.size >= 2
    first, last = br.folds[0], br.folds[-1]
    # the frequency rises along the upper branch up to the first fold (the peak of the
    # resonance), falls over the middle branch and rises again past the last fold
    assert np.all(np.diff(br.omega[:first]) > 0)
    assert np.all(np.diff(br.omega[last:]) > 0)
    assert br.omega[last - 1] < br.omega[first] - 0.05
    # everything outside the folds is stable; the middle branch is unstable (robust to
    # a spurious isolated point or tiny fold pair near the top from the AFT's kinks:
    # at least 3/4 of the middle points; measured: all 6)
    outside = np.r_[0:first, last:br.omega.size]
    assert br.stable[outside].all()
    middle = br.stable[first:last]
    assert middle.size >= 3 and (~middle).mean() >= 0.75


def test_gap_oscillator_jump_by_time_integration(gap_branch):
    s, br = gap_branch
    H = br.harmonics
    first, last = br.folds[0], br.folds[-1]
    middle = [i for i in range(first, last) if not br.stable[i]]
    i_mid = middle[len(middle) // 2]
    omega = br.omega[i_mid]
    force = np.array([GAP["force"]])
    X_up, J_up = hb_point(s, H, omega, on_segment(br, slice(0, first), omega), force)
    X_lo, J_lo = hb_point(s, H, omega, on_segment(br, slice(last, None), omega), force)
    X_mid, J_mid = hb_point(s, H, omega, br.X[i_mid], force)
    # three solutions at one frequency, the outer two stable, the middle one a saddle
    # (measured Floquet exponents +0.063 and -0.163: they sum to -c)
    a_up, a_mid, a_lo = (first_harmonic(H, X) for X in (X_up, X_mid, X_lo))
    assert a_up > a_mid > a_lo
    assert hill(s.M, s.C, H, omega, J_up).stable and hill(s.M, s.C, H, omega, J_lo).stable
    exps = hill(s.M, s.C, H, omega, J_mid).exponents
    assert exps.real.max() > 1e-3
    D = H.derivative(omega)
    periods = 120

    def steady(X):
        y0 = [(H.synthesis @ X)[0, 0], (H.synthesis @ (D @ X))[0, 0]]
        return last_period(gap_time_series(omega, y0, periods), omega, periods)

    up, lo, mid = steady(X_up), steady(X_lo), steady(X_mid)
    # each stable start stays on its own branch: measured 4.6e-4 (upper, the harmonic
    # truncation of the contact force) and 1e-9 (lower, out of contact: linear)
    assert up[0] == pytest.approx(a_up, rel=2e-3)
    assert lo[0] == pytest.approx(a_lo, rel=1e-6)
    assert up[0] > 2 * lo[0]
    # the middle start leaves its branch and settles on one of the stable states
    # (measured: on the upper one within 30 periods, from the HB truncation error)
    assert abs(mid[0] - a_mid) > 0.05 * a_mid
    assert min(abs(mid[0] - up[0]) / up[0], abs(mid[0] - lo[0]) / lo[0]) < 1e-6


def test_hill_exponents_of_a_linear_oscillator():
    """Without elements the Floquet exponents are those of m x'' + c x' + k x: real
    part -c / (2 m) (their imaginary parts are defined modulo the harmonics of omega)."""
    c = 0.1
    s = System(np.eye(1), np.eye(1), C=c * np.eye(1))
    H = Harmonics.of(5)
    for omega in (0.3, 1.0, 2.7):
        st = hill(s.M, s.C, H, omega, H.dynamic_stiffness(s.M, s.C, s.K, omega))
        assert st.stable
        np.testing.assert_allclose(st.exponents.real, -c / 2, atol=1e-10)
        w_d = np.sqrt(1 - c**2 / 4)
        # Im lambda = +-w_d + h omega for some integer h
        im = st.exponents.imag[:, None] + np.array([w_d, -w_d])
        dist = np.abs(np.mod(im / omega + 0.5, 1.0) - 0.5).min(axis=1)
        assert dist.max() < 1e-9


def test_static_equilibrium_of_a_coupled_clamped_pair():
    """The stuck equilibrium of a pair whose normal and tangential motions K couples
    (full Newton steps cycled here between slip states: the line search is needed)."""
    law = FrictionLaw(gamma=0.01, mu_static=0.4, mu_dynamic=0.4, decay=0.0)
    K = np.array([[2.0, -0.5], [-0.5, 1.0]])
    Q = np.array([[0.0, 1.0], [1.0, 0.0], [0.0, 0.0]])
    s = System(np.diag([1.0, 1.5]), K, static_force=np.array([0.0, -1.0]))
    s.add(ContactPairs(Q, area=1.0, eps_n=50.0, eps_t_max=1e9, law=law))
    x, _, _ = s.static_equilibrium()
    # the stuck solution: K x + (k_T x_0, eps_N x_1) = (0, -1), |x_0| < gamma
    assert abs(x[0]) < law.gamma and x[1] < 0


# --------------------------------------------------- preloads, mu_S, dissipation, folds


def test_static_equilibrium_of_preloaded_elements():
    rng = np.random.default_rng(1)
    s = mixed_system(rng)  # a gap spring with gap -0.3 and a pair with gap -0.2
    x, _, _ = s.static_equilibrium()
    f, _, _ = s.internal_force(x, [e.initial_state() for e in s.elements])
    # zero to the solver's relative tolerance (newton.TOLERANCE) of the preload forces
    assert np.abs(s.K @ x + f).max() < 1e-9 * np.abs(f).max()


def test_hbm_follows_a_sharp_resonance_to_the_end():
    s = System(np.eye(1), np.eye(1), C=0.04 * np.eye(1)).add(UnilateralSpring([1.0], 4.0, 0.5))
    # the default step control resolves the AFT's kinks along the sharp top (small
    # fold pairs): measured 152 points to the end; the limit is what a creeping step
    # (the corners' constant turning) would exceed
    br = hbm_frf(s, np.array([0.05]), omega_range=(0.5, 2.0), harmonics=7, max_points=300)
    assert br.omega.min() > 0.0 and br.omega[-1] == pytest.approx(2.0)
    assert br.omega.size < 250


def test_sparse_hill_path_agrees_with_the_dense_one(monkeypatch):
    """The large-system path of hbm._stable (the exponents nearest 0 from the
    continuation's own factorisation) marks the same points unstable as the
    dense Hill eigenproblem on the hardening gap oscillator's folded branch."""
    from slipdamp.nonlinear import hbm as hbm_module

    s = System(np.eye(1), np.eye(1), C=0.1 * np.eye(1)).add(UnilateralSpring([1.0], 4.0, 0.5))
    # a coarse branch (4 points per peak) is enough: both paths see the same points
    dense = hbm_frf(s, np.array([0.1]), omega_range=(0.6, 2.0), harmonics=7, points_per_peak=4)
    monkeypatch.setattr(hbm_module, "HILL_DENSE_MAX", 0)
    sparse = hbm_frf(s, np.array([0.1]), omega_range=(0.6, 2.0), harmonics=7, points_per_peak=4)
    assert (~dense.stable).sum() >= 3  # the branch does fold and has an unstable part
    np.testing.assert_array_equal(sparse.omega, dense.omega)
    np.testing.assert_array_equal(sparse.stable, dense.stable)
