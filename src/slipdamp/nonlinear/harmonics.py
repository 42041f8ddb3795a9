"""Real Fourier series of periodic signals: the harmonic set, its time samples
and the alternating frequency-time (AFT) transforms.

A periodic signal of angular frequency omega is written

    x(t) = X_0 + sum_h [ X_h^c cos(h omega t) + X_h^s sin(h omega t) ]

over a harmonic set H of non-negative integers (0 for the static offset, such
as the clapping of a debond).  The coefficients of one signal are a vector of
length ``n_coeff`` = [0 in H] + 2 (number of positive h), ordered harmonic by
harmonic (X_0, X_1^c, X_1^s, X_2^c, ...); a system of n degrees of freedom
stores them as an (n_coeff, n) array.  The time samples are tau_j = 2 pi j / N,
j = 0..N-1 over one period.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

#: time samples per period per highest harmonic when none are given: the
#: hysteretic forces have kinks, so well above Nyquist (2 h_max); the
#: convergence study of docs/nonlinear.md
SAMPLES_PER_HARMONIC = 16
#: and never fewer than this
MIN_SAMPLES = 64


@dataclass(frozen=True)
class Harmonics:
    """A harmonic set and its AFT sampling."""

    orders: tuple[int, ...]  #: the harmonics h, ascending, no repeats
    n_time: int  #: time samples N per period

    @classmethod
    def of(cls, orders, n_time: int | None = None) -> Harmonics:
        """``orders`` an int H (meaning 0..H) or a list; ``n_time`` defaults to
        max(MIN_SAMPLES, SAMPLES_PER_HARMONIC x h_max)."""
        if np.isscalar(orders):
            orders = range(int(orders) + 1)
        h = tuple(sorted({int(o) for o in orders}))
        if not h or h[0] < 0:
            raise ValueError(f"harmonics: {orders!r} must be non-negative integers")
        if h == (0,):
            raise ValueError("harmonics: at least one positive harmonic is needed")
        if n_time is None:
            n_time = max(MIN_SAMPLES, SAMPLES_PER_HARMONIC * h[-1])
        if n_time <= 2 * h[-1]:
            raise ValueError(f"harmonics: {n_time} time samples alias harmonic {h[-1]}")
        return cls(h, int(n_time))

    @property
    def has_zero(self) -> bool:
        return self.orders[0] == 0

    @property
    def positive(self) -> tuple[int, ...]:
        return tuple(h for h in self.orders if h > 0)

    @property
    def n_coeff(self) -> int:
        return int(self.has_zero) + 2 * len(self.positive)

    def index(self, h: int) -> tuple[int, int]:
        """Rows (cos, sin) of harmonic ``h`` > 0 in a coefficient array."""
        k = self.positive.index(h)
        c = int(self.has_zero) + 2 * k
        return c, c + 1

    @cached_property
    def tau(self) -> np.ndarray:
        """Phases tau_j = 2 pi j / N of the samples."""
        return 2.0 * np.pi * np.arange(self.n_time) / self.n_time

    @cached_property
    def synthesis(self) -> np.ndarray:
        """E (N, n_coeff): samples x_j = E X."""
        cols = [np.ones(self.n_time)] if self.has_zero else []
        for h in self.positive:
            cols += [np.cos(h * self.tau), np.sin(h * self.tau)]
        return np.column_stack(cols)

    @cached_property
    def analysis(self) -> np.ndarray:
        """E+ (n_coeff, N): X = E+ x, the discrete Fourier coefficients (exact for
        a signal within the set; the least-squares projection otherwise)."""
        w = np.full(self.n_coeff, 2.0 / self.n_time)
        if self.has_zero:
            w[0] = 1.0 / self.n_time
        return w[:, None] * self.synthesis.T

    def derivative(self, omega: float) -> np.ndarray:
        """Nabla (n_coeff, n_coeff): coefficients of dx/dt from those of x."""
        d = np.zeros((self.n_coeff, self.n_coeff))
        for h in self.positive:
            c, s = self.index(h)
            d[c, s] = h * omega  # d/dt (s sin) = h omega s cos
            d[s, c] = -h * omega  # d/dt (c cos) = -h omega c sin
        return d

    def dynamic_stiffness(self, M, C, K, omega: float) -> np.ndarray:
        """S(omega) ((n_coeff n) square): the coefficients of M x'' + C x' + K x.

        Per harmonic h, on (X_h^c, X_h^s): [[K - h^2 w^2 M, h w C], [-h w C,
        K - h^2 w^2 M]]; the static row is K.  Ordered as the flattened
        (n_coeff, n) coefficient array (harmonic-major).
        """
        n = K.shape[0]
        nc = self.n_coeff
        S = np.zeros((nc * n, nc * n))
        if self.has_zero:
            S[:n, :n] = K
        for h in self.positive:
            c, s = self.index(h)
            diag = K - (h * omega) ** 2 * M
            S[c * n:(c + 1) * n, c * n:(c + 1) * n] = diag
            S[s * n:(s + 1) * n, s * n:(s + 1) * n] = diag
            if C is not None:
                S[c * n:(c + 1) * n, s * n:(s + 1) * n] = h * omega * C
                S[s * n:(s + 1) * n, c * n:(c + 1) * n] = -h * omega * C
        return S

    def dynamic_stiffness_domega(self, M, C, K, omega: float) -> np.ndarray:
        """dS/domega of :meth:`dynamic_stiffness`."""
        n = K.shape[0]
        nc = self.n_coeff
        S = np.zeros((nc * n, nc * n))
        for h in self.positive:
            c, s = self.index(h)
            diag = -2.0 * h * h * omega * M
            S[c * n:(c + 1) * n, c * n:(c + 1) * n] = diag
            S[s * n:(s + 1) * n, s * n:(s + 1) * n] = diag
            if C is not None:
                S[c * n:(c + 1) * n, s * n:(s + 1) * n] = h * C
                S[s * n:(s + 1) * n, c * n:(c + 1) * n] = -h * C
        return S

    def amplitude(self, X: np.ndarray, h: int) -> np.ndarray:
        """|X_h| = sqrt((X_h^c)^2 + (X_h^s)^2) (the static value for h = 0)."""
        if h == 0:
            if not self.has_zero:
                raise ValueError("harmonic 0 is not in the set")
            return np.abs(X[0])
        c, s = self.index(h)
        return np.hypot(X[c], X[s])
