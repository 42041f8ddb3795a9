"""One entry point for measurement files: the reader is chosen by what the file is.

* ``.uff``, ``.unv``, ``.uf``: Universal File Format 58 (uff_file.py);
* ``.csv``, ``.txt``: CSV with a header row (csv_file.py);
* a slipdamp run directory, or its ``results.h5``: the load point's
  displacement and velocity (m, m/s, along the response direction) and the
  force, as ``slipdamp export uff`` writes them, so that a simulated test reads
  like a measured one.

:func:`select_channel` picks one channel by 1-based number or by name.
"""

from __future__ import annotations

import difflib
from pathlib import Path

from ..errors import InputError
from .csv_file import read_csv
from .types import FRF, TimeSeries
from .uff_file import read_uff

UFF_SUFFIXES = (".uff", ".unv", ".uf")
CSV_SUFFIXES = (".csv", ".txt")


def _read_run(path: Path) -> list[TimeSeries]:
    from ..record import results

    run_dir = path.parent if path.is_file() else path
    try:
        rec = results.load(run_dir, min_samples=2)
    except (OSError, KeyError) as exc:
        raise InputError(str(path), f"not a readable slipdamp record ({exc})") from None
    e = rec.cfg.excitation
    sensor = tuple(float(v) for v in e.point_mm)
    direction = (0.0, 0.0, 1.0)  # the record's response is the z displacement
    common = dict(source=str(path), sensor_mm=sensor, direction=direction)
    return [
        TimeSeries(rec.time, rec.displacement, "displacement", "load-point displacement",
                   **common),
        TimeSeries(rec.time, rec.velocity, "velocity", "load-point velocity", **common),
        TimeSeries(rec.time, rec.force, "force", "excitation force", **common),
    ]


def read_measurement(path: str | Path) -> list[TimeSeries | FRF]:
    """Every channel (TimeSeries) or FRF of a measurement file, in SI units.

    Raises
    ------
    InputError
        Naming the file: missing, of an unknown kind, or unreadable by its reader.
    """
    path = Path(path)
    if path.is_dir() or path.name == "results.h5":
        return _read_run(path)
    if not path.is_file():
        raise InputError(str(path), "no such file")
    suffix = path.suffix.lower()
    if suffix in UFF_SUFFIXES:
        return read_uff(path)
    if suffix in CSV_SUFFIXES:
        return read_csv(path)
    head = path.read_bytes()[:200]
    if head.lstrip().startswith(b"-1"):
        return read_uff(path)
    raise InputError(str(path), "not a UFF (.uff, .unv) or CSV (.csv) file, nor a slipdamp run")


def select_channel(items: list, channel: str | int | None, kind: type,
                   where: str = "channel"):
    """The channel ``channel`` (1-based number among the items of ``kind``, or a name,
    case-insensitive) of ``items``; None picks the first one that is not a force.

    Raises InputError naming ``where`` when there is no such channel, listing those there are.
    """
    pool = [c for c in items if isinstance(c, kind)]
    if not pool:
        what = "time series" if kind is TimeSeries else "FRF"
        raise InputError(where, f"the file holds no {what}")
    names = [c.name for c in pool]
    if channel is None:
        for c in pool:
            if c.quantity != "force":
                return c
        raise InputError(where, "the file holds only force channels")
    text = str(channel).strip()
    if text.isdigit():
        i = int(text)
        if not 1 <= i <= len(pool):
            raise InputError(where, f"{i} is not among channels 1..{len(pool)} "
                             f"({', '.join(names)})")
        return pool[i - 1]
    for c in pool:
        if c.name.lower() == text.lower():
            return c
    close = difflib.get_close_matches(text, names, n=1)
    hint = f"; did you mean {close[0]!r}?" if close else ""
    raise InputError(where, f"no channel {text!r}{hint} (the file has: {', '.join(names)})")
