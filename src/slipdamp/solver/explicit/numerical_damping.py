"""Numerical damping of the explicit solver: stiffness-proportional, above the band only.

Damping force (N), added to the Rayleigh damping in solver/kernel.py::

    f_num = beta_num K (v - vbar),      beta_num = 2 zeta / omega_max
    vbar_n+1/2 = vbar_n-1/2 + a (v_n+1/2 - vbar_n-1/2),   a = 1 - exp(-omega_c dt)

vbar is a first-order low-pass of the (half-step) velocity with corner
omega_c = 2 pi f_c, so v - vbar is its high-pass part.  For a mode at omega
(omega dt << 1) the damping ratio is the real part of that high-pass times the
stiffness-proportional one::

    zeta(omega) = zeta (omega / omega_max) omega^2 / (omega^2 + omega_c^2)

zeta at omega_max (omega_c << omega_max), and on the default mesh (omega_max =
5.86e6 rad/s, f_c = 50 kHz, zeta = 0.2) 1.06e-5 at 5 kHz: 1/101 of plain
stiffness-proportional damping with the same zeta at omega_max, 1/30 of plain
damping with ABAQUS/Explicit's 6 %.  The imaginary part adds a stiffness
beta_num K omega^2 omega_c / (omega^2 + omega_c^2), below 1e-5 K in the band.

When: off by default (``solver.numerical_damping_ratio`` = 0).  At the default
normal penalty (0.001 x E / h) a closing lasts ~20 us, 65 steps, and the
undamped scheme does not chatter: full sweeps balance to 0.002 %, their
stick-branch work is within -0.3 % of the FDE, and the damping would only
take 0.2-0.4 mJ of the sweep's dissipation out of the friction
(docs/reduced.md).  It is for stiff, element-scale penalties
(``contact.penalty_scale`` 0.1), where closings last ~2 us; the
measurements below were made there.

Why: without damping the explicit scheme's contact chatters.  The penalty
contact excites the mesh's highest modes; the stick stiffness, proportional
to the contact pressure, then works against the oscillating pressure and
feeds energy into them (negative stick loss), the pairs ring, open, lose
their elastic slip and slip too little: half the frictional work in a 40-Hz
test, eta_1 2-2.6x too small on the full sweeps (docs/reduced.md, "The
explicit reference").  The reduced solver, static above its cut-off, has no
such modes.  Plain stiffness-proportional damping with 6 % at omega_max
removes the chatter in the 40-Hz test but leaves part of it on the full sweep
(FDE 12 % low) and on the 100-mm test beam (8 % low), and it damps the band
(FDE -7 % to -20 % in the reduced model).  20 % above the high-pass corner
removes it in both tests and leaves the band alone.

Cost: a larger stable step reduction, dt_stable x (sqrt(1 + zeta^2) - zeta) =
0.82 for zeta = 0.2, and the product K (v - vbar) beside K u in each step.
"""

from __future__ import annotations

import math

#: default corner of the high-pass, as a multiple of excitation.f_end_hz
CORNER_PER_F_END = 10.0


def numerical_beta(zeta: float, w_max: float) -> float:
    """beta_num = 2 zeta / omega_max (s): zeta of critical at omega_max."""
    return 2.0 * zeta / w_max


def corner_hz(configured: float | None, f_end_hz: float) -> float:
    """The high-pass corner f_c (Hz): as configured, else 10 x f_end (50 kHz by default)."""
    return CORNER_PER_F_END * f_end_hz if configured is None else configured


def lowpass_coefficient(f_c: float, dt: float) -> float:
    """a = 1 - exp(-2 pi f_c dt) of the velocity low-pass; f_c = 0 gives 0: plain beta_num K v."""
    return 1.0 - math.exp(-2.0 * math.pi * f_c * dt)
