"""Cases and helpers several test files share: small beams, sweeps, FRF peaks, limits."""

from __future__ import annotations

import re

import numpy as np

from slipdamp.model import build_model
from slipdamp.modes import solve_modes
from slipdamp.record import results

# a 100-mm beam (B1 ~ 490 Hz) on a coarse mesh: cheap, with the same physics
SHORT = ["geometry.length_mm=100", "mesh.nx=20", "mesh.ny=2", "excitation.point_mm=[100,30,6]"]
#: the same beam with a 30-ms sweep 300-3000 Hz: a whole run and its analysis in seconds
SHORT_SWEEP = SHORT + [
    "excitation.duration_s=0.03",
    "excitation.f_start_hz=300",
    "excitation.f_end_hz=3000",
]
#: a 50-mm debond across the whole width of the 100-mm beam (27 contact pairs)
DEBOND = "debond=[{interface=1, x_mm=[30,80], y_mm=[0,30]}]"


def sweep(duration, f0, f1):
    """Overrides of a log sweep from f0 to f1 Hz in ``duration`` s."""
    return [
        f"excitation.duration_s={duration}",
        f"excitation.f_start_hz={f0}",
        f"excitation.f_end_hz={f1}",
    ]


def cli_sets(overrides):
    """``--set`` arguments of a list of overrides."""
    return sum((["--set", s] for s in overrides), [])


def frf_peaks(path, targets, rel_band=0.08):
    """Peak frequencies of |X / F| near each target, exponentially windowed record.

    An exponential window e^{-t/tau} applied to both force and response adds the
    same artificial damping 1/tau to the estimate (it commutes with convolution),
    which removes the leakage of an undamped record without moving the peaks.
    """
    d = results.read(path, ["time", "excitation/force", "response/displacement"])
    t = d["time"]
    w = np.exp(-t / (t[-1] / 3))
    n = 16 * len(t)
    X = np.fft.rfft(d["response/displacement"] * w, n)
    F = np.fft.rfft(d["excitation/force"] * w, n)
    f = np.fft.rfftfreq(n, t[1] - t[0])
    H = np.abs(X / np.where(np.abs(F) > 0, F, np.inf))
    peaks = []
    for ft in targets:
        band = (f > ft * (1 - rel_band)) & (f < ft * (1 + rel_band))
        peaks.append(f[band][np.argmax(H[band])])
    return np.array(peaks)


def limits(cfg):
    """label -> Hz of the stuck, sliding and open limits of the model of ``cfg``."""
    model = build_model(cfg)
    return {lim: solve_modes(model, 6, lim).by_label() for lim in ("stuck", "sliding", "open")}


#: Python's and JavaScript's values that must never reach a reader's page (whole words)
_LEAKED = re.compile(r"(?<![\w-])(None|nan|NaN|inf|-inf|Infinity|undefined|null|n/a)(?![\w-])")


def leaked_values(text: str) -> list[str]:
    """The words of ``text`` that are Python or JavaScript values (None, nan, inf, ...),
    each with the 40 characters around it."""
    return [text[max(m.start() - 40, 0):m.end() + 40] for m in _LEAKED.finditer(text)]
