"""The finite-element model of a debonded layered cantilever, built from a Config."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import scipy.sparse as sp

from ..config.schema import Config
from .assembly import assemble_layered
from .debond import DebondReport, InterfacePairs, debond
from .gaps import pair_gaps
from .material import Material, OrthotropicMaterial, material_from_config
from .mesh import LayeredMesh, structured_mesh

__all__ = ["Material", "Model", "OrthotropicMaterial", "build_model"]


@dataclass(frozen=True)
class Model:
    """Everything a solver needs, as plain arrays (SI units).

    Attributes
    ----------
    mesh : the mesh with duplicated debond nodes
    material : the layers' material (isotropic, or an orthotropic ply: model/material.py)
    K : (n_dofs, n_dofs) CSR stiffness of the unconstrained structure, N/m
    mass : (n_dofs,) lumped mass per dof, kg
    fixed_dofs : dofs held by the clamp at x = 0
    pairs : node-to-node contact pairs of the debonded regions, with their initial gaps
    debonds : requested versus realised area of each [[debond]] entry
    load_node : node nearest to excitation.point_mm
    load_direction : (3,) unit vector of the force
    output_dof : z dof of the load node (point FRF response)
    ply_angles_deg : fibre angle of each layer about z (0 for an isotropic material)
    """

    mesh: LayeredMesh
    material: Material | OrthotropicMaterial
    K: sp.csr_matrix
    mass: np.ndarray
    fixed_dofs: np.ndarray
    pairs: InterfacePairs
    debonds: list[DebondReport]
    load_node: int
    load_direction: np.ndarray
    output_dof: int
    ply_angles_deg: tuple[float, ...] = ()

    @property
    def n_dofs(self) -> int:
        return self.mesh.n_dofs

    @property
    def free_dofs(self) -> np.ndarray:
        keep = np.ones(self.n_dofs, dtype=bool)
        keep[self.fixed_dofs] = False
        return np.flatnonzero(keep)

    def layer_stiffness(self) -> np.ndarray:
        """(n_layers, 6, 6) constitutive matrix of each layer in the beam axes (Pa)."""
        n_layers = int(self.mesh.element_layer.max()) + 1
        angles = self.ply_angles_deg or (0.0,) * n_layers
        return np.stack([self.material.stiffness(a) for a in angles])

    @property
    def total_mass(self) -> float:
        return float(self.mass[0::3].sum())

    def load_vector(self) -> np.ndarray:
        """(n_dofs,) unit-amplitude load vector: F(t) = amplitude * s(t) * load_vector."""
        f = np.zeros(self.n_dofs)
        f[3 * self.load_node : 3 * self.load_node + 3] = self.load_direction
        return f


def build_model(cfg: Config) -> Model:
    """Mesh, debond, assemble and constrain the model of a validated config.

    Parameters
    ----------
    cfg : Config
        A validated configuration (:func:`slipdamp.config.load_config`).

    Returns
    -------
    Model
        The mesh with its debond copies, K (CSR, N/m), the lumped mass (kg),
        the clamped dofs, the contact pairs, the load node and direction.

    Examples
    --------
    >>> from slipdamp.config import case_config
    >>> model = build_model(case_config("transverse-20", ["mesh.nx=30", "mesh.ny=3"]))
    >>> model.n_dofs, model.pairs.n_pairs
    (1548, 20)
    """
    g, m, mat = cfg.geometry, cfg.mesh, cfg.material
    mm = 1e-3
    mesh = structured_mesh(
        g.length_mm * mm,
        g.width_mm * mm,
        [t * mm for t in g.layers_mm],
        m.nx,
        m.ny,
        m.nz_per_layer,
    )
    rects = [(d.interface, tuple(v * mm for v in d.x_mm), tuple(v * mm for v in d.y_mm))
             for d in cfg.debond]
    mesh, pairs, reports = debond(mesh, rects)
    pairs = replace(pairs, gap=pair_gaps(mesh.nodes, pairs, cfg.debond))
    material = material_from_config(mat)
    angles = tuple(float(a) for a in g.layer_angles_deg)
    layer_D = np.stack([material.stiffness(a) for a in angles])
    K, mass = assemble_layered(mesh.nodes, mesh.elements, mesh.element_layer, layer_D, material.rho)

    clamped = np.flatnonzero(np.isclose(mesh.nodes[:, 0], 0.0, atol=1e-12))
    fixed = (3 * clamped[:, None] + np.arange(3)).ravel()

    p = np.asarray(cfg.load_point_mm) * mm
    load_node = int(np.argmin(np.linalg.norm(mesh.nodes - p, axis=1)))
    d = np.asarray(cfg.excitation.direction, dtype=float)
    return Model(
        mesh=mesh,
        material=material,
        K=K,
        mass=mass,
        fixed_dofs=fixed,
        pairs=pairs,
        debonds=reports,
        load_node=load_node,
        load_direction=d / np.linalg.norm(d),
        output_dof=3 * load_node + 2,
        ply_angles_deg=angles,
    )
