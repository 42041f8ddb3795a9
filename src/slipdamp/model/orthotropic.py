"""Orthotropic ply elasticity: the stiffness from engineering constants, rotated about z.

Voigt order and strain convention are the element's (:mod:`slipdamp.model.hex8i`)::

    sigma = (s_11, s_22, s_33, s_12, s_23, s_31)            [Pa]
    eps   = (e_11, e_22, e_33, g_12, g_23, g_31),  g_ij = 2 e_ij (engineering shear)

Material axes: 1 the fibre, 2 across the fibre in the ply plane, 3 through
the thickness (= z).  Poisson ratios follow ABAQUS and CalculiX: nu_ij =
-e_j / e_i under a uniaxial stress s_i, so nu_ji = nu_ij E_j / E_i.  The
compliance eps = S sigma is::

    S = [[ 1/E1,      -nu12/E1,  -nu13/E1,  0,      0,      0     ],
         [-nu12/E1,    1/E2,     -nu23/E2,  0,      0,      0     ],
         [-nu13/E1,   -nu23/E2,   1/E3,     0,      0,      0     ],
         [ 0, 0, 0,                         1/G12,  0,      0     ],
         [ 0, 0, 0,                         0,      1/G23,  0     ],
         [ 0, 0, 0,                         0,      0,      1/G13 ]]

and the stiffness is C = S^-1 (Pa).  Note the shear order 12, 23, 31: G23 is
the 5th diagonal entry and G13 the 6th.

Rotation about z.  A ply at angle theta has its fibre along a1 = (c, s, 0),
c = cos theta, s = sin theta (theta from x towards y, counter-clockwise seen
from +z), a2 = (-s, c, 0), a3 = z.  With R = [a1 a2 a3] the stress tensor in
the beam axes is sigma' = R sigma R^T, which in Voigt form is sigma' = T sigma::

    T = [[ c^2,  s^2, 0, -2cs,      0,  0],
         [ s^2,  c^2, 0,  2cs,      0,  0],
         [ 0,    0,   1,  0,        0,  0],
         [ cs,  -cs,  0,  c^2-s^2,  0,  0],
         [ 0,    0,   0,  0,        c,  s],
         [ 0,    0,   0,  0,       -s,  c]]

(rows: s'_xx = c^2 s11 + s^2 s22 - 2cs s12, ..., s'_yz = c s23 + s s31,
s'_zx = -s s23 + c s31).  Work is the plain dot product of the Voigt vectors
(engineering shear), sigma'.eps' = sigma.eps for every pair, so the
engineering strains transform with T^-T and

    sigma' = T C eps = T C T^T eps'   =>   C' = T C T^T.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np


class EngineeringConstants(NamedTuple):
    """The nine elastic constants of an orthotropic ply in its material axes (Pa, -)."""

    e1: float
    e2: float
    e3: float
    g12: float
    g13: float
    g23: float
    nu12: float
    nu13: float
    nu23: float


def orthotropic_compliance(k: EngineeringConstants) -> np.ndarray:
    """6 x 6 compliance S (1/Pa) in material axes (module docstring: order and convention)."""
    S = np.zeros((6, 6))
    S[0, 0], S[1, 1], S[2, 2] = 1.0 / k.e1, 1.0 / k.e2, 1.0 / k.e3
    S[0, 1] = S[1, 0] = -k.nu12 / k.e1
    S[0, 2] = S[2, 0] = -k.nu13 / k.e1
    S[1, 2] = S[2, 1] = -k.nu23 / k.e2
    S[3, 3], S[4, 4], S[5, 5] = 1.0 / k.g12, 1.0 / k.g23, 1.0 / k.g13
    return S


def orthotropic_stiffness(k: EngineeringConstants) -> np.ndarray:
    """6 x 6 stiffness C = S^-1 (Pa) in material axes, symmetrised.

    Raises ValueError if S is not positive definite (the config refuses such
    constants first, naming the key: config/schema.py, MaterialSection).
    """
    S = orthotropic_compliance(k)
    if np.linalg.eigvalsh(S).min() <= 0.0:
        raise ValueError("orthotropic compliance is not positive definite")
    C = np.linalg.inv(S)
    return 0.5 * (C + C.T)


def cos_sin_deg(angle_deg: float) -> tuple[float, float]:
    """(cos, sin) of an angle in degrees, exact (0, +-1) at multiples of 90 degrees.

    math.cos(math.radians(90)) is 6.1e-17, which would couple the normal and
    shear stresses of a 90-degree ply at 1e-16 of its stiffness; the exact
    values keep a cross-ply's matrices as sparse as the unrotated one's.
    """
    if angle_deg % 90.0 == 0.0:
        quarter = int(angle_deg // 90.0) % 4
        return ((1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0))[quarter]
    t = math.radians(angle_deg)
    return math.cos(t), math.sin(t)


def stress_rotation_z(angle_deg: float) -> np.ndarray:
    """Voigt stress transformation T(theta) (6 x 6) of a rotation by theta about z."""
    c, s = cos_sin_deg(angle_deg)
    return np.array(
        [
            [c * c, s * s, 0.0, -2.0 * c * s, 0.0, 0.0],
            [s * s, c * c, 0.0, 2.0 * c * s, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
            [c * s, -c * s, 0.0, c * c - s * s, 0.0, 0.0],
            [0.0, 0.0, 0.0, 0.0, c, s],
            [0.0, 0.0, 0.0, 0.0, -s, c],
        ]
    )


def rotate_about_z(C: np.ndarray, angle_deg: float) -> np.ndarray:
    """C' = T C T^T: the stiffness of a ply whose fibre lies at ``angle_deg`` from x (Pa).

    An angle of exactly 0 returns C itself (a copy), so an unrotated ply has
    the material stiffness bit for bit.
    """
    if angle_deg == 0.0:
        return np.array(C, dtype=float)
    T = stress_rotation_z(angle_deg)
    Cr = T @ C @ T.T
    return 0.5 * (Cr + Cr.T)
