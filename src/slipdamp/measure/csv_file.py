"""CSV measurements in: time series and FRFs, with the quantity and unit in each column name.

Time series: a header ``time_s,<channel>,...``; a channel's name ends in its
quantity's SI unit: ``_m`` displacement, ``_m_s`` velocity, ``_m_s2``
acceleration, ``_n`` force (e.g. ``tip_displacement_m``, ``accel_3_m_s2``).

FRFs: a header ``frequency_hz,<re>,<im>`` or ``frequency_hz,<amplitude>,<phase_deg>``.
The response unit per newton ends the value columns' names: ``_m_n``
(receptance), ``_m_s_n`` (mobility), ``_m_s2_n`` (accelerance), e.g.
``re_m_n,im_m_n`` or ``amplitude_m_s2_n,phase_deg``.  An optional column
``force_n`` holds the force amplitude of each stepped-sine level: the rows of
one level share it, and each level becomes one FRF.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from ..errors import InputError
from .types import FRF, TimeSeries

#: column-name endings of time-series channels, longest first
SERIES_SUFFIXES = (("_m_s2", "acceleration"), ("_m_s", "velocity"), ("_m", "displacement"),
                   ("_n", "force"))
#: column-name endings of FRF value columns, longest first
FRF_SUFFIXES = (("_m_s2_n", "acceleration"), ("_m_s_n", "velocity"), ("_m_n", "displacement"))


def _quantity(name: str, suffixes) -> str | None:
    for suffix, quantity in suffixes:
        if name.lower().endswith(suffix):
            return quantity
    return None


def _table(path: Path) -> tuple[list[str], np.ndarray]:
    if not path.is_file():
        raise InputError(str(path), "no such file")
    try:
        with path.open(newline="") as fh:
            rows = [r for r in csv.reader(fh) if r and not r[0].lstrip().startswith("#")]
    except UnicodeDecodeError:
        raise InputError(str(path), "not a text (CSV) file") from None
    if len(rows) < 2:
        raise InputError(str(path), "not a CSV file with a header row and data rows")
    header = [h.strip() for h in rows[0]]
    try:
        data = np.array([[float(v) for v in r] for r in rows[1:]], float)
    except ValueError as exc:
        raise InputError(str(path), f"a data row is not numbers ({exc})") from None
    if data.ndim != 2 or data.shape[1] != len(header):
        raise InputError(str(path), f"rows do not all have the header's {len(header)} columns")
    return header, data


def read_csv(path: str | Path) -> list[TimeSeries | FRF]:
    """The channels of a CSV file (time series) or its FRFs, converted to SI.

    Parameters
    ----------
    path : str or Path
        A CSV file with a header row (module docstring).

    Returns
    -------
    list of TimeSeries or FRF
        One TimeSeries per channel column, or one FRF per force level.

    Raises
    ------
    InputError
        Naming the file: no header of either form, a column without a known
        quantity suffix, rows of unequal length, non-numeric values.
    """
    path = Path(path)
    header, data = _table(path)
    first = header[0].lower()
    if first == "time_s":
        out: list[TimeSeries | FRF] = []
        for j, name in enumerate(header[1:], start=1):
            q = _quantity(name, SERIES_SUFFIXES)
            if q is None:
                raise InputError(str(path), f"column {name!r}: its name must end in _m, _m_s, "
                                 "_m_s2 or _n (displacement, velocity, acceleration, force)")
            out.append(TimeSeries(time_s=data[:, 0], values=data[:, j], quantity=q, name=name,
                                  source=str(path)))
        if not out:
            raise InputError(str(path), "has a time_s column but no channel")
        return out
    if first != "frequency_hz":
        raise InputError(str(path), "the header must start with time_s (time series) or "
                         f"frequency_hz (FRF), not {header[0]!r}")
    names = [h.lower() for h in header]
    level = data[:, names.index("force_n")] if "force_n" in names else None
    cols = [j for j, h in enumerate(names) if j and h != "force_n"]
    if len(cols) != 2:
        raise InputError(str(path), "an FRF needs two value columns (re, im or amplitude, "
                         f"phase_deg) besides frequency_hz and force_n, found {len(cols)}")
    a, b = cols
    if names[b].endswith("phase_deg"):
        q = _quantity(names[a], FRF_SUFFIXES)
        values = data[:, a] * np.exp(1j * np.deg2rad(data[:, b]))
    else:
        q = _quantity(names[a], FRF_SUFFIXES) or _quantity(names[b], FRF_SUFFIXES)
        values = data[:, a] + 1j * data[:, b]
    if q is None:
        raise InputError(str(path), f"column {header[a]!r}: its name must end in _m_n, _m_s_n or "
                         "_m_s2_n (receptance, mobility, accelerance)")
    levels = [None] if level is None else list(dict.fromkeys(level.tolist()))
    out = []
    for f_n in levels:
        rows = slice(None) if f_n is None else level == f_n
        out.append(FRF(frequency_hz=data[rows, 0], values=values[rows], quantity=q,
                       name=header[a] if f_n is None else f"{header[a]} at {f_n:g} N",
                       source=str(path), force_n=f_n))
    return out
