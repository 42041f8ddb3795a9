"""The compiled AFT march (aft.march_compiled) against the Python march (aft.march).

Both evaluate the same laws over the same samples; the compiled one carries the
history's derivative by the local harmonics instead of by the samples, so its
Jacobian is summed in another order.  The forces must agree to round-off of
the force scale and the Jacobian to round-off of its largest entry: each entry
is a sum of N n_coeff products of O(max |J|) terms, so the difference of two
summation orders is bounded by about N eps max |J| = 64 x 2.2e-16 = 1.4e-14
(measured 2e-16 to 6e-16); the bound 1e-12 leaves room for longer sums.
"""

from __future__ import annotations

import numpy as np
import pytest

from slipdamp.contact.law import FrictionLaw
from slipdamp.contact.normal import exponential_law
from slipdamp.nonlinear import ContactPairs, Harmonics, Jenkins, System, UnilateralSpring, aft

#: relative agreement of the compiled and Python marches (module docstring)
RTOL = 1e-12


def system(rng, n=5, ratio=0.0, normal_law=None):
    """Two Jenkins sliders, two gap springs (one preloaded) and three contact pairs
    (gaps 0, +0.1, -0.2; the third capped at eps_T,max = 1) on random Q."""
    law = FrictionLaw(gamma=0.2, mu_static=0.5, mu_dynamic=0.5, decay=0.0, stick_ratio=ratio)
    s = System(np.eye(n), 3.0 * np.eye(n))
    s.add(Jenkins(rng.normal(size=(2, n)), kt=[2.0, 3.0], fs=[0.3, 0.5]))
    s.add(UnilateralSpring(rng.normal(size=(2, n)), k=[1.5, 2.0], gap=[0.2, -0.3]))
    kw = {} if normal_law is None else {"normal_law": normal_law}
    s.add(ContactPairs(rng.normal(size=(9, n)), area=[1.0, 0.7, 0.4], eps_n=[4.0, 6.0, 5.0],
                       eps_t_max=[5.0, 5.0, 1.0], law=law, gap=[0.0, 0.1, -0.2], **kw))
    return s


def compare(s, H, X):
    fast = aft.evaluate(s, H, X, jacobian=True, compiled=True)
    slow = aft.evaluate(s, H, X, jacobian=True, compiled=False)
    assert np.abs(fast.F - slow.F).max() <= RTOL * np.abs(slow.F).max()
    assert np.abs(fast.J - slow.J).max() <= RTOL * np.abs(slow.J).max()
    for a, b in zip(fast.cycles, slow.cycles, strict=True):
        assert np.abs(a.f - b.f).max() <= RTOL * max(np.abs(b.f).max(), 1e-300)
        assert np.allclose(a.dissipation, b.dissipation, rtol=RTOL, atol=0.0)
    no_jac = aft.evaluate(s, H, X, jacobian=False, compiled=True)
    assert no_jac.J is None and np.array_equal(no_jac.F, fast.F)
    return slow


@pytest.mark.parametrize("harmonics", [[0, 1, 2, 3], [0, 1, 3, 5], 7])
def test_compiled_march_equals_python_on_random_states(harmonics):
    rng = np.random.default_rng(11)
    s = system(rng)
    H = Harmonics.of(harmonics)
    for _ in range(3):
        X = 0.5 * rng.normal(size=(H.n_coeff, s.n))
        slow = compare(s, H, X)
    # the motions visit stick, slip and opening (else the test would miss branches)
    jen, gap, pairs = slow.cycles
    fj = np.abs(jen.f[..., 0])
    assert np.any(fj < 0.99 * 0.3) and np.any(np.isclose(fj, 0.3))
    assert np.any(gap.f[..., 0] == 0.0) and np.any(gap.f[..., 0] != 0.0)
    pn = -pairs.f[..., 0]
    assert np.any(pn == 0.0) and np.any(pn > 0.0)


@pytest.mark.parametrize("variant", ["mindlin", "exponential"])
def test_compiled_march_other_laws(variant):
    """Mindlin's stick stiffness k_T = r k_N and the exponential pressure law."""
    rng = np.random.default_rng(5)
    if variant == "mindlin":
        s = system(rng, ratio=0.3)
    else:
        s = system(rng, normal_law=exponential_law(2.0, 0.3, 40.0))
    H = Harmonics.of(3)
    for _ in range(3):
        compare(s, H, 0.5 * rng.normal(size=(H.n_coeff, s.n)))


def test_unknown_elements_use_the_python_march():
    """An element without ``compiled()`` is marched in Python, with the same result."""

    class Plain(Jenkins):
        compiled = None

    rng = np.random.default_rng(2)
    n = 3
    q = rng.normal(size=(2, n))
    a = System(np.eye(n), np.eye(n)).add(Jenkins(q, kt=1.0, fs=0.2))
    b = System(np.eye(n), np.eye(n)).add(Plain(q, kt=1.0, fs=0.2))
    H = Harmonics.of(3)
    X = rng.normal(size=(H.n_coeff, n))
    ra, rb = aft.evaluate(a, H, X), aft.evaluate(b, H, X)
    assert np.abs(ra.J - rb.J).max() <= RTOL * np.abs(rb.J).max()
