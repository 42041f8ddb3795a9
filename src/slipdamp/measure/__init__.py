"""Measurements in: named types, one reader per format, and the identification of
backbones (frequency and damping ratio against amplitude) from free decays and
stepped-sine FRFs, with the signal processing of :mod:`slipdamp.analysis`.

>>> import numpy as np
>>> from slipdamp.measure import TimeSeries, identify_ring_down
>>> t = np.arange(40000) / 2000.0                       # 20 s at 2 kHz
>>> w = 2 * np.pi * 40.0
>>> x = 1e-3 * np.exp(-0.005 * w * t) * np.cos(w * np.sqrt(1 - 0.005**2) * t)
>>> b = identify_ring_down(TimeSeries(t, x, "displacement", name="x"))
>>> bool(np.all(np.abs(b.damping_ratio / 0.005 - 1) < 0.02))
True
"""

from .csv_file import read_csv
from .read import read_measurement, select_channel
from .ring_down import identify_ring_down
from .stepped_sine import identify_stepped_sine, phase_resonance, sdof_fit
from .types import FRF, Backbone, TimeSeries
from .uff_file import read_uff

__all__ = [
    "FRF",
    "Backbone",
    "TimeSeries",
    "identify_ring_down",
    "identify_stepped_sine",
    "phase_resonance",
    "read_csv",
    "read_measurement",
    "read_uff",
    "sdof_fit",
    "select_channel",
]
