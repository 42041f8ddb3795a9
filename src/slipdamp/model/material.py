"""The beam's elastic materials in SI units: isotropic, or orthotropic plies at angles.

Both kinds give what the model and the solvers ask of a material:

* ``stiffness(angle_deg)``: the 6 x 6 constitutive matrix of a layer (Pa) in
  the beam axes, Voigt order xx, yy, zz, xy, yz, zx with engineering shear
  (:mod:`slipdamp.model.hex8i`); the isotropic one ignores the angle;
* ``normal_modulus``: the Young's modulus through the thickness (Pa), E for
  the isotropic material, E3 for the ply.  The contact penalties scale with
  it (contact/parameters.py): the interface normal is z, and E3 is the same
  for every ply angle (a rotation about z leaves axis 3 alone);
* ``max_wave_speed(angles_deg)``: the largest longitudinal wave speed (m/s)
  of any layer, for the element-based Courant estimate of the explicit step.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ..config.schema import MaterialSection
from .hex8i import elasticity_matrix
from .orthotropic import EngineeringConstants, orthotropic_stiffness, rotate_about_z

GPA = 1e9


@dataclass(frozen=True)
class Material:
    """Isotropic elastic material in SI units."""

    E: float  # Pa
    nu: float
    rho: float  # kg/m^3
    kind: ClassVar[str] = "isotropic"

    @property
    def normal_modulus(self) -> float:
        """Young's modulus through the thickness (Pa): E."""
        return self.E

    def stiffness(self, angle_deg: float = 0.0) -> np.ndarray:
        """Isotropic 6 x 6 elasticity matrix (Pa); the same at every angle."""
        return elasticity_matrix(self.E, self.nu)

    def max_wave_speed(self, angles_deg: Sequence[float] = ()) -> float:
        """Dilatational wave speed c_d = sqrt(E (1 - nu) / (rho (1 + nu)(1 - 2 nu))) (m/s)."""
        E, nu, rho = self.E, self.nu, self.rho
        return float(np.sqrt(E * (1 - nu) / (rho * (1 + nu) * (1 - 2 * nu))))


@dataclass(frozen=True)
class OrthotropicMaterial:
    """Orthotropic ply material (one for every layer; each layer has its own angle), SI units."""

    constants: EngineeringConstants  # Pa and -
    rho: float  # kg/m^3
    kind: ClassVar[str] = "orthotropic"

    @property
    def normal_modulus(self) -> float:
        """Young's modulus through the thickness (Pa): E3, the same at every ply angle."""
        return self.constants.e3

    def stiffness(self, angle_deg: float = 0.0) -> np.ndarray:
        """6 x 6 stiffness (Pa) of a ply with its fibre at ``angle_deg`` from x (about z)."""
        return rotate_about_z(orthotropic_stiffness(self.constants), angle_deg)

    def max_wave_speed(self, angles_deg: Sequence[float] = ()) -> float:
        """sqrt(max P-wave modulus / rho) (m/s), the maximum taken over the normal
        diagonal entries C_11, C_22, C_33 of the material-axes stiffness and of the
        rotated stiffness of every angle in ``angles_deg``.

        rho c^2 = C'_ii is the longitudinal wave along axis i.  For a fibre ply the
        largest is C_11, along the fibre, and it bounds every rotated C'_11(theta)
        (= c^4 C_11 + s^4 C_22 + 2 c^2 s^2 (C_12 + 2 C_66), convex in c^2 when
        C_11 + C_22 > 2 (C_12 + 2 C_66), as for carbon/epoxy); taking the rotated
        diagonals too keeps the estimate conservative for any constants.
        """
        C = orthotropic_stiffness(self.constants)
        p = float(np.max(np.diag(C)[:3]))
        for a in angles_deg:
            p = max(p, float(np.max(np.diag(rotate_about_z(C, a))[:3])))
        return math.sqrt(p / self.rho)


def material_from_config(mat: MaterialSection) -> Material | OrthotropicMaterial:
    """The SI material of a validated ``[material]`` section."""
    if mat.kind == "orthotropic":
        k = EngineeringConstants(
            e1=mat.e1_gpa * GPA,
            e2=mat.e2_gpa * GPA,
            e3=mat.e3_gpa * GPA,
            g12=mat.g12_gpa * GPA,
            g13=mat.g13_gpa * GPA,
            g23=mat.g23_gpa * GPA,
            nu12=mat.nu12,
            nu13=mat.nu13,
            nu23=mat.nu23,
        )
        return OrthotropicMaterial(k, mat.density_kg_m3)
    return Material(mat.youngs_modulus_gpa * 1e9, mat.poisson_ratio, mat.density_kg_m3)
