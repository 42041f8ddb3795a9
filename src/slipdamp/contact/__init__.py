"""Penalty contact with Coulomb friction on node-to-node pairs: the law, its states,
its parameters."""

from .law import FrictionLaw, Interface, PairHistory, PairValues, contact_step, tangent_basis
from .parameters import ContactParameters, contact_parameters
from .states import OPEN, SLIP, STATE_NAMES, STICK

__all__ = [
    "OPEN",
    "SLIP",
    "STATE_NAMES",
    "STICK",
    "ContactParameters",
    "FrictionLaw",
    "Interface",
    "PairHistory",
    "PairValues",
    "contact_parameters",
    "contact_step",
    "tangent_basis",
]
