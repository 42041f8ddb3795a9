"""The backbone stage of ``slipdamp reproduce``: nonlinear modes of every debond case.

For each debonded case of the reproduction and each of the modes B1, B2, B3
and T1 the backbone (frequency and damping ratio against amplitude) is traced
with the interface held shut by a clamping pressure of :data:`CLAMPING_MPA`
(without one the pairs of the named cases touch at zero pressure and have no
stuck limit, docs/nonlinear.md): by EPMC in the full reproduction, by QSMA
(the cheap first look, one static solve per load step) with ``quick``, on the
quick meshes of studies/builtin.py.  Each backbone is written to
DIR/nlmodes/<case>/<mode>/backbone.json and reused by a later invocation of
the same configuration.  From all of them:

* the damage-indicator view the paper motivates: per mode, the largest
  friction damping ratio against the frequency shift between the stuck and
  open limits, one point per debond case (DIR/nlmodes/damage_indicator.png);
* a table of both per case and mode (DIR/nlmodes/backbones.md and the report).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..config import case_config, config_hash
from ..errors import InputError, RunError
from ..figures.backbone import plot_damage_indicator
from ..io import write_text
from ..model import build_model
from ..nonlinear.fe import fe_system, stuck_mode_labels
from ..report.tables import Table, num
from ..studies.builtin import QUICK_MESH
from .nlmodes import prepare_nlmodes, run_nlmodes, write_nlmodes

#: the modes traced per case
MODES = ("B1", "B2", "B3", "T1")
#: the debonded named cases whose backbones the reproduction traces
CASES = ("transverse-20", "longitudinal-20", "symmetric-20", "size-5", "size-10", "size-20")
#: clamping pressure (MPa) that gives each case its stuck limit
CLAMPING_MPA = 0.01
#: automatic amplitude levels per backbone (full, quick)
LEVELS = {False: 20, True: 12}


@dataclass(frozen=True)
class BackboneRow:
    """One case and mode: its limits and what friction does to it."""

    case: str
    mode: str
    method: str
    stuck_hz: float
    open_hz: float | None
    shift_pct: float | None  #: (f_open - f_stuck) / f_stuck (%)
    drop_pct: float  #: frequency change over the backbone (% of stuck)
    zeta_max: float  #: largest damping ratio on the backbone
    tip_at_max_mm: float  #: load-point amplitude there (mm)
    converged: bool  #: every level converged
    path: Path  #: its backbone.json

    @classmethod
    def from_json(cls, case: str, path: Path) -> BackboneRow:
        d = json.loads(path.read_text())
        f, z = np.asarray(d["frequency_hz"]), np.asarray(d["damping_ratio"])
        i = int(np.argmax(z))
        stuck, op = d["stuck_frequency_hz"], d["open_frequency_hz"]
        return cls(
            case=case, mode=d["mode"], method=d["method"], stuck_hz=stuck, open_hz=op,
            shift_pct=None if op is None else 100.0 * (op - stuck) / stuck,
            drop_pct=100.0 * (f[-1] - stuck) / stuck, zeta_max=float(z[i]),
            tip_at_max_mm=float(d["tip_amplitude_mm"][i]), converged=all(d["converged"]),
            path=path,
        )


@dataclass(frozen=True)
class Backbones:
    """What the report shows of the backbone stage."""

    rows: list[BackboneRow]
    figure: Path | None
    skipped: list[str]  #: "case mode: reason" for each backbone not traced

    def table(self) -> Table:
        """The rows as a table (rendered to HTML by the report, Markdown here)."""
        header = ["case", "mode", "method", "stuck (Hz)", "open (Hz)", "open - stuck (%)",
                  "frequency change over the backbone (%)", "largest zeta (%)",
                  "at tip amplitude (mm)"]
        rows = [
            [r.case, r.mode, r.method.upper(), num(r.stuck_hz, "{:.3f}"),
             num(r.open_hz, "{:.3f}"),
             num(r.shift_pct, "{:+.3f}"), num(r.drop_pct, "{:+.3f}"),
             (num(100.0 * r.zeta_max, "{:.4f}") or "-")
             + ("" if r.converged else " (not every amplitude converged)"),
             num(r.tip_at_max_mm, "{:.3g}")]
            for r in self.rows
        ]
        return Table(f"Nonlinear modes at {CLAMPING_MPA} MPa clamping", header, rows,
                     "stuck, open: the mode's frequency with the interface stuck and open; "
                     "the frequency change over the backbone: at its largest amplitude "
                     "against the stuck frequency; largest zeta: the largest damping ratio "
                     "on the backbone, at the tip amplitude beside it. A dash: no open-"
                     "interface mode matched this one.")


def _reusable(path: Path, cfg_hash: str, method: str) -> bool:
    """Whether ``path`` holds a backbone of this configuration by this method."""
    if not path.is_file():
        return False
    d = json.loads(path.read_text())
    return d.get("config_hash") == cfg_hash and d.get("method") == method


def case_overrides(case: str, quick: bool) -> list[str]:
    """The overrides of ``case`` in the backbone stage."""
    return [f"contact.clamping_pressure_mpa={CLAMPING_MPA}"] + (
        list(QUICK_MESH[case]) if quick else []
    )


def run_backbones(
    out: Path,
    cases: tuple[str, ...] = CASES,
    quick: bool = False,
    progress: Callable[[str], None] | None = None,
) -> Backbones:
    """Trace (or reuse) every case's backbones into ``out``/nlmodes (module doc)."""
    method = "qsma" if quick else "epmc"
    root = Path(out) / "nlmodes"
    rows, skipped = [], []
    for case in cases:
        cfg = case_config(case, case_overrides(case, quick))
        model, fe = None, None
        for mode in MODES:
            path = root / case / mode / "backbone.json"
            if _reusable(path, config_hash(cfg), method):
                rows.append(BackboneRow.from_json(case, path))
                continue
            if fe is None:
                model = build_model(cfg)
                try:
                    fe = fe_system(cfg, model)
                except ValueError as exc:  # no contact pairs on this mesh
                    skipped.append(f"{case}: {exc}")
                    break
                labels = stuck_mode_labels(fe, model)
            if mode not in labels:
                skipped.append(f"{case} {mode}: no such stuck mode below {fe.cutoff_hz:g} Hz")
                continue
            try:
                setup = prepare_nlmodes(cfg, mode, method=method, levels=LEVELS[quick],
                                        name=case, model=model, fe=fe)
                result = run_nlmodes(setup)
            except (InputError, RunError) as exc:
                skipped.append(f"{case} {mode}: {exc}")
                continue
            write_nlmodes(result, path.parent, figure=False)
            rows.append(BackboneRow.from_json(case, path))
            if progress is not None:
                progress(f"backbone {case} {mode} ({method}): {result.wall_time_s:.1f} s")
    figure = None
    if rows:
        figure = plot_damage_indicator(
            [r.case for r in rows], [r.mode for r in rows], [r.shift_pct for r in rows],
            [r.zeta_max for r in rows], root / "damage_indicator.png",
            title=f"Friction damping against the debond's frequency shift ({method.upper()}, "
                  f"{CLAMPING_MPA} MPa clamping)",
        )[0]
    result = Backbones(rows, figure, skipped)
    write_text(root / "backbones.md", result.table().to_markdown()
               + "".join(f"\n- not traced: {s}" for s in skipped) + "\n")
    return result
