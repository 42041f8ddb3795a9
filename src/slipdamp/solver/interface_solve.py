"""The interface solve of the reduced solver: the pair forces at one midpoint.

With the linear structure condensed onto the pair unknowns (solver/reduced.py),
the relative displacements g (m; per pair g_N, g_T1, g_T2 in the pair frame)
at a midpoint solve::

    r(g) = g - g_hat - W lambda(g) = 0,      W = D_Y[pairs, pairs]  (m/N)

with lambda(g) (N) the pair forces of the contact law (contact/law.py) and
g_hat the displacements without them.  Semismooth Newton with the consistent
tangent D = d lambda / d g (pair_tangent; block diagonal, 3 x 3 per pair,
zero for an open pair):

    J d = -r,   J = I - W D.

Each closed pair's block is split as D_p = U_p V_p^T with as few columns as
its state needs (:func:`_split`): 3 in stick, 2 in slip (the normal column
and the one tangential direction across the slip: the return mapping's
tangent (mu p_N / |e|)(I - e e^T / |e|^2) has rank 1), 1 for frictionless
contact.  With D = U V^T the Sherman-Morrison-Woodbury identity gives::

    J^-1 = I + W U K^-1 V^T,   K = I - V^T W U      (k x k, k = sum of the ranks)

so  d = -r + W U z,  K z = -V^T r:  only the capacitance matrix K is
factorised (LAPACK, solver/lapack.py), k unknowns instead of the 3 per
closed pair of J restricted to the closed pairs.  An open pair enters the
residual and the update by its normal row only.  The factors are reused
while the open/stick/slip pattern holds (chord steps, :func:`_direction`);
docs/reduced.md says when a step refactorises.
"""

from __future__ import annotations

import numba
import numpy as np

from ..contact.law import OPEN, SLIP, pair_law, pair_tangent
from . import lapack

#: a chord step (reused factors) that lowers |r|^2 by less than this factor
#: makes the next step refactorise: the stored tangent no longer describes the law
CHORD_CONTRACTION = 0.1

#: a slip pair's tangential tangent T is taken as rank 1 (c t t^T) when
#: |T - c t t^T|^2 <= RANK1_TOL |T|^2; otherwise the pair keeps all 3 columns
RANK1_TOL = 1e-20


@numba.njit(cache=True)
def _evaluate(g, g_e, c_prev, speed, area, eps_n, eps_t_max, law, lam, D, loc, st):
    """Contact law of every pair at local relative displacements ``g``.

    ``g`` holds (g_N, g_T1, g_T2) per pair (pair frames n, t1, t2); lam
    receives the pair forces on the upper twin in the same frames,
    (A p_N, -A tau_1, -A tau_2), and D (n, 3, 3) their derivatives by g
    (closed pairs only).  loc (n, 10): g_N, g_T1, g_T2, p_N, tau_1, tau_2,
    g_e1, g_e2, frictional work per area, capped.
    """
    n = area.shape[0]
    T = np.empty((3, 3))
    for p in range(n):
        gn = g[3 * p]
        gt1 = g[3 * p + 1]
        gt2 = g[3 * p + 2]
        # the pair's history: elastic slip, last committed slip, speed; its penalties
        ge1, ge2, c1, c2, v = g_e[p, 0], g_e[p, 1], c_prev[p, 1], c_prev[p, 2], speed[p]
        en, et = eps_n[p], eps_t_max[p]
        pn, s1, s2, e1, e2, state, cap, w = pair_law(
            gn, gt1, gt2, ge1, ge2, c1, c2, v, en, et, law
        )
        loc[p, 0] = gn
        loc[p, 1] = gt1
        loc[p, 2] = gt2
        loc[p, 3] = pn
        loc[p, 4] = s1
        loc[p, 5] = s2
        loc[p, 6] = e1
        loc[p, 7] = e2
        loc[p, 8] = w
        loc[p, 9] = cap
        st[p] = state
        A = area[p]
        lam[3 * p] = A * pn
        lam[3 * p + 1] = -A * s1
        lam[3 * p + 2] = -A * s2
        if state == OPEN:
            continue
        pair_tangent(gn, gt1, gt2, ge1, ge2, c1, c2, v, en, et, law, T)
        for j in range(3):
            D[p, 0, j] = A * T[0, j]
            D[p, 1, j] = -A * T[1, j]
            D[p, 2, j] = -A * T[2, j]


@numba.njit(cache=True)
def _add_w(W, idx, closed, f, out, scale):
    """out += scale W f on every row, for f non-zero on the closed pairs' rows only.

    W is symmetric, so W f is the sum of the closed pairs' rows of W scaled by
    f: contiguous rows, no gathers.
    """
    m = W.shape[0]
    for k in range(closed):
        q = 3 * idx[k]
        for j in range(3):
            c = scale * f[q + j]
            wrow = W[q + j]
            for i in range(m):
                out[i] += wrow[i] * c


@numba.njit(cache=True, inline="always")
def _clear_open_tangential(st, v):
    """Zero an open pair's tangential rows (they do not enter the law)."""
    for p in range(st.shape[0]):
        if st[p] == OPEN:
            v[3 * p + 1] = 0.0
            v[3 * p + 2] = 0.0


@numba.njit(cache=True)
def _residual(W, g_hat, g, lam, st, idx, r, t):
    """r = g - g_hat - W lambda on the rows that matter: all three of a closed pair,
    the normal one of an open pair (its tangential rows do not enter the law;
    they are set to 0).  t = W lambda on every row (the pair forces' share of
    the displacements).  Returns (max |r|, |r|^2, closed count); ``idx``
    lists the closed pairs.
    """
    n = st.shape[0]
    c = 0
    for p in range(n):
        if st[p] != OPEN:
            idx[c] = p
            c += 1
    for i in range(3 * n):
        t[i] = 0.0
    _add_w(W, idx, c, lam, t, 1.0)
    for i in range(3 * n):
        r[i] = g[i] - g_hat[i] - t[i]
    _clear_open_tangential(st, r)
    res = 0.0
    r2 = 0.0
    for i in range(3 * n):
        v = r[i]
        r2 += v * v
        if abs(v) > res:
            res = abs(v)
    return res, r2, c


@numba.njit(cache=True)
def new_factors(n):
    """Buffers of the stored factorisation for ``n`` pairs (carried from call to call).

    (K, lu_i, lu_c, pat, U, V, rank, off, z, Wc, WUt, row_at, row_v): K (9 n^2) the LU of
    the capacitance matrix, k x k column-major in its first k^2 entries;
    lu_i, lu_c LAPACK's pivots and scratch; pat (n + 1) the open/stick/slip
    states the factors belong to and a valid flag; U (n, 3, 3) and rank (n)
    each pair's split D_p = U_p V_p^T, V (3, 3) scratch for one V_p; off
    (n + 1) the first unknown of the a-th closed pair in K (off[closed] = k);
    row_at (3 n) and row_v (3 n, 3) for unknown i of K the first row 3a of
    its pair in the closed block and its column of V_p; WUt (9 n^2) (W_CC U)^T,
    k x 3 closed, which the chord steps read; z (3 n) and Wc (9 n^2) scratch.
    """
    m = 3 * n
    return (
        np.zeros(m * m),
        np.zeros(m + 4, dtype=np.int32),
        np.zeros(1, dtype=np.int8),
        np.zeros(n + 1, dtype=np.int8),
        np.zeros((n, 3, 3)),
        np.zeros((3, 3)),
        np.zeros(n, dtype=np.int64),
        np.zeros(n + 1, dtype=np.int64),
        np.zeros(m),
        np.zeros(m * m),
        np.zeros(m * m),
        np.zeros(m, dtype=np.int64),
        np.zeros((m, 3)),
    )


@numba.njit(cache=True)
def invalidate(fac):
    """Make the next Newton step refactorise."""
    fac[3][fac[3].shape[0] - 1] = 0


@numba.njit(cache=True)
def _same_pattern(st, pat):
    """True if the stored factors belong to this open/stick/slip pattern."""
    n = st.shape[0]
    if pat[n] == 0:
        return False
    for p in range(n):
        if st[p] != pat[p]:
            return False
    return True


@numba.njit(cache=True)
def _split(D, p, state, U, V):
    """D_p = U_p V^T with the fewest columns (U into U[p], V (3, 3)); returns their number.

    A slip pair's tangent is  D_p = a e_N^T + [0; T] [0, I]  with a its
    normal column and T (2 x 2) the tangential block, symmetric and of rank 1
    (c t t^T): U = [a, (0, c t)], V = [e_N, (0, t)].  T = 0 (frictionless)
    leaves U = [a], V = [e_N].  Anything else (stick, or a slip block that is
    not of rank 1 within RANK1_TOL) keeps U = D_p, V = I.
    """
    for i in range(3):
        for j in range(3):
            U[p, i, j] = 0.0
            V[i, j] = 0.0
    if state == SLIP and D[p, 0, 1] == 0.0 and D[p, 0, 2] == 0.0:
        t00, t01, t10, t11 = D[p, 1, 1], D[p, 1, 2], D[p, 2, 1], D[p, 2, 2]
        n0 = t00 * t00 + t10 * t10
        n1 = t01 * t01 + t11 * t11
        for i in range(3):
            U[p, i, 0] = D[p, i, 0]
        V[0, 0] = 1.0
        if n0 + n1 == 0.0:
            return 1
        t1, t2 = (t00, t10) if n0 >= n1 else (t01, t11)
        s = 1.0 / np.sqrt(t1 * t1 + t2 * t2)
        t1 *= s
        t2 *= s
        c = t1 * (t00 * t1 + t01 * t2) + t2 * (t10 * t1 + t11 * t2)
        e = ((t00 - c * t1 * t1) ** 2 + (t01 - c * t1 * t2) ** 2 + (t10 - c * t2 * t1) ** 2
             + (t11 - c * t2 * t2) ** 2)
        if e <= RANK1_TOL * (n0 + n1):
            U[p, 1, 1] = c * t1
            U[p, 2, 1] = c * t2
            V[1, 1] = t1
            V[2, 1] = t2
            return 2
    for i in range(3):
        V[i, i] = 1.0
        for j in range(3):
            U[p, i, j] = D[p, i, j]
    return 3


@numba.njit(cache=True)
def _refactor(W, D, st, idx, closed, fac):
    """Split the closed pairs' tangents, build K = I - V^T W U and LU-factorise it.

    Built as dense products on compact copies: Wc = W_CC (3c x 3c, symmetric),
    WUt = (W_CC U)^T (k x 3c, a row per column of U), then K column by column
    (rows of the buffer, which LAPACK reads column-major).
    """
    pat, U, V, rank, off, row_at, row_v = fac[3], fac[4], fac[5], fac[6], fac[7], fac[11], fac[12]
    n = st.shape[0]
    m = 3 * n
    nc = 3 * closed
    k = 0
    for a in range(closed):
        p = idx[a]
        rank[p] = _split(D, p, st[p], U, V)
        off[a] = k
        for i in range(rank[p]):
            row_at[k + i] = 3 * a
            row_v[k + i, 0] = V[0, i]
            row_v[k + i, 1] = V[1, i]
            row_v[k + i, 2] = V[2, i]
        k += rank[p]
    off[closed] = k
    for p in range(n):
        pat[p] = st[p]
    pat[n] = 1
    if k == 0:
        return
    Wc = fac[9][: nc * nc].reshape((nc, nc))
    for a in range(closed):
        for s in range(3):
            wrow = W[3 * idx[a] + s]
            crow = Wc[3 * a + s]
            for b in range(closed):
                q = 3 * idx[b]
                crow[3 * b] = wrow[q]
                crow[3 * b + 1] = wrow[q + 1]
                crow[3 * b + 2] = wrow[q + 2]
    WUt = fac[10][: k * nc].reshape((k, nc))
    for b in range(closed):
        pb = idx[b]
        for j in range(rank[pb]):
            u0, u1, u2 = U[pb, 0, j], U[pb, 1, j], U[pb, 2, j]
            w0, w1, w2 = Wc[3 * b], Wc[3 * b + 1], Wc[3 * b + 2]
            out = WUt[off[b] + j]
            for i in range(nc):
                out[i] = u0 * w0[i] + u1 * w1[i] + u2 * w2[i]
    # buffer row c = column c of K: K[r, c] = delta - v_r . WUt[c, 3a_r:3a_r + 3]
    K = fac[0][: k * k].reshape((k, k))
    for c in range(k):
        src = WUt[c]
        col = K[c]
        for i in range(k):
            q = row_at[i]
            col[i] = -(row_v[i, 0] * src[q] + row_v[i, 1] * src[q + 1] + row_v[i, 2] * src[q + 2])
        col[c] += 1.0
    lapack.factor(K, k, fac[1], fac[1][m:])


@numba.njit(cache=True)
def _direction(W, r, D, st, idx, closed, dg, dl, fac, chord):
    """Newton direction with the stored factors: d = -r + W dl,  K z = -V^T r.

    The closed rows come from the stored factors, d_C = (J0^-1 (-r))_C =
    -r_C + W_CC U z; the force change is taken with the current tangent,
    dl = D_C d_C (the chord step of a Newton iteration on the pair forces;
    with fresh factors, ``chord`` False, it is U z: V^T d_C = z, and D = U V^T).
    The other rows follow, d = -r + W dl.  The pattern must be the one the
    factors were computed for (same closed pairs, in the same order).
    """
    lu_i, lu_c, U, rank, off, z = fac[1], fac[2], fac[4], fac[6], fac[7], fac[8]
    m = r.shape[0]
    for i in range(m):
        dg[i] = -r[i]
    if closed == 0:
        return
    k = off[closed]
    row_at, row_v = fac[11], fac[12]
    for i in range(k):
        q = 3 * idx[row_at[i] // 3]
        z[i] = -(row_v[i, 0] * r[q] + row_v[i, 1] * r[q + 1] + row_v[i, 2] * r[q + 2])
    if k > 0:
        lapack.solve(fac[0][: k * k].reshape((k, k)), k, lu_i, z, lu_i[m:], lu_c)
    for a in range(closed):
        p = idx[a]
        o = off[a]
        for s in range(3):
            v = 0.0
            for j in range(rank[p]):
                v += U[p, s, j] * z[o + j]
            dl[3 * p + s] = v
    if not chord:
        _add_w(W, idx, closed, dl, dg, 1.0)
        _clear_open_tangential(st, dg)
        return
    # the closed rows d_C = -r_C + W_CC U z = -r_C + WUt^T z (WUt from the
    # factorisation), and their force change by the current tangent, dl = D d_C
    nc = 3 * closed
    dc = fac[9]
    WUt = fac[10][: k * nc].reshape((k, nc))
    for a in range(closed):
        for i in range(3):
            dc[3 * a + i] = -r[3 * idx[a] + i]
    for c in range(k):
        zc = z[c]
        wrow = WUt[c]
        for i in range(nc):
            dc[i] += wrow[i] * zc
    for a in range(closed):
        p = idx[a]
        for i in range(3):
            dl[3 * p + i] = (D[p, i, 0] * dc[3 * a] + D[p, i, 1] * dc[3 * a + 1]
                             + D[p, i, 2] * dc[3 * a + 2])
    _add_w(W, idx, closed, dl, dg, 1.0)
    _clear_open_tangential(st, dg)


@numba.njit(cache=True)
def newton(W, g_hat, g, lam, g_e, c_prev, speed, area, eps_n, eps_t_max, law,
           tol, max_iter, D, loc, st, idx, stats, work, fac):
    """Solve g = g_hat + W lambda(g) from the initial guess in ``g``.

    Returns the number of pairs closed at the solution; ``idx`` lists them.

    Semismooth Newton whose factorisation is reused while the open/stick/slip
    pattern of the pairs is the one it was computed for:

    * chord step (stored factors): taken whole if it lowers |r|^2; if it
      lowers it by less than CHORD_CONTRACTION the next step refactorises;
      if it does not lower it at all, it is undone and a fresh Newton step
      is taken from the same point;
    * fresh Newton step (factors of the current tangent): a backtracking line
      search on |r|^2 (the law has kinks at opening and at the stick/slip
      limit, where a full step can cycle): the step is halved until |r|^2
      decreases (up to 12 times).

    ``work`` (5, 3 n) is scratch, and leaves work[4] = W lambda at the solution
    (every row, open pairs' tangential ones included); ``fac`` (:func:`new_factors`) carries the
    factors from call to call.  stats: [iterations, factorisations,
    unconverged steps, largest unconverged residual (m)].
    """
    n = area.shape[0]
    m = 3 * n
    r = work[0]
    dg = work[1]
    g0 = work[2]
    dl = work[3]
    t = work[4]
    pat = fac[3]
    _evaluate(g, g_e, c_prev, speed, area, eps_n, eps_t_max, law, lam, D, loc, st)
    res, r2, closed = _residual(W, g_hat, g, lam, st, idx, r, t)
    for it in range(max_iter):
        if res < tol:
            stats[0] += it
            return closed
        for i in range(m):
            g0[i] = g[i]
        if _same_pattern(st, pat):
            _direction(W, r, D, st, idx, closed, dg, dl, fac, True)
            for i in range(m):
                g[i] = g0[i] + dg[i]
            _evaluate(g, g_e, c_prev, speed, area, eps_n, eps_t_max, law, lam, D, loc, st)
            res, r2_new, closed = _residual(W, g_hat, g, lam, st, idx, r, t)
            if r2_new < r2:
                if r2_new > CHORD_CONTRACTION * r2:
                    pat[n] = 0
                r2 = r2_new
                continue
            for i in range(m):
                g[i] = g0[i]
            _evaluate(g, g_e, c_prev, speed, area, eps_n, eps_t_max, law, lam, D, loc, st)
            res, r2, closed = _residual(W, g_hat, g, lam, st, idx, r, t)
        _refactor(W, D, st, idx, closed, fac)
        if closed > 0:
            stats[1] += 1
        _direction(W, r, D, st, idx, closed, dg, dl, fac, False)
        alpha = 1.0
        for ls in range(13):
            for i in range(m):
                g[i] = g0[i] + alpha * dg[i]
            _evaluate(g, g_e, c_prev, speed, area, eps_n, eps_t_max, law, lam, D, loc, st)
            res, r2_new, closed = _residual(W, g_hat, g, lam, st, idx, r, t)
            if r2_new < (1.0 - 1e-4 * alpha) * r2 or ls == 12:
                break
            alpha *= 0.5
        r2 = r2_new
    stats[0] += max_iter
    if not res < tol:  # NaN counts as unconverged
        stats[2] += 1
        if res > stats[3]:
            stats[3] = res
    return closed
