"""Nonlinear modes and steady states in the frequency domain.

A :class:`System` (M, K, optional C, static load) carries nonlinear elements
(:class:`Jenkins`, :class:`UnilateralSpring`, :class:`ContactPairs`) that act on
local displacements Q x.  On it:

* :func:`epmc`: nonlinear modes by the extended periodic motion concept;
* :func:`qsma`: quasi-static modal analysis with Masing's rules;
* :func:`hbm_frf`: forced response by harmonic balance, arc-length
  continuation and Hill stability.

Forces of the elements come from the alternating frequency-time method with
the exact hysteresis (aft.py).
"""

from .elements import ContactPairs, Jenkins, UnilateralSpring
from .epmc import Backbone, epmc
from .harmonics import Harmonics
from .hbm import Branch, hbm_frf
from .qsma import qsma
from .system import System

__all__ = [
    "Backbone", "Branch", "ContactPairs", "Harmonics", "Jenkins", "System",
    "UnilateralSpring", "epmc", "hbm_frf", "qsma",
]
