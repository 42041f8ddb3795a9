"""Comparisons across the cases of a study (pure functions on their analysis results).

* peak table: the B1, B2, B3, T1 FRF peaks of every case and their shift
  against the pristine reference, (f - f_pristine) / f_pristine in %;
* separation (the paper's Table 1 computed from our data): a mode family
  (bending: B1, B2, B3; torsion: T1) *separates* the damaged configurations
  of a study when, for at least one of its modes, two configurations' peaks
  differ by more than the threshold max(2 / T, 0.002 f): two frequency bins
  of the record (T its duration) and 0.2 % of the frequency, the smallest
  difference a single 1-N sweep can tell from estimation noise;
* metrics: FDE, AFDP, stick-branch work, slip fraction, eta_n, the per-mode
  damping ratio at each crossing (analysis/modal_damping.py), NSE (Eq. 26,
  against the pristine record), wall time.

The result is a :class:`Comparison` (comparison.json is its :meth:`Comparison.to_json`).
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from ..analysis.energy import nse
from ..analysis.run_analysis import PEAK_LABELS, AnalysisSummary
from ..errors import InputError
from ..record import results as record

FAMILIES = {"bending": ("B1", "B2", "B3"), "torsion": ("T1",)}
#: the separation threshold: max(SEPARATION_BINS / T, SEPARATION_FRACTION f)
SEPARATION_BINS = 2.0
SEPARATION_FRACTION = 0.002


@dataclass(frozen=True)
class CaseResult:
    """The files of one finished case: its summary.json and its analysis."""

    label: str
    hash: str
    dir: Path
    summary: dict
    analysis: AnalysisSummary


@dataclass(frozen=True)
class PeakRow:
    """One case's FRF peaks (Hz) and their shifts against the reference (%)."""

    case: str
    peaks_hz: dict[str, float | None]
    shifts_pct: dict[str, float | None]


@dataclass(frozen=True)
class Separation:
    """Whether a mode family's peaks separate the damaged cases."""

    separates: bool
    mode: str | None
    max_difference_hz: float
    ratio_to_threshold: float


@dataclass(frozen=True)
class MetricRow:
    """The dissipation figures of one case (SI units)."""

    case: str
    fde_j: float | None
    afdp_w: float | None
    stick_loss_j: float | None
    fraction_slip: float | None
    eta_n: list[float] | None
    f1_hz: float | None
    energy_balance_error: float | None
    wall_time_s: float | None
    slip_onset_s: float | None
    nse: float | None
    #: per-mode damping ratio at each sweep crossing (label -> zeta; analysis.json
    #: modal_damping), None for a record without modal coordinates
    modal_damping: dict[str, float] | None = None
    #: per mode, the material damping's share of its dissipation at the crossing (label ->
    #: D_mat / D; the rest is friction's); None for a record without it
    modal_material_share: dict[str, float] | None = None
    #: label -> why the per-mode damping left that mode out (analysis.json
    #: modal_damping_left_out); None when none was
    modal_damping_left_out: dict[str, str] | None = None


@dataclass(frozen=True)
class Comparison:
    """A finished study compared: peaks, separation, metrics."""

    name: str
    title: str
    parameter: str | None
    reference: str | None
    peaks: list[PeakRow]
    separation: dict[str, Separation]
    metrics: list[MetricRow]
    figures: list[str] = field(default_factory=list)

    def metric(self, case: str) -> MetricRow | None:
        return next((m for m in self.metrics if m.case == case), None)

    def shift(self, case: str, mode: str) -> float | None:
        row = next((r for r in self.peaks if r.case == case), None)
        return None if row is None else row.shifts_pct.get(mode)

    def damaged(self) -> list[MetricRow]:
        """The metric rows of every case but the reference."""
        return [m for m in self.metrics if m.case != self.reference]

    def to_json(self) -> dict:
        """comparison.json (docs/reproduction.md)."""
        peaks = []
        for r in self.peaks:
            row: dict = {"case": r.case}
            for m in PEAK_LABELS:
                row[m] = r.peaks_hz.get(m)
                row[f"{m}_shift_pct"] = r.shifts_pct.get(m)
            peaks.append(row)
        out = {
            "name": self.name,
            "title": self.title,
            "parameter": self.parameter,
            "reference": self.reference,
            "peaks": peaks,
            "separation": {k: asdict(v) for k, v in self.separation.items()},
            "metrics": [asdict(m) for m in self.metrics],
        }
        if self.figures:
            out["figures"] = self.figures
        return out

    @classmethod
    def from_json(cls, d: dict) -> Comparison:
        peaks = [
            PeakRow(
                r["case"],
                {m: r.get(m) for m in PEAK_LABELS},
                {m: r.get(f"{m}_shift_pct") for m in PEAK_LABELS},
            )
            for r in d["peaks"]
        ]
        return cls(
            name=d["name"],
            title=d["title"],
            parameter=d.get("parameter"),
            reference=d.get("reference"),
            peaks=peaks,
            separation={k: Separation(**v) for k, v in d["separation"].items()},
            metrics=[MetricRow(**m) for m in d["metrics"]],
            figures=d.get("figures", []),
        )


def load_results(root: Path, study_json: dict) -> dict[str, CaseResult]:
    """CaseResult of every case of a study.json that finished with an analysis."""
    out = {}
    croot = Path(root) / study_json.get("cases_root", ".")
    for c in study_json["cases"]:
        d = croot / "cases" / c["hash"]
        if c["status"] not in ("done", "skipped") or not (d / "analysis.json").is_file():
            continue
        out[c["label"]] = CaseResult(
            c["label"],
            c["hash"],
            d,
            json.loads((d / "summary.json").read_text()),
            AnalysisSummary.from_json(json.loads((d / "analysis.json").read_text())),
        )
    return out


def peak_table(results: dict[str, CaseResult], reference: str | None = "pristine") -> list[PeakRow]:
    """Each case's peaks (Hz) and their shifts against the reference (%)."""
    ref = results[reference].analysis.frf_peaks_hz if reference in results else {}
    rows = []
    for lab, r in results.items():
        peaks = {m: r.analysis.frf_peaks_hz.get(m) for m in PEAK_LABELS}
        shifts = {
            m: 100.0 * (f / ref[m] - 1.0) if f is not None and ref.get(m) else None
            for m, f in peaks.items()
        }
        rows.append(PeakRow(lab, peaks, shifts))
    return rows


def separation(
    results: dict[str, CaseResult], damaged: list[str], duration_s: float
) -> dict[str, Separation]:
    """Per family: whether its peaks separate the damaged cases, with the largest difference."""
    out = {}
    for fam, modes in FAMILIES.items():
        best = (0.0, None, 0.0)  # (ratio to threshold, mode, difference Hz)
        for m in modes:
            f = [results[c].analysis.frf_peaks_hz.get(m) for c in damaged if c in results]
            f = [x for x in f if x is not None]
            if len(f) < 2:
                continue
            diff = max(f) - min(f)
            thr = max(SEPARATION_BINS / duration_s, SEPARATION_FRACTION * float(np.mean(f)))
            if diff / thr > best[0]:
                best = (diff / thr, m, diff)
        out[fam] = Separation(
            separates=bool(best[0] > 1.0),
            mode=best[1],
            max_difference_hz=best[2],
            ratio_to_threshold=best[0],
        )
    return out


def metrics(results: dict[str, CaseResult], reference: str | None = "pristine") -> list[MetricRow]:
    """Rows of the dissipation figures of every case; NSE against the reference record."""
    se_ref = fs_ref = None
    if reference in results:
        se_ref = _strain(results[reference])
        fs_ref = results[reference].summary["sample_rate_hz"]
    rows = []
    for lab, r in results.items():
        a, s = r.analysis, r.summary
        value = None
        if se_ref is not None and lab != reference:
            se = _strain(r)
            if se.size == se_ref.size and s["sample_rate_hz"] == fs_ref:
                value = nse(se, se_ref, fs_ref)
        rows.append(
            MetricRow(
                case=lab,
                fde_j=a.fde_j,
                afdp_w=a.afdp_w,
                stick_loss_j=a.stick_loss_j,
                fraction_slip=s.get("fraction_slip"),
                eta_n=a.eta_n,
                f1_hz=a.f1_hz,
                energy_balance_error=s.get("energy_balance_error"),
                wall_time_s=s.get("wall_time_s"),
                slip_onset_s=a.slip_onset_s,
                nse=value,
                modal_damping={m["label"]: m["damping_ratio"] for m in a.modal_damping}
                or None,
                modal_material_share={m["label"]: m["material_share"] for m in a.modal_damping
                                      if m.get("material_share") is not None} or None,
                modal_damping_left_out=dict(a.modal_damping_left_out) or None,
            )
        )
    return rows


def _strain(r: CaseResult) -> np.ndarray:
    return record.read(r.dir / "results.h5", ["energy/strain"])["energy/strain"]


def compare(root: Path, study_json: dict) -> Comparison:
    """The comparison of a finished study (written to DIR/comparison.json by the caller)."""
    results = load_results(root, study_json)
    if not results:
        raise InputError(str(root), "no finished case to compare")
    ref = "pristine" if "pristine" in results else None
    damaged = [lab for lab in results if lab != ref]
    T = max(r.analysis.duration_s for r in results.values())
    return Comparison(
        name=study_json["name"],
        title=study_json["title"],
        parameter=study_json.get("parameter"),
        reference=ref,
        peaks=peak_table(results, ref),
        separation=separation(results, damaged, T),
        metrics=metrics(results, ref),
    )
