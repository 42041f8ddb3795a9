"""The finite-element model: mesh, debond pairs, C3D8I element, assembly."""

from .debond import DebondReport, InterfacePairs
from .mesh import LayeredMesh
from .model import Material, Model, OrthotropicMaterial, build_model

__all__ = [
    "DebondReport",
    "InterfacePairs",
    "LayeredMesh",
    "Material",
    "Model",
    "OrthotropicMaterial",
    "build_model",
]
