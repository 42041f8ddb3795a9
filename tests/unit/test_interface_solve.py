"""The interface solve's linear algebra (solver/reduced/interface_solve.py) against dense numpy.

The capacitance form d = -r + W U z, K z = -V^T r must be the Newton
direction of J d = -r, J = I - W D, on the rows the iteration tracks (every
normal row, the tangential rows of the closed pairs), for every mix of
open, stick, slip and frictionless pairs.
"""

from __future__ import annotations

import numpy as np
import pytest

from slipdamp.contact.states import OPEN, SLIP, STICK
from slipdamp.solver.reduced import interface_solve as isv


def _tangent(rng, state):
    """A 3 x 3 block with the structure pair_tangent gives in ``state``."""
    d = np.zeros((3, 3))
    if state == OPEN:
        return d
    d[0, 0] = -rng.uniform(1.0, 2.0)
    d[1:, 0] = rng.standard_normal(2)  # the friction's pressure coupling
    if state == STICK:
        d[1, 1] = d[2, 2] = -rng.uniform(0.5, 1.5)
    elif state == SLIP:
        t = rng.standard_normal(2)
        t /= np.linalg.norm(t)
        d[1:, 1:] = -rng.uniform(0.5, 1.5) * np.outer(t, t)
    return d


def _problem(states, seed=0):
    rng = np.random.default_rng(seed)
    n = len(states)
    m = 3 * n
    a = rng.standard_normal((m, m))
    w = 0.3 * (a @ a.T) / m + 0.2 * np.eye(m)  # a compliance: symmetric, positive
    d = np.array([_tangent(rng, s) for s in states])
    frictionless = [i for i, s in enumerate(states) if s == "frictionless"]
    st = np.array([SLIP if s == "frictionless" else s for s in states], dtype=np.int8)
    for i in frictionless:
        d[i, 1:, 0] = 0.0
    r = rng.standard_normal(m)
    for p in range(n):
        if st[p] == OPEN:
            r[3 * p + 1 : 3 * p + 3] = 0.0  # as residual() leaves them
    return w, d, st, r


def _trial(d, st, idx=None, lam=None):
    """An interface_solve.Trial holding the tangents ``d``, states ``st``, closed list ``idx``."""
    n = st.shape[0]
    trial = isv.new_trial(n)
    trial.D[:] = d
    trial.values.state[:] = st
    if idx is not None:
        trial.closed[:] = idx
    if lam is not None:
        trial.lam[:] = lam
    return trial


def _tracked_rows(st):
    rows = []
    for p, s in enumerate(st):
        rows += [3 * p] if s == OPEN else [3 * p, 3 * p + 1, 3 * p + 2]
    return np.array(rows)


@pytest.mark.parametrize(
    "states",
    [
        [STICK, SLIP, OPEN, SLIP, STICK, OPEN, SLIP],
        [SLIP] * 6,
        [OPEN, OPEN, OPEN],
        [STICK, "frictionless", OPEN, SLIP],
    ],
    ids=["mixed", "all-slip", "all-open", "frictionless"],
)
def test_capacitance_direction_is_the_newton_direction(states):
    w, d, st, r = _problem(states)
    n = st.shape[0]
    m = 3 * n
    idx = np.array([p for p in range(n) if st[p] != OPEN] + [0] * n, dtype=np.int64)[:n]
    closed = int((st != OPEN).sum())
    fac = isv.new_factors(n)
    trial = _trial(d, st, idx)
    isv._refactor(w, trial, closed, fac)
    dg = np.zeros(m)
    dl = np.zeros(m)
    isv._direction(w, r, trial, closed, dg, dl, fac, False)
    big_d = np.zeros((m, m))
    for p in range(n):
        big_d[3 * p : 3 * p + 3, 3 * p : 3 * p + 3] = d[p]
    expected = np.linalg.solve(np.eye(m) - w @ big_d, -r)
    rows = _tracked_rows(st)
    np.testing.assert_allclose(dg[rows], expected[rows], rtol=1e-10, atol=1e-12)
    untracked = np.setdiff1d(np.arange(m), rows)
    assert np.all(dg[untracked] == 0.0)  # an open pair's tangential rows stay put
    # the chord form (force change by the current tangent) is the same step at the
    # point the factors belong to
    dg_chord = np.zeros(m)
    isv._direction(w, r, trial, closed, dg_chord, dl, fac, True)
    np.testing.assert_allclose(dg_chord[rows], expected[rows], rtol=1e-10, atol=1e-12)
    assert np.all(dg_chord[untracked] == 0.0)
    # the unknowns of K: 3 per stick pair, 2 per slip pair, 1 per frictionless one
    ranks = {STICK: 3, SLIP: 2, OPEN: 0}
    k = sum(1 if s == "frictionless" else ranks[s] for s in states)
    assert fac.offset[closed] == k


def test_split_reproduces_the_tangent():
    rng = np.random.default_rng(3)
    for state in (STICK, SLIP):
        for _ in range(20):
            d = _tangent(rng, state)[None]
            u = np.zeros((1, 3, 3))
            v = np.zeros((3, 3))
            rank = isv._split(d, 0, state, u, v)
            assert rank == (3 if state == STICK else 2)
            np.testing.assert_allclose(u[0] @ v.T, d[0], rtol=0, atol=1e-14)


def test_a_slip_block_that_is_not_rank_one_keeps_three_columns():
    d = np.array([[[-1.0, 0.0, 0.0], [0.2, -0.8, 0.1], [0.3, 0.1, -0.5]]])
    u = np.zeros((1, 3, 3))
    v = np.zeros((3, 3))
    assert isv._split(d, 0, SLIP, u, v) == 3
    np.testing.assert_allclose(u[0] @ v.T, d[0], rtol=0, atol=1e-15)


def test_residual_and_the_pair_forces_share_of_every_row():
    """r = g - g_hat - W lambda on the tracked rows, 0 on an open pair's tangential
    rows; t = W lambda on every row (the outputs of an open pair come from it)."""
    states = [STICK, OPEN, SLIP, OPEN, STICK]
    w, _, st, _ = _problem(states, seed=4)
    n = len(states)
    m = 3 * n
    rng = np.random.default_rng(5)
    g_hat, g, lam = rng.standard_normal((3, m))
    for p in range(n):
        if st[p] == OPEN:
            lam[3 * p : 3 * p + 3] = 0.0  # the law gives an open pair no force
    trial = _trial(np.zeros((n, 3, 3)), st, lam=lam)
    r = np.full(m, np.nan)
    t = np.full(m, np.nan)
    res, r2, closed = isv.residual(w, g_hat, g, trial, r, t)
    idx = trial.closed
    np.testing.assert_allclose(t, w @ lam, rtol=1e-13, atol=1e-14)
    rows = _tracked_rows(st)
    expected = (g - g_hat - w @ lam)[rows]
    np.testing.assert_allclose(r[rows], expected, rtol=1e-13, atol=1e-14)
    assert np.all(r[np.setdiff1d(np.arange(m), rows)] == 0.0)
    assert closed == 3 and list(idx[:closed]) == [0, 2, 4]
    assert res == pytest.approx(np.abs(expected).max())
    assert r2 == pytest.approx((expected**2).sum())
