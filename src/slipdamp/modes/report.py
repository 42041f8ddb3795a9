"""The modal analysis of a model: both linear limits, labels, shifts, the modes.json content
and its table."""

from __future__ import annotations

import time
from dataclasses import dataclass

from ..config import Config, config_hash
from ..model import Model, build_model
from .eigen import ModalResult, frequency_shifts, solve_modes


def mode_table(result: ModalResult) -> list[dict]:
    """The ``modes`` list of modes.json (docs/results-format.md)."""
    return [
        {"index": i + 1, "frequency_hz": float(f), "label": lab, "kind": kind}
        for i, (f, lab, kind) in enumerate(
            zip(result.frequencies_hz, result.labels, result.kinds, strict=True)
        )
    ]


def model_summary(model: Model) -> dict:
    """Sizes of the model and the requested versus realised debond areas (mm, mm^2)."""
    mm, mm2 = 1e3, 1e6
    return {
        "n_nodes": model.mesh.n_nodes,
        "n_elements": int(model.mesh.elements.shape[0]),
        "n_dofs": model.n_dofs,
        "n_free_dofs": int(model.free_dofs.size),
        "n_contact_pairs": model.pairs.n_pairs,
        "total_mass_kg": model.total_mass,
        "debonds": [
            {
                "interface": r.interface,
                "x_mm": [v * mm for v in r.x_m],
                "y_mm": [v * mm for v in r.y_m],
                "requested_area_mm2": r.requested_area * mm2,
                "realised_area_mm2": r.realised_area * mm2,
                "n_faces": r.n_faces,
                "n_pairs": r.n_pairs,
                "pair_tributary_area_mm2": r.pair_area * mm2,
            }
            for r in model.debonds
        ],
    }


@dataclass(frozen=True)
class ModalReport:
    """Modes of both interface limits of one model.

    For a debonded model ``stuck`` is the bonded limit and ``open`` the limit
    with the debonded surfaces free (no contact); for a pristine model
    ``open`` is None.
    """

    cfg: Config
    model: Model
    stuck: ModalResult
    open: ModalResult | None
    wall_time_s: float

    def to_dict(self) -> dict:
        """modes.json: ``modes`` (stuck), ``modes_open`` and ``shift_open`` =
        (f_open - f_stuck) / f_stuck for every label found in both limits."""
        out: dict = {
            "config_hash": config_hash(self.cfg),
            "model": model_summary(self.model),
            "modes": mode_table(self.stuck),
        }
        if self.open is not None:
            out["modes_open"] = mode_table(self.open)
            out["shift_open"] = frequency_shifts(self.stuck, self.open)
        out["wall_time_s"] = self.wall_time_s
        return out


def modal_analysis(cfg: Config, model: Model | None = None) -> ModalReport:
    """Build the model (unless given) and solve both linear limits."""
    t0 = time.perf_counter()
    model = build_model(cfg) if model is None else model
    stuck = solve_modes(model, cfg.modes.count, "stuck")
    open_ = solve_modes(model, cfg.modes.count, "open") if model.pairs.n_pairs else None
    return ModalReport(cfg, model, stuck, open_, time.perf_counter() - t0)


def format_table(modal: ModalReport) -> str:
    """Human-readable table of the modes (and the open limit with its shifts)."""
    report = modal.to_dict()
    has_open = "modes_open" in report
    open_by_label = {m["label"]: m["frequency_hz"] for m in report.get("modes_open", [])}
    head = f"{'#':>3}  {'label':<5} {'kind':<8} {'f [Hz]':>10}"
    if has_open:
        head = (f"{'#':>3}  {'label':<5} {'kind':<8} {'stuck [Hz]':>10} {'open [Hz]':>10} "
                f"{'shift':>8}")
    lines = [head, "-" * len(head)]
    for m in report["modes"]:
        row = f"{m['index']:>3}  {m['label']:<5} {m['kind']:<8} {m['frequency_hz']:>10.2f}"
        if has_open:
            fo = open_by_label.get(m["label"])
            if fo is None:
                row += f" {'-':>10} {'-':>8}"
            else:
                row += f" {fo:>10.2f} {100 * report['shift_open'][m['label']]:>7.2f}%"
        lines.append(row)
    if has_open:
        extra = [m for m in report["modes_open"] if m["label"] not in
                 {x["label"] for x in report["modes"]}]
        for m in extra:
            lines.append(f"{'':>3}  {m['label']:<5} {m['kind']:<8} {'-':>10} "
                         f"{m['frequency_hz']:>10.2f}   (open only)")
    return "\n".join(lines)
