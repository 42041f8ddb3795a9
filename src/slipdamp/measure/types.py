"""Named measurement types: what a reader produces and an identification consumes.

Every quantity is in SI units once read (the readers convert): time in s,
frequency in Hz, displacement in m, velocity in m/s, acceleration in m/s^2,
force in N.  A :class:`Backbone` is the common currency of measured and
computed nonlinear modes: frequency and damping ratio against the
first-harmonic displacement amplitude at a sensor point (mm), the keys of
``slipdamp nlmodes``' backbone.json where they apply.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

#: the quantities a channel may hold, and their SI units
QUANTITY_UNITS = {
    "displacement": "m",
    "velocity": "m/s",
    "acceleration": "m/s^2",
    "force": "N",
}

#: the power of i omega that turns a displacement amplitude into the quantity's
#: (x, x' = i w x, x'' = -w^2 x): a velocity amplitude over omega is a displacement one
DERIVATIVE_ORDER = {"displacement": 0, "velocity": 1, "acceleration": 2}


@dataclass(frozen=True)
class TimeSeries:
    """One channel sampled in time.

    Attributes
    ----------
    time_s : (n,) array
        Sample times (s), strictly increasing.
    values : (n,) array
        Samples in the SI unit of ``quantity``.
    quantity : str
        ``"displacement"``, ``"velocity"``, ``"acceleration"`` or ``"force"``.
    name : str
        The channel's name in its file.
    source : str
        The file it came from.
    sensor_mm : tuple of 3 floats or None
        Sensor point (mm) when the file names it (None otherwise).
    direction : tuple of 3 floats or None
        Unit measuring direction when the file names it.
    """

    time_s: np.ndarray
    values: np.ndarray
    quantity: str
    name: str = ""
    source: str = ""
    sensor_mm: tuple[float, float, float] | None = None
    direction: tuple[float, float, float] | None = None

    @property
    def unit(self) -> str:
        """The SI unit of ``values``."""
        return QUANTITY_UNITS[self.quantity]


@dataclass(frozen=True)
class FRF:
    """A frequency response function: response quantity per unit force.

    Attributes
    ----------
    frequency_hz : (n,) array
        Frequency lines (Hz), strictly increasing.
    values : (n,) complex array
        Response over force in SI units (m/N, (m/s)/N or (m/s^2)/N).
    quantity : str
        The response quantity (``"displacement"``, ``"velocity"``, ``"acceleration"``).
    name, source, sensor_mm, direction
        As for :class:`TimeSeries`.
    force_n : float or None
        The force amplitude (N) of a stepped-sine level, when the file gives it.
    """

    frequency_hz: np.ndarray
    values: np.ndarray
    quantity: str
    name: str = ""
    source: str = ""
    sensor_mm: tuple[float, float, float] | None = None
    direction: tuple[float, float, float] | None = None
    force_n: float | None = None

    @property
    def unit(self) -> str:
        """The SI unit of ``values``."""
        return f"({QUANTITY_UNITS[self.quantity]})/N"

    def receptance(self) -> np.ndarray:
        """The FRF as displacement over force (m/N): H_x = H_q / (i omega)^k."""
        w = 2 * np.pi * np.asarray(self.frequency_hz, float)
        return np.asarray(self.values, complex) / (1j * w) ** DERIVATIVE_ORDER[self.quantity]


def _list(a) -> list | None:
    return None if a is None else np.asarray(a, float).tolist()


@dataclass(frozen=True)
class Backbone:
    """Frequency and damping ratio of one mode against its amplitude at a sensor.

    Attributes
    ----------
    method : str
        ``"ring-down"``, ``"stepped-sine"``, ``"epmc"``, ``"qsma"``, ...
    amplitude_mm : (n,) array
        First-harmonic displacement amplitude at the sensor (mm).
    frequency_hz : (n,) array
        Frequency of the mode at that amplitude (Hz).
    damping_ratio : (n,) array
        Equivalent viscous damping ratio (-): eta / 2 = D / (4 pi U).
    frequency_sd_hz, damping_ratio_sd : (n,) arrays or None
        Standard deviations where the method estimates them.
    mode : str or None
        The mode's label, when known.
    sensor_mm, direction : tuples or None
        Where and along what the amplitude is measured.
    source : tuple of str
        The files the backbone was identified from.
    notes : tuple of str
        What the identification left out, and why (e.g. an amplitude range
        dominated by noise).
    extra : dict
        Method-specific values (e.g. the band used), written to JSON as they are.
    """

    method: str
    amplitude_mm: np.ndarray
    frequency_hz: np.ndarray
    damping_ratio: np.ndarray
    frequency_sd_hz: np.ndarray | None = None
    damping_ratio_sd: np.ndarray | None = None
    mode: str | None = None
    sensor_mm: tuple[float, float, float] | None = None
    direction: tuple[float, float, float] | None = None
    source: tuple[str, ...] = ()
    notes: tuple[str, ...] = ()
    extra: dict = field(default_factory=dict)

    def to_json(self) -> dict:
        """The backbone.json dictionary (keys of nlmodes' backbone.json where they apply)."""
        out = {
            "mode": self.mode,
            "method": self.method,
            "amplitude_mm": _list(self.amplitude_mm),
            "frequency_hz": _list(self.frequency_hz),
            "damping_ratio": _list(self.damping_ratio),
            "frequency_sd_hz": _list(self.frequency_sd_hz),
            "damping_ratio_sd": _list(self.damping_ratio_sd),
            "sensor_mm": None if self.sensor_mm is None else list(self.sensor_mm),
            "direction": None if self.direction is None else list(self.direction),
            "source": list(self.source),
            "notes": list(self.notes),
        }
        out.update(self.extra)
        return out

    def csv_text(self) -> str:
        """backbone.csv: one row per point, the array columns of backbone.json."""
        cols = {"amplitude_mm": self.amplitude_mm, "frequency_hz": self.frequency_hz,
                "damping_ratio": self.damping_ratio}
        if self.frequency_sd_hz is not None:
            cols["frequency_sd_hz"] = self.frequency_sd_hz
        if self.damping_ratio_sd is not None:
            cols["damping_ratio_sd"] = self.damping_ratio_sd
        rows = [",".join(cols)]
        rows += [",".join(f"{v:.9g}" for v in row) for row in zip(*cols.values(), strict=True)]
        return "\n".join(rows) + "\n"

    @classmethod
    def from_json(cls, d: dict, source: str = "") -> Backbone:
        """A backbone from a backbone.json dictionary, measured or computed.

        The amplitude is ``amplitude_mm`` (the sensor's), else nlmodes'
        ``tip_amplitude_mm`` (the load point along the load direction).  Levels an
        nlmodes backbone marks as not converged are left out.
        """
        amp = d.get("amplitude_mm", d.get("tip_amplitude_mm"))
        if amp is None or "frequency_hz" not in d or "damping_ratio" not in d:
            raise KeyError("amplitude_mm (or tip_amplitude_mm), frequency_hz, damping_ratio")
        keep = np.asarray(d.get("converged", [True] * len(amp)), bool)

        def arr(key):
            v = d.get(key)
            return None if v is None else np.asarray(v, float)[keep]

        known = {"mode", "method", "amplitude_mm", "frequency_hz", "damping_ratio",
                 "frequency_sd_hz", "damping_ratio_sd", "sensor_mm", "direction", "source",
                 "notes"}
        return cls(
            method=str(d.get("method", "")),
            amplitude_mm=np.asarray(amp, float)[keep],
            frequency_hz=np.asarray(d["frequency_hz"], float)[keep],
            damping_ratio=np.asarray(d["damping_ratio"], float)[keep],
            frequency_sd_hz=arr("frequency_sd_hz"),
            damping_ratio_sd=arr("damping_ratio_sd"),
            mode=d.get("mode"),
            sensor_mm=None if d.get("sensor_mm") is None else tuple(d["sensor_mm"]),
            direction=None if d.get("direction") is None else tuple(d["direction"]),
            source=tuple(d.get("source") or ([source] if source else [])),
            notes=tuple(d.get("notes") or ()),
            extra={k: v for k, v in d.items() if k not in known},
        )
