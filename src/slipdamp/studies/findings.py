"""The paper's findings (Sections 3.2, 4.2, 5) beside what our comparisons show.

Each check is a pure function of one study's :class:`~.compare.Comparison`
and returns :class:`Check` rows: the finding as the paper states it, what our
data shows (numbers), the conclusion (whether the paper's statement holds in
this data; None where the data cannot tell) and its *basis*, the quantities
and differences the conclusion rests on (:class:`Quantity`,
:class:`Difference`).  The same checks run on every point of the robustness
band (studies/robustness.py), which compares their conclusions and tests
their bases against the resolution floors.  :func:`all_findings` turns the
checks of one set of comparisons into :class:`Finding` rows (``agrees`` = the
conclusion).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .compare import FAMILIES, Comparison, MetricRow

#: the paper's Table 1: does the family separate the configurations of a study?
PAPER_TABLE_1 = {
    "bending": {"size": True, "pattern": False, "position": True},
    "torsion": {"size": False, "pattern": True, "position": True},
}

# the metrics a basis names (studies/robustness.py gives each its resolution)
#: final FDE (J); AFDP = FDE / T has the same relative resolution, so AFDP findings rest on it
FDE = "FDE (J)"
#: share of pair-steps in slip
SLIP = "slip fraction"
#: time of the first slip (s)
ONSET = "first slip (s)"
#: normalised strain energy (Eq. 26)
NSE = "NSE"
#: the largest |eta_n| of n = 1, 2 or of n = 3..6 (the lead of the low orders)
ETA = "|eta_n|"
#: |eta_1| / sum |eta_n|
ETA1_SHARE = "eta_1 share"


def peak(mode: str) -> str:
    """The metric name of a mode's FRF peak (Hz)."""
    return f"{mode} peak (Hz)"


@dataclass(frozen=True)
class Quantity:
    """A case's value a conclusion rests on; it must stand above its resolution floor."""

    metric: str
    case: str
    value: float


@dataclass(frozen=True)
class Difference:
    """The difference a conclusion rests on: ``metric`` of case a against case b."""

    metric: str
    case_a: str
    value_a: float
    case_b: str
    value_b: float


Basis = Quantity | Difference


@dataclass(frozen=True)
class Check:
    """One finding evaluated on one set of comparisons."""

    key: str  #: stable name of the finding, the same at every band point
    study: str
    paper: str  #: the finding as the paper states it
    ours: str  #: what our data shows, with numbers
    conclusion: bool | None  #: does the paper's statement hold here; None: cannot tell
    basis: tuple[Basis, ...] = ()  #: what the conclusion rests on


#: the one-word verdicts of a finding (the report's glossary defines each)
AGREES, DIFFERS, UNDECIDED, DEPENDS_ON, INCOMPLETE_BAND = (
    "agrees", "differs", "undecided", "depends", "incomplete")
VERDICTS = (AGREES, DIFFERS, UNDECIDED, DEPENDS_ON, INCOMPLETE_BAND)
#: the reason of a verdict reached without the robustness stage
NOT_ASSESSED = ("Measured at the nominal contact model only: the robustness stage (resolution "
                "floors and contact-model band) did not run.")
#: the reason of a conclusion the data cannot compute
MISSING = "a value the finding needs is missing"


@dataclass(frozen=True)
class Finding:
    """A finding of the paper beside what our data shows, and how robust that is."""

    study: str
    paper: str  #: the finding as the paper states it
    ours: str  #: what our data shows, with numbers
    agrees: bool | None  #: None where our data cannot tell
    #: verdict across the contact-parameter band (studies/robustness.py); "" if not assessed
    robustness: str = ""
    #: the conclusion and numbers at every band point behind the verdict
    evidence: str = ""
    #: one word of :data:`VERDICTS`: the agreement, or why it is not a plain one
    verdict: str = ""
    #: one sentence: the reason of the verdict
    reason: str = ""


@dataclass(frozen=True)
class Table1Cell:
    """Does a mode family separate a study's configurations: ours and the paper's mark."""

    ours: bool | None
    paper: bool


def _fmt(x, unit="", scale=1.0, digits=3, missing="not available"):
    return missing if x is None or not np.isfinite(x) else f"{x * scale:.{digits}g}{unit}"


def peak_hz(c: Comparison, case: str, mode: str) -> float | None:
    """A case's FRF peak of ``mode`` (Hz), None if not found."""
    row = next((r for r in c.peaks if r.case == case), None)
    return None if row is None else row.peaks_hz.get(mode)


def eta1_share(eta_n: list[float] | None) -> float | None:
    """|eta_1| / sum_n |eta_n| (dimensionless), None without eta_n or with all eta_n zero."""
    if not eta_n:
        return None
    e = np.abs(np.asarray(eta_n, dtype=float))
    return float(e[0] / e.sum()) if e.sum() > 0 else None


def eta_lead(eta_n: list[float]) -> tuple[float, float]:
    """(max |eta_n| for n = 1, 2; max |eta_n| for n >= 3)."""
    e = np.abs(np.asarray(eta_n, dtype=float))
    return float(e[:2].max()), float(e[2:].max()) if e.size > 2 else 0.0


#: metric name -> its value in one case's MetricRow (spread measurement, studies/robustness.py)
METRIC_VALUES: dict[str, Callable[[MetricRow], float | None]] = {
    FDE: lambda m: m.fde_j,
    SLIP: lambda m: m.fraction_slip,
    ONSET: lambda m: m.slip_onset_s,
    NSE: lambda m: m.nse,
    ETA: lambda m: max(eta_lead(m.eta_n)) if m.eta_n else None,
    ETA1_SHARE: lambda m: eta1_share(m.eta_n),
}


def _diff(metric: str, a: str, va, b: str, vb) -> tuple[Difference, ...]:
    """The difference as a basis, none if a value is missing (the conclusion is None then)."""
    return () if va is None or vb is None else (Difference(metric, a, va, b, vb),)


def _peak_diff(c: Comparison, mode: str, a: str, b: str) -> tuple[Difference, ...]:
    return _diff(peak(mode), a, peak_hz(c, a, mode), b, peak_hz(c, b, mode))


def cof_checks(c: Comparison) -> list[Check]:
    dam = c.damaged()
    if len(dam) < 3:
        return []
    mu = np.array([float(m.case.split("=")[1]) for m in dam])
    afdp = np.array([m.afdp_w for m in dam])
    order = np.argsort(afdp)
    i = int(order[0])
    interior = 0 < i < len(mu) - 1
    spread = (f"max/min {afdp.max() / afdp.min():.2f}" if afdp.min() > 0
              else "the lowest is zero")
    lowest, runner_up = dam[i], dam[int(order[1])]
    rows = [
        Check(
            "cof.afdp_minimum",
            "cof",
            "AFDP varies only moderately with mu and has a local minimum near mu = 1.1 "
            "(Fig. 8b)",
            f"AFDP {1e3 * afdp.min():.3g}-{1e3 * afdp.max():.3g} mW ({spread}); "
            f"lowest at mu = {mu[i]:g}"
            + (" (interior minimum)" if interior else " (at the end of the range)"),
            bool(interior and abs(mu[i] - 1.1) <= 0.21),
            # where the minimum lies rests on the lowest AFDP standing below the next one
            _diff(FDE, runner_up.case, runner_up.fde_j, lowest.case, lowest.fde_j),
        )
    ]
    slip = [m.fraction_slip or 0.0 for m in dam]
    rows.append(
        Check(
            "cof.slip_falls",
            "cof",
            "higher mu moves the interface from gross slip towards partial slip / sticking",
            f"slip fraction {slip[0]:.4f} at mu = {mu[0]:g}, "
            f"{slip[-1]:.4f} at mu = {mu[-1]:g}",
            bool(slip[-1] < slip[0]),
            _diff(SLIP, dam[0].case, slip[0], dam[-1].case, slip[-1]),
        )
    )
    lead = [int(np.argmax(np.abs(m.eta_n))) + 1 for m in dam]
    basis: list[Basis] = []
    for m in dam:  # eta_n means something only where the dissipation is above the floor
        low, high = eta_lead(m.eta_n)
        basis += [Quantity(FDE, m.case, m.fde_j), Difference(ETA, m.case, low, m.case, high)]
    rows.append(
        Check(
            "cof.eta_low_orders",
            "cof",
            "dissipation is dominated by the low-order components (eta_1, eta_2)",
            (f"largest |eta_n| at n = {lead[0]} for every mu" if len(set(lead)) == 1
             else "largest |eta_n| at n = "
             + ", ".join(f"{n} (mu={x:g})" for n, x in zip(lead, mu, strict=True))),
            all(n <= 2 for n in lead),
            tuple(basis),
        )
    )
    return rows


def pattern_checks(c: Comparison) -> list[Check]:
    LO, TR = "longitudinal-20", "transverse-20"
    lo, tr = c.metric(LO), c.metric(TR)
    if lo is None or tr is None:
        return []
    rows = [
        Check(
            "pattern.fde",
            "pattern",
            "the transverse debond dissipates more in total (larger FDE, Fig. 16)",
            f"FDE transverse {_fmt(tr.fde_j, ' mJ', 1e3)}, "
            f"longitudinal {_fmt(lo.fde_j, ' mJ', 1e3)}",
            tr.fde_j > lo.fde_j,
            _diff(FDE, TR, tr.fde_j, LO, lo.fde_j),
        ),
        Check(
            "pattern.onset",
            "pattern",
            "the transverse debond starts sliding earlier",
            f"first slip transverse {_fmt(tr.slip_onset_s, ' s', missing='never')}, "
            f"longitudinal {_fmt(lo.slip_onset_s, ' s', missing='never')}",
            None
            if tr.slip_onset_s is None or lo.slip_onset_s is None
            else tr.slip_onset_s < lo.slip_onset_s,
            _diff(ONSET, LO, lo.slip_onset_s, TR, tr.slip_onset_s),
        ),
    ]
    if tr.nse is not None and lo.nse is not None:
        rows.append(
            Check(
                "pattern.nse",
                "pattern",
                "NSE is higher for the transverse debond (Fig. 17b)",
                f"NSE transverse {tr.nse:.4f}, longitudinal {lo.nse:.4f}",
                tr.nse > lo.nse,
                _diff(NSE, TR, tr.nse, LO, lo.nse),
            )
        )
    s = {m: [c.shift(k, m) for k in (LO, TR)] for m in ("B1", "B3", "T1")}
    if all(v is not None for vals in s.values() for v in vals) and c.reference is not None:
        b1 = max(abs(v) for v in s["B1"])
        hi = min(max(abs(v) for v in s["B3"]), max(abs(v) for v in s["T1"]))
        basis: tuple[Basis, ...] = ()
        for m in ("B3", "T1"):  # the informative modes' shifts must stand out of the noise
            k = (LO, TR)[int(np.argmax([abs(v) for v in s[m]]))]
            basis += _peak_diff(c, m, c.reference, k)
        rows.append(
            Check(
                "pattern.informative_modes",
                "pattern",
                "B1 almost unaffected; B3 and T1 are the informative modes (Fig. 15)",
                f"largest |shift| B1 {b1:.2f} %, B3 {max(abs(v) for v in s['B3']):.2f} %, "
                f"T1 {max(abs(v) for v in s['T1']):.2f} %",
                bool(hi > b1),
                basis,
            )
        )
    return rows


def position_checks(c: Comparison) -> list[Check]:
    SY, ASY = "symmetric-20", "asymmetric-20"
    sy, asy = c.metric(SY), c.metric(ASY)
    if sy is None or asy is None:
        return []
    rows = [
        Check(
            "position.fde",
            "position",
            "the asymmetric debond accumulates the larger total FDE (Fig. 21)",
            f"FDE asymmetric {_fmt(asy.fde_j, ' mJ', 1e3)}, "
            f"symmetric {_fmt(sy.fde_j, ' mJ', 1e3)}",
            asy.fde_j > sy.fde_j,
            _diff(FDE, ASY, asy.fde_j, SY, sy.fde_j),
        ),
    ]
    for mode in ("B3", "T1"):
        a, s = c.shift(ASY, mode), c.shift(SY, mode)
        if a is not None and s is not None:
            rows.append(
                Check(
                    f"position.{mode}",
                    "position",
                    f"the symmetric debond lowers {mode} more than the asymmetric one (Fig. 20)",
                    f"{mode} shift symmetric {s:+.2f} %, asymmetric {a:+.2f} %",
                    s < a,
                    _peak_diff(c, mode, ASY, SY),
                )
            )
    sa, ss = eta1_share(asy.eta_n), eta1_share(sy.eta_n)
    rows.append(
        Check(
            "position.superharmonics",
            "position",
            "asymmetric: fundamental-dominated dissipation; symmetric: stronger "
            "superharmonics (Fig. 22a)",
            f"eta_1 share of sum |eta_n|: asymmetric {_fmt(sa, digits=2)}, "
            f"symmetric {_fmt(ss, digits=2)}",
            None if sa is None or ss is None else sa > ss,
            # the split over harmonics of a dissipation below the floor is the floor's
            (Quantity(FDE, ASY, asy.fde_j), Quantity(FDE, SY, sy.fde_j))
            + _diff(ETA1_SHARE, ASY, sa, SY, ss),
        )
    )
    if sy.nse is not None and asy.nse is not None:
        rows.append(
            Check(
                "position.nse",
                "position",
                "the symmetric debond has the higher NSE (Fig. 22b)",
                f"NSE symmetric {sy.nse:.4f}, asymmetric {asy.nse:.4f}",
                sy.nse > asy.nse,
                _diff(NSE, SY, sy.nse, ASY, asy.nse),
            )
        )
    return rows


def size_checks(c: Comparison) -> list[Check]:
    names = ("size-5", "size-10", "size-20")
    m = {k: c.metric(k) for k in names}
    if any(v is None for v in m.values()):
        return []
    f = {k: v.fde_j for k, v in m.items()}
    rows = [
        Check(
            "size.fde",
            "size",
            "FDE does not grow monotonically with size: 10 % ends above 20 % (Fig. 26)",
            "FDE " + ", ".join(f"{k} {1e3 * v:.3g} mJ" for k, v in f.items()),
            f["size-10"] > f["size-20"],
            _diff(FDE, "size-10", f["size-10"], "size-20", f["size-20"]),
        )
    ]
    t1 = [c.shift(k, "T1") for k in names]
    if all(v is not None for v in t1) and c.reference is not None:
        rows.append(
            Check(
                "size.T1",
                "size",
                "T1 drops below the pristine beam in every damaged case (Fig. 25)",
                "T1 shifts " + ", ".join(f"{v:+.2f} %" for v in t1),
                all(v < 0 for v in t1),
                sum((_peak_diff(c, "T1", c.reference, k) for k in names), ()),
            )
        )
    b3 = [c.shift(k, "B3") for k in names]
    if all(v is not None for v in b3):
        rows.append(
            Check(
                "size.B3",
                "size",
                "B3 drops more with larger debonds (Fig. 25)",
                "B3 shifts " + ", ".join(f"{v:+.2f} %" for v in b3),
                b3[2] < b3[1] < b3[0],
                _peak_diff(c, "B3", "size-5", "size-10")
                + _peak_diff(c, "B3", "size-10", "size-20"),
            )
        )
    return rows


def table_1(comps: dict[str, Comparison]) -> dict[str, dict[str, Table1Cell]]:
    """Our Table 1: rows bending/torsion, columns size/pattern/position, with the paper's marks."""
    return {
        fam: {
            study: Table1Cell(
                comps[study].separation[fam].separates if study in comps else None,
                PAPER_TABLE_1[fam][study],
            )
            for study in ("size", "pattern", "position")
        }
        for fam in ("bending", "torsion")
    }


def separation_basis(c: Comparison, family: str) -> str:
    """What a family's separation rests on, in words: the largest peak difference (Hz)
    against the separation threshold max(2 / T, 0.002 f) (compare.py), or why there is
    none."""
    sep = c.separation[family]
    if sep.mode is not None and sep.ratio_to_threshold > 0:
        thr = sep.max_difference_hz / sep.ratio_to_threshold
        return (f"{sep.mode} peaks up to {sep.max_difference_hz:.2f} Hz apart, separation "
                f"threshold {thr:.3g} Hz")
    modes = FAMILIES[family]
    damaged = [m.case for m in c.damaged()]
    found = [m for m in modes if sum(peak_hz(c, k, m) is not None for k in damaged) >= 2]
    if not found:
        return f"no {' or '.join(modes)} peak found in two damaged cases"
    return f"the {' and '.join(found)} peaks of the damaged cases coincide"


def table_1_checks(comps: dict[str, Comparison]) -> list[Check]:
    """Table 1 as checks.  Separation is already decided against its own resolution
    (compare.py: two frequency bins or 0.2 %), so these rest on no further basis."""
    rows = []
    for fam, cols in table_1(comps).items():
        for study, v in cols.items():
            if v.ours is None:
                continue
            rows.append(
                Check(
                    f"table1.{fam}.{study}",
                    "Table 1",
                    f"{fam} modes {'do' if v.paper else 'do not'} separate the {study} cases",
                    f"{fam} {'separates' if v.ours else 'does not separate'} them "
                    f"({separation_basis(comps[study], fam)})",
                    v.ours == v.paper,
                )
            )
    return rows


#: study -> its checks
STUDY_CHECKS: dict[str, Callable[[Comparison], list[Check]]] = {
    "cof": cof_checks,
    "pattern": pattern_checks,
    "position": position_checks,
    "size": size_checks,
}


def all_checks(comps: dict[str, Comparison]) -> list[Check]:
    """Every check the comparisons allow, in the report's order."""
    rows = []
    for name, fn in STUDY_CHECKS.items():
        if name in comps:
            rows += fn(comps[name])
    return rows + table_1_checks(comps)


def plain_verdict(conclusion: bool | None) -> str:
    """The verdict of a conclusion alone: agrees, differs, or undecided (None)."""
    return UNDECIDED if conclusion is None else (AGREES if conclusion else DIFFERS)


def as_finding(check: Check, robustness: str = "", evidence: str = "", verdict: str = "",
               reason: str = "") -> Finding:
    """The report's row of a check (``agrees`` is its conclusion).  Without a ``verdict``
    it is the conclusion's own (:func:`plain_verdict`) with the reason that nothing else
    was checked, or that the data cannot tell."""
    if not verdict:
        verdict = plain_verdict(check.conclusion)
        reason = reason or (f"Our data cannot tell: {MISSING}: {check.ours}."
                            if check.conclusion is None
                            else NOT_ASSESSED)
    return Finding(check.study, check.paper, check.ours, check.conclusion, robustness, evidence,
                   verdict, reason)


def all_findings(comps: dict[str, Comparison]) -> list[Finding]:
    """The paper's findings beside ours, without robustness verdicts."""
    return [as_finding(c) for c in all_checks(comps)]
