"""Universal File Format 58 in: time responses (function type 1) and FRFs (type 4), by pyuff.

Each dataset 58 of a file is one channel.  Its ordinate type says what it
holds (specific data type 8 displacement, 11 velocity, 12 acceleration, 13
force); for an FRF the ordinate is the response and the denominator (type 13)
the force.  Units, in this order of precedence:

1. the axis unit label of the dataset when it names a unit this module knows
   (:data:`UNIT_FACTORS`: ``m``, ``mm``, ``um``, ``m/s``, ``mm/s``, ``m/s^2``,
   ``mm/s^2``, ``g``, ``N``, ``kN``, and their ratios for FRFs, e.g. ``m/N``);
2. otherwise dataset 164's unit factors (UFF: a value in file units divided by
   the factor is SI) raised to the dataset's length and force exponents;
3. with neither, SI.

Time is in seconds in every UFF unit system.  The response node's coordinates,
when the file holds them (dataset 15 or 2411), give the sensor point; the
direction code (1/2/3 = +X/+Y/+Z, negative for the opposite sense) the
measuring direction.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputError
from .types import FRF, TimeSeries

#: UFF 58 ordinate specific data types (and the quantity each is)
QUANTITY_OF_TYPE = {8: "displacement", 11: "velocity", 12: "acceleration", 13: "force"}
TIME_RESPONSE, FREQUENCY_RESPONSE = 1, 4
#: SI value of one unit named by an axis label (labels compared without spaces, lower case)
UNIT_FACTORS = {
    "m": 1.0, "mm": 1e-3, "um": 1e-6, "µm": 1e-6, "micron": 1e-6,
    "m/s": 1.0, "mm/s": 1e-3, "um/s": 1e-6,
    "m/s^2": 1.0, "m/s2": 1.0, "m/s**2": 1.0, "mm/s^2": 1e-3, "mm/s2": 1e-3,
    "g": 9.80665,
    "n": 1.0, "kn": 1e3,
}


def _label_factor(label: str | None) -> float | None:
    """SI factor of an axis unit label, None if the label names no known unit."""
    if not label:
        return None
    key = label.replace(" ", "").lower()
    if key in UNIT_FACTORS:
        return UNIT_FACTORS[key]
    if "/" in key:  # a ratio such as m/N or (m/s^2)/N: numerator over the last denominator
        num, den = key.rsplit("/", 1)
        num = num.strip("()")
        if num in UNIT_FACTORS and den in UNIT_FACTORS:
            return UNIT_FACTORS[num] / UNIT_FACTORS[den]
    return None


def _exponent_factor(s: dict, axis: str, length: float, force: float) -> float:
    """SI factor of an axis from dataset 164's factors and the axis's unit exponents."""
    return (length ** -float(s.get(f"{axis}_len_unit_exp", 0) or 0)
            * force ** -float(s.get(f"{axis}_force_unit_exp", 0) or 0))


def _factor(s: dict, length: float, force: float, is_frf: bool) -> float:
    """SI factor of a dataset 58's ordinate (of the ratio ordinate / denominator for an FRF)."""
    label = s.get("ordinate_axis_units_lab")
    key = str(label).replace(" ", "").lower()
    num = _label_factor(label)
    if not is_frf:
        return num if num is not None else _exponent_factor(s, "ordinate", length, force)
    if num is not None and key not in UNIT_FACTORS:
        return num  # the label is the ratio itself, e.g. m/N
    den = _label_factor(s.get("orddenom_axis_units_lab"))
    if num is not None and den is not None:
        return num / den
    return (_exponent_factor(s, "ordinate", length, force)
            / _exponent_factor(s, "orddenom", length, force))


def _direction(code) -> tuple[float, float, float] | None:
    try:
        c = int(code)
    except (TypeError, ValueError):
        return None
    if abs(c) not in (1, 2, 3):
        return None
    v = [0.0, 0.0, 0.0]
    v[abs(c) - 1] = float(np.sign(c))
    return tuple(v)


def _node_coordinates(sets: list[dict], length_factor: float) -> dict[int, tuple]:
    """Node number -> coordinates (mm) from datasets 15 and 2411."""
    out: dict[int, tuple] = {}
    for s in sets:
        if s.get("type") in (15, 2411) and "node_nums" in s:
            xyz = np.column_stack([s["x"], s["y"], s["z"]]) / length_factor * 1e3
            for n, p in zip(np.asarray(s["node_nums"]).astype(int), xyz, strict=True):
                out[int(n)] = tuple(float(c) for c in p)
    return out


def read_uff(path: str | Path) -> list[TimeSeries | FRF]:
    """Every time response and FRF of a UFF file, converted to SI.

    Parameters
    ----------
    path : str or Path
        A UFF (.uff, .unv) file.

    Returns
    -------
    list of TimeSeries and FRF
        One per dataset 58 of function type 1 or 4, in file order.

    Raises
    ------
    InputError
        Naming the file: it is not a UFF file, or holds no dataset 58 of type 1 or 4
        (the types it holds are named), or a dataset's ordinate type is unknown.
    """
    import pyuff

    path = Path(path)
    if not path.is_file():
        raise InputError(str(path), "no such file")
    try:
        sets = pyuff.UFF(str(path)).read_sets()
    except Exception as exc:  # pyuff raises bare Exceptions on malformed files
        raise InputError(str(path), f"not a readable UFF file ({exc})") from None
    if isinstance(sets, dict):
        sets = [sets]
    if not sets:
        raise InputError(str(path), "not a UFF file (no dataset found)")
    length, force = 1.0, 1.0
    for s in sets:
        if s.get("type") == 164:
            length, force = float(s.get("length", 1.0)), float(s.get("force", 1.0))
    coords = _node_coordinates(sets, length)
    out: list[TimeSeries | FRF] = []
    other: list[str] = []
    for s in sets:
        if s.get("type") != 58:
            continue
        func = int(s.get("func_type", 0))
        if func not in (TIME_RESPONSE, FREQUENCY_RESPONSE):
            other.append(f"58 of function type {func}")
            continue
        spec = int(s.get("ordinate_spec_data_type", 0))
        quantity = QUANTITY_OF_TYPE.get(spec)
        name = str(s.get("id1", "")).strip() or f"set {len(out) + 1}"
        if quantity is None:
            raise InputError(str(path), f"dataset {name!r}: ordinate type {spec} is not "
                             "displacement (8), velocity (11), acceleration (12) or force (13)")
        factor = _factor(s, length, force, func == FREQUENCY_RESPONSE)
        x = np.asarray(s["x"], float)
        data = np.asarray(s["data"])
        node = s.get("rsp_node")
        sensor = coords.get(int(node)) if node is not None else None
        common = dict(name=name, source=str(path), sensor_mm=sensor,
                      direction=_direction(s.get("rsp_dir")))
        if func == TIME_RESPONSE:
            out.append(TimeSeries(time_s=x, values=data.real.astype(float) * factor,
                                  quantity=quantity, **common))
        else:
            if quantity == "force":
                raise InputError(str(path), f"dataset {name!r}: an FRF of force over force")
            out.append(FRF(frequency_hz=x, values=data.astype(complex) * factor,
                           quantity=quantity, **common))
    if not out:
        held = sorted({str(s.get("type")) for s in sets} | set(other))
        raise InputError(str(path), "holds no UFF 58 time response (function type 1) or "
                         f"FRF (type 4); it holds dataset {', '.join(held)}")
    return out
