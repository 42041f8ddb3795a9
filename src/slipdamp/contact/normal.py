"""Normal laws of a contact pair: pressure against overclosure, compiled (SI units).

A pair's normal gap is g = g_N + g_0: its relative normal displacement
g_N = (u_b - u_a) . n plus its initial gap g_0 >= 0 (``[[debond]] gap_mm``,
model/gaps.py; opening positive).  Every law is a pressure p(h) >= 0 of the
overclosure h = -g (m), with its tangent k = dp/dh (Pa/m), the tangent's
slope c = dk/dh (Pa/m^2, for the Mindlin stick stiffness) and the stored
energy per unit area e(h) = integral of p dh from the opening (J/m^2):

* ``LINEAR`` (the default, paper Eqs 9-10): p = eps_N h for h > 0, open for
  h <= 0; eps_N = contact.penalty_scale x E / h_e per pair
  (contact/parameters.py).
* ``EXPONENTIAL``, ABAQUS's exponential pressure-overclosure relationship
  (*SURFACE BEHAVIOR, PRESSURE-OVERCLOSURE=EXPONENTIAL): with the clearance
  c0 at which the pressure vanishes and the pressure p0 at zero clearance,
  x = h / c0 + 1,

      p = p0 / (e - 1) x (exp(x) - 1)     for h > -c0,   0 otherwise,

  so p(-c0) = 0 and p(0) = p0; k = p0 / ((e - 1) c0) ((1 + x) exp(x) - 1),
  which is 0 at h = -c0 (the pressure sets in smoothly) and
  2.58 p0 / c0 at h = 0.  e = p0 c0 / (e - 1) ((x - 1) exp(x) + 1 - x^2 / 2).
* ``ROUGH``, Greenwood and Williamson (Proc. R. Soc. Lond. A 295 (1966)
  300-319) with their exponential distribution of summit heights: summits
  of radius R, eta per unit area, heights z distributed as
  (1 / sigma) exp(-z / sigma), each a Hertz contact carrying
  (4/3) E* R^1/2 w^3/2 at indentation w.  At separation d of the
  counter-face the nominal pressure is their closed form

      p_GW(d) = sqrt(pi) eta E* R^1/2 sigma^3/2 exp(-d / sigma).

  It never vanishes, so the interface could not open.  Here the summits end
  at z_top = SUMMIT_TOP_SIGMAS x sigma (none above): first contact is at
  d = z_top, the overclosure is the approach h = z_top - d, and the same
  integral over the summits below z_top is, with x = h / sigma,

      p = C exp(x) gamma(5/2, x),     C = (4/3) eta exp(-z_top / sigma) E* R^1/2 sigma^3/2,

  gamma the lower incomplete gamma function: p = p_GW(d) P(5/2, x) (P the
  regularised gamma, 0.69 at x = 3, 0.997 at x = 9).  p rises as
  (2 / 5) C x^5/2 from first contact (Hertz-like: a few summits) and as
  p_GW beyond; k = (C / sigma)(exp(x) gamma(5/2, x) + x^3/2), tending to
  p / sigma (the known result of the exponential model: stiffness in
  proportion to load); e = C sigma (exp(x) gamma(5/2, x) - x^5/2 / (5/2)).

The two nonlinear laws continue linearly, p = p_max + k_max (h - h_max),
beyond the overclosure h_max at which their tangent reaches k_max (ABAQUS
does the same with the exponential law's "maximum stiffness" in explicit
analyses, and for the same reason): k_max then bounds the normal stiffness
of every state, and the explicit solver's stable step is computed with it
(solver/explicit/stability.py).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np
from scipy.optimize import brentq

#: NormalLaw.kind codes
LINEAR, EXPONENTIAL, ROUGH = 0, 1, 2
#: names of the kinds in code order (contact.normal_law)
KIND_NAMES = ("linear", "exponential", "rough")

#: the rough law's summits end this many sigma above the plane of the exponential
#: distribution's origin: the fraction exp(-3) = 5 % of the summits that the
#: distribution puts higher is left out, and the highest summits of a Gaussian
#: surface (of which the exponential is GW's model of the upper tail) lie about
#: 3 sigma up.  It scales C by exp(-z_top / sigma): at a given low pressure the
#: stiffness goes as C^0.4, x 0.67 per sigma higher
SUMMIT_TOP_SIGMAS = 3.0
#: below this x = h / sigma the rough law's gamma function is summed as a series
#: (no cancellation), above from erf
_SERIES_BELOW = 2.0
#: terms of that series (x < 2: the last one is below 1e-19 of the sum)
_SERIES_TERMS = 40
#: below this x the exponential law's energy is summed as a series
_EXP_SERIES_BELOW = 0.5
_EXP_SERIES_TERMS = 20


class NormalLaw(NamedTuple):
    """A pressure-overclosure law p(h) (module docstring; SI units)."""

    kind: int  #: LINEAR, EXPONENTIAL or ROUGH
    pressure: float  #: p0 of EXPONENTIAL, C of ROUGH (Pa); unused by LINEAR
    length: float  #: c0 of EXPONENTIAL, sigma of ROUGH (m); unused by LINEAR
    k_max: float  #: the largest tangent dp/dh: linear beyond h_max (Pa/m)
    h_max: float  #: overclosure at which dp/dh = k_max (m)
    p_max: float  #: p(h_max) (Pa)
    e_max: float  #: e(h_max) (J/m^2)


#: the linear penalty law (eps_N per pair)
LINEAR_LAW = NormalLaw(LINEAR, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


@numba.njit(cache=True, error_model="numpy", inline="always")
def _gw(x):
    """(G, S) = (exp(x) gamma(5/2, x), x^5/2 sum_k>=1 x^k / (5/2)_(k+1)) for x >= 0.

    G = x^5/2 sum_k>=0 x^k / ((5/2)(7/2) ... (5/2 + k)); S = G - x^5/2 / (5/2),
    the energy's bracket, without its cancellation at small x.
    """
    if x < _SERIES_BELOW:
        term = 1.0 / 2.5
        first = term
        rest = 0.0
        for k in range(1, _SERIES_TERMS):
            term *= x / (2.5 + k)
            rest += term
        xa = x * x * math.sqrt(x)
        return xa * (first + rest), xa * rest
    s = math.sqrt(x)
    g = math.exp(x) * 0.75 * math.sqrt(math.pi) * math.erf(s) - s * (x + 1.5)
    return g, g - x * x * s / 2.5


@numba.njit(cache=True, error_model="numpy", inline="always")
def _exp_energy(x):
    """(x - 1) exp(x) + 1 - x^2 / 2 = sum_n>=3 (n - 1) x^n / n!, for x >= 0."""
    if x < _EXP_SERIES_BELOW:
        term = x * x / 2.0
        s = 0.0
        for n in range(3, _EXP_SERIES_TERMS):
            term *= x / n
            s += (n - 1) * term
        return s
    return (x - 1.0) * math.exp(x) + 1.0 - 0.5 * x * x


@numba.njit(cache=True, error_model="numpy", inline="always")
def _curve(h, nl):
    """(closed, p, k, c, e) of EXPONENTIAL or ROUGH without the linear continuation."""
    if nl.kind == EXPONENTIAL:
        c0 = nl.length
        x = h / c0 + 1.0
        if x <= 0.0:
            return False, 0.0, 0.0, 0.0, 0.0
        a = nl.pressure / (math.e - 1.0)
        ex = math.exp(x)
        p = a * x * (ex - 1.0)
        k = a / c0 * ((1.0 + x) * ex - 1.0)
        c = a / (c0 * c0) * (2.0 + x) * ex
        return True, p, k, c, a * c0 * _exp_energy(x)
    sigma = nl.length
    if h <= 0.0:
        return False, 0.0, 0.0, 0.0, 0.0
    x = h / sigma
    g, s = _gw(x)
    rx = math.sqrt(x)
    C = nl.pressure
    k = C / sigma * (g + x * rx)
    c = C / (sigma * sigma) * (g + x * rx + 1.5 * rx)
    return True, C * g, k, c, C * sigma * s


@numba.njit(cache=True, error_model="numpy", inline="always")
def normal_response(h, eps_n, nl):
    """(closed, p, k, c) of law ``nl`` at overclosure ``h`` (m), eps_N (Pa/m) for LINEAR.

    p the pressure (Pa), k = dp/dh (Pa/m), c = dk/dh (Pa/m^2); an open pair
    (closed False) has p = k = c = 0.  LINEAR: closed for h > 0, p = eps_N h.
    """
    if nl.kind == LINEAR:
        if h <= 0.0:
            return False, 0.0, 0.0, 0.0
        return True, eps_n * h, eps_n, 0.0
    if h >= nl.h_max:
        return True, nl.p_max + nl.k_max * (h - nl.h_max), nl.k_max, 0.0
    closed, p, k, c, _ = _curve(h, nl)
    return closed, p, k, c


@numba.njit(cache=True, error_model="numpy", inline="always")
def normal_energy(h, eps_n, nl):
    """Energy per unit area e(h) = integral of p dh from the opening (J/m^2)."""
    if nl.kind == LINEAR:
        if h <= 0.0:
            return 0.0
        return 0.5 * eps_n * h * h
    if h >= nl.h_max:
        dh = h - nl.h_max
        return nl.e_max + nl.p_max * dh + 0.5 * nl.k_max * dh * dh
    return _curve(h, nl)[4]


@numba.njit(cache=True, error_model="numpy")
def normal_arrays(g, eps_n, nl):
    """The law at normal gaps ``g`` = g_N + g_0 (n,) (m), eps_N (n,) (Pa/m).

    Returns (closed (bool), p (Pa), k = dp/dh (Pa/m), c = dk/dh (Pa/m^2),
    e (J/m^2)), each (n,), for the vectorised callers (static equilibria,
    the frequency-domain pairs).
    """
    n = g.shape[0]
    closed = np.zeros(n, dtype=np.bool_)
    p = np.zeros(n)
    k = np.zeros(n)
    c = np.zeros(n)
    e = np.zeros(n)
    for i in range(n):
        closed[i], p[i], k[i], c[i] = normal_response(-g[i], eps_n[i], nl)
        e[i] = normal_energy(-g[i], eps_n[i], nl)
    return closed, p, k, c, e


def opening_overclosure(nl: NormalLaw) -> float:
    """The overclosure (m) below which the law is open: -c0 (EXPONENTIAL), else 0."""
    return -nl.length if nl.kind == EXPONENTIAL else 0.0


def _capped(kind: int, pressure: float, length: float, k_max: float) -> NormalLaw:
    """The law with its linear continuation beyond the tangent k_max (Pa/m)."""
    raw = NormalLaw(kind, float(pressure), float(length), math.inf, math.inf, 0.0, 0.0)
    if not k_max > 0:
        raise ValueError(f"the largest normal stiffness must be positive, got {k_max}")
    lo = opening_overclosure(raw)
    hi = lo + length
    while _curve(hi, raw)[2] < k_max:
        hi = lo + 2.0 * (hi - lo)
    h_max = brentq(lambda h: _curve(h, raw)[2] - k_max, lo, hi, xtol=1e-15 * length, rtol=1e-15)
    _, p, _, _, e = _curve(h_max, raw)
    return NormalLaw(kind, float(pressure), float(length), float(k_max), float(h_max),
                     float(p), float(e))


def exponential_law(p0: float, c0: float, k_max: float) -> NormalLaw:
    """ABAQUS's exponential law: pressure p0 (Pa) at zero clearance, zero at clearance
    c0 (m), linear beyond the tangent k_max (Pa/m)."""
    if not (p0 > 0 and c0 > 0):
        raise ValueError(f"p0 and c0 must be positive, got {p0}, {c0}")
    return _capped(EXPONENTIAL, p0, c0, k_max)


def rough_scale(sigma: float, density: float, radius: float, modulus: float) -> float:
    """C = (4/3) eta exp(-SUMMIT_TOP_SIGMAS) E* R^1/2 sigma^3/2 of the rough law (Pa).

    sigma the rms roughness taken as the summits' height scale (m), eta the
    summits per unit area (1/m^2), R their radius (m), E* the contact modulus (Pa).
    """
    return (4.0 / 3.0) * density * math.exp(-SUMMIT_TOP_SIGMAS) * modulus * math.sqrt(
        radius) * sigma**1.5


def rough_law(sigma: float, density: float, radius: float, modulus: float,
              k_max: float) -> NormalLaw:
    """The truncated Greenwood-Williamson law (module docstring), linear beyond k_max."""
    if not (sigma > 0 and density > 0 and radius > 0 and modulus > 0):
        raise ValueError("sigma, density, radius and modulus must be positive")
    return _capped(ROUGH, rough_scale(sigma, density, radius, modulus), sigma, k_max)


def greenwood_williamson_pressure(d: np.ndarray, sigma: float, density: float,
                                  radius: float, modulus: float) -> np.ndarray:
    """GW's closed form sqrt(pi) eta E* R^1/2 sigma^3/2 exp(-d / sigma) (Pa), all summits."""
    return (math.sqrt(math.pi) * density * modulus * math.sqrt(radius) * sigma**1.5
            * np.exp(-np.asarray(d, dtype=float) / sigma))


def tangent_at_pressure(nl: NormalLaw, eps_n: np.ndarray, pressure: np.ndarray) -> np.ndarray:
    """The tangent k = dp/dh (Pa/m) of law ``nl`` where it carries ``pressure`` (Pa).

    Parameters
    ----------
    nl : NormalLaw
        The law.
    eps_n : (n,) array
        The linear law's penalty eps_N of each pair (Pa/m).
    pressure : (n,) array
        Each pair's pressure p >= 0 (Pa).

    Returns
    -------
    (n,) array
        LINEAR: eps_N whatever p (its only tangent once closed).  EXPONENTIAL and
        ROUGH: k(h) at the overclosure h with p(h) = p (p increases strictly with h
        once closed, so h is unique; solved to 1e-15 of the law's length), k_max at
        or beyond p_max, and the opening's tangent 0 at p = 0.
    """
    p = np.asarray(pressure, dtype=float)
    eps_n = np.broadcast_to(np.asarray(eps_n, dtype=float), p.shape)
    if nl.kind == LINEAR:
        return eps_n.copy()
    values, where = np.unique(p, return_inverse=True)
    k = np.zeros(values.size)
    lo = opening_overclosure(nl)
    for i, v in enumerate(values):
        if v >= nl.p_max:
            k[i] = nl.k_max
        elif v > 0:
            h = brentq(lambda h, v=v: _curve(h, nl)[1] - v, lo, nl.h_max,
                       xtol=1e-15 * nl.length, rtol=1e-15)
            k[i] = _curve(h, nl)[2]
    return k[where.reshape(p.shape)]


def max_stiffness(nl: NormalLaw, eps_n: np.ndarray) -> np.ndarray:
    """The largest normal tangent of each pair (Pa/m): eps_N (LINEAR), k_max otherwise."""
    eps_n = np.asarray(eps_n, dtype=float)
    return eps_n.copy() if nl.kind == LINEAR else np.full(eps_n.shape, nl.k_max)
