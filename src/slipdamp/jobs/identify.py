"""``slipdamp identify``: backbones from measurements, and ``slipdamp compare``: backbones
side by side.

identify writes, once every input has been read and checked:

* ``DIR/backbone.json``: the SensorBackbone (measure/types.py; the keys of nlmodes'
  backbone.json where they apply: mode, method, amplitude_mm, frequency_hz,
  damping_ratio, per point frequency_sd_hz and damping_ratio_sd, sensor_mm,
  direction, source, notes, and the method's own values);
* ``DIR/backbone.csv``: the same points as columns;
* ``DIR/backbone.png``: frequency and damping ratio against amplitude.

compare writes ``DIR/compare.json`` (each backbone against the first, at common
amplitudes) and ``DIR/compare.png`` (all of them overlaid).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..figures.measured import plot_backbones
from ..io import write_json, write_text
from ..measure import (
    FRF,
    SensorBackbone,
    TimeSeries,
    identify_ring_down,
    identify_stepped_sine,
    read_measurement,
    select_channel,
)

#: points of the common-amplitude grid of compare (log-spaced over the overlap)
COMPARE_POINTS = 20


def ring_down_backbone(path: str | Path, channel: str | None = None,
                       band_hz: tuple[float, float] | None = None, mode: str | None = None,
                       sensor_mm=None, direction=None) -> SensorBackbone:
    """The ring-down backbone of one channel of a measurement file (InputError on bad input)."""
    items = read_measurement(path)
    series = select_channel(items, channel, TimeSeries, where="--channel")
    return identify_ring_down(series, band_hz=band_hz, mode=mode, sensor_mm=sensor_mm,
                              direction=direction)


def stepped_sine_backbone(paths: list[str | Path], force_n: list[float] | None,
                          mode: str | None = None, sensor_mm=None,
                          direction=None) -> SensorBackbone:
    """The stepped-sine backbone of FRFs at several force levels: one file per level
    (``force_n`` one per file) or one file whose FRFs carry their levels."""
    frfs: list[FRF] = []
    for p in paths:
        items = read_measurement(p)
        got = [c for c in items if isinstance(c, FRF)]
        if not got:
            raise InputError(str(p), "holds no FRF")
        if force_n is not None and len(paths) > 1 and len(got) > 1:
            raise InputError(str(p), f"holds {len(got)} FRFs: with one file per level, "
                             "each file holds one")
        frfs += got
    if force_n is not None:
        if not all(np.isfinite(F) and F > 0 for F in force_n):
            raise InputError("--force-n", f"force levels must be positive, got {force_n}")
        if len(force_n) != len(frfs):
            raise InputError("--force-n", f"{len(force_n)} levels for {len(frfs)} FRFs")
        frfs = [FRF(f.frequency_hz, f.values, f.quantity, f.name, f.source, f.sensor_mm,
                    f.direction, float(F)) for f, F in zip(frfs, force_n, strict=True)]
    missing = [f.name or f.source for f in frfs if f.force_n is None]
    if missing:
        raise InputError("--force-n", f"no force level for {missing[0]} (give --force-n, or "
                         "a force_n column)")
    return identify_stepped_sine(frfs, mode=mode, sensor_mm=sensor_mm, direction=direction)


def write_backbone(b: SensorBackbone, out_dir: Path, title: str = "") -> list[Path]:
    """Write backbone.json, backbone.csv and backbone.png; return the paths written."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = [write_json(out_dir / "backbone.json", b.to_json()),
               write_text(out_dir / "backbone.csv", b.csv_text())]
    label = f"{b.mode} " if b.mode else ""
    written += plot_backbones([(f"{label}{b.method}", b)], out_dir / "backbone.png",
                              title=title or f"{label}backbone by {b.method}")
    return written


def format_backbone(b: SensorBackbone) -> str:
    """The backbone as a table for the command line."""
    head = f"{'amplitude [mm]':>15} {'f [Hz]':>11} {'sd [Hz]':>9} {'zeta [%]':>9} {'sd [%]':>8}"
    lines = [head, "-" * len(head)]
    f_sd = b.frequency_sd_hz if b.frequency_sd_hz is not None else np.full(b.frequency_hz.size,
                                                                          np.nan)
    z_sd = b.damping_ratio_sd if b.damping_ratio_sd is not None else np.full(f_sd.size, np.nan)
    step = max(1, b.amplitude_mm.size // 20)
    def sd(x: float, width: int) -> str:  # "-" where the method gives no spread
        return f"{x:>{width}.2g}" if np.isfinite(x) else f"{'-':>{width}}"

    for i in range(0, b.amplitude_mm.size, step):
        lines.append(f"{b.amplitude_mm[i]:>15.4g} {b.frequency_hz[i]:>11.5g} {sd(f_sd[i], 9)} "
                     f"{100 * b.damping_ratio[i]:>9.4g} {sd(100 * z_sd[i], 8)}")
    if step > 1:
        lines.append(f"(every {step}th of {b.amplitude_mm.size} points; all in backbone.csv)")
    lines += [f"note: {n}" for n in b.notes]
    return "\n".join(lines)


# -- compare ---------------------------------------------------------------------------


def load_backbone(path: str | Path) -> SensorBackbone:
    """A backbone.json (from identify or nlmodes) as a SensorBackbone (InputError naming
    the file)."""
    path = Path(path)
    if not path.is_file():
        raise InputError(str(path), "no such file")
    try:
        d = json.loads(path.read_text())
        return SensorBackbone.from_json(d, source=str(path))
    except (json.JSONDecodeError, UnicodeDecodeError):
        raise InputError(str(path), "not a JSON file") from None
    except (KeyError, TypeError, ValueError) as exc:
        raise InputError(str(path), f"not a backbone.json (needs {exc})") from None


@dataclass(frozen=True)
class BackboneDifference:
    """One backbone against the reference at common amplitudes (compare.json entry)."""

    label: str
    amplitude_mm: list[float]
    frequency_difference: list[float]  #: f / f_ref - 1
    damping_difference: list[float]  #: zeta / zeta_ref - 1

    def to_json(self) -> dict:
        return {"label": self.label, "amplitude_mm": self.amplitude_mm,
                "frequency_difference": self.frequency_difference,
                "damping_difference": self.damping_difference,
                "max_abs_frequency_difference": max(map(abs, self.frequency_difference)),
                "max_abs_damping_difference": max(map(abs, self.damping_difference))}


def _sorted(b: SensorBackbone):
    order = np.argsort(b.amplitude_mm)
    return (np.log(b.amplitude_mm[order]), b.frequency_hz[order], b.damping_ratio[order])


def backbone_difference(ref: SensorBackbone, other: SensorBackbone, label: str,
                        n: int = COMPARE_POINTS) -> BackboneDifference | None:
    """``other`` against ``ref`` at n log-spaced amplitudes of their common range (linear
    interpolation in log amplitude); None when the ranges do not overlap."""
    la, fa, za = _sorted(ref)
    lb, fb, zb = _sorted(other)
    lo, hi = max(la[0], lb[0]), min(la[-1], lb[-1])
    if not hi > lo:
        return None
    grid = np.linspace(lo, hi, n)
    df = np.interp(grid, lb, fb) / np.interp(grid, la, fa) - 1
    dz = np.interp(grid, lb, zb) / np.interp(grid, la, za) - 1
    return BackboneDifference(label, np.exp(grid).tolist(), df.tolist(), dz.tolist())


def compare_backbones(paths: list[str | Path], out_dir: Path) -> tuple[dict, list[Path]]:
    """Overlay backbones and write their differences to the first; returns (json, paths)."""
    if len(paths) < 1:
        raise InputError("BACKBONE", "give at least one backbone.json")
    backbones = [load_backbone(p) for p in paths]
    labels = [f"{Path(p).parent.name or Path(p).stem}: {b.mode or ''} {b.method}".strip()
              for p, b in zip(paths, backbones, strict=True)]
    diffs = []
    for lab, b in zip(labels[1:], backbones[1:], strict=True):
        d = backbone_difference(backbones[0], b, lab)
        diffs.append(d.to_json() if d else {"label": lab, "overlap": False})
    result = {"reference": labels[0], "files": [str(p) for p in paths], "differences": diffs}
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = [write_json(out_dir / "compare.json", result)]
    written += plot_backbones(list(zip(labels, backbones, strict=True)), out_dir / "compare.png",
                              title="backbones")
    return result, written
