"""How robust each finding is: its conclusion across a band of the contact model.

The findings (studies/findings.py) rest on two contact parameters the paper
does not give: the normal penalty ``contact.penalty_scale`` (x E/h, nominal
1e-3) and the elastic slip ``contact.elastic_slip_mm`` (nominal 1e-5 mm =
10 nm).  The robustness stage of ``reproduce`` runs the quick studies
(studies/builtin.py: coarse meshes, 0.1-s sweeps, reduced solver) once per
*band point*, one parameter moved at a time, and asks each finding's check
the same question at every point.  The nominal values sit at the lower end
of both ranges, so the band is the nominal point plus, per parameter:

* :data:`BAND_FULL`: the log midpoint and the upper end (penalty 1e-2, 1e-1;
  elastic slip 1e-4, 1e-3 mm), which locates a change within a decade;
* :data:`BAND_QUICK`: the upper end only (``reproduce --quick``: the ends of
  each range; a conclusion that flips and flips back inside the range is
  missed).

Two more run sets measure the resolution at the nominal point:

(a) **FDE floor** (:func:`measure_floors`).  The reduced solver accepts a
    Newton residual up to ``solver.newton_tolerance`` x min(gamma_crit, 10 nm)
    per step, and where the pairs barely slip that residual makes FDE of its
    own, proportional to the tolerance (docs/reduced.md).  The nominal set is
    run again at :data:`FLOOR_TOLERANCE` (30x tighter).  With FDE(tol) =
    FDE_0 + c tol, the tolerance-made part at the nominal tolerance is::

        floor_J = k / (k - 1) * max(FDE(tol) - FDE(tol / k), 0),   k = tol / FLOOR_TOLERANCE

    A case's FDE is *below the floor* when floor_J >= FLOOR_SHARE x FDE.
    (The bound tol x sum over steps and pairs of |friction force| is not used:
    on the quick meshes it is 100-250x below the FDE of the transverse and of
    the symmetric case alike, so it cannot tell a real FDE from a floor.)
(b) **run-to-run spread** (:func:`measure_spread`).  The nominal set is run
    again at :data:`SPREAD_STEPS` steps per sample (16 nominal).  The spread of
    a metric is the largest relative change |x_32 - x_16| / |x_16| over the
    cases (friction metrics over the cases whose FDE is above the floor).  A
    difference |a - b| is within the spread when it is at most
    spread x max(|a|, |b|) (plus floor_a + floor_b for FDE).
(c) **peak resolution**: a difference of FRF peaks must also exceed the
    separation threshold of compare.py, max(2 / T, 0.002 f): two frequency bins
    of the record, the smallest difference one sweep tells from estimation noise.

Verdict per finding (:func:`verdict`):

* :data:`UNDECIDABLE` when, at the nominal point, the conclusion cannot be
  computed or a quantity or difference it rests on is below its resolution;
* :data:`DEPENDS` (``depends on <parameter>``) when at a band point the
  conclusion is the other one, or falls below the resolution there (the
  nominal point's floors and spread are applied at every point);
* :data:`INCOMPLETE` when a band point has no result (a case failed);
* :data:`HOLDS` otherwise: the same resolved conclusion at every point.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from ..analysis.run_analysis import PEAK_LABELS
from .builtin import builtin_study
from .compare import SEPARATION_BINS, SEPARATION_FRACTION, Comparison
from .findings import (
    AGREES,
    DEPENDS_ON,
    DIFFERS,
    ETA,
    ETA1_SHARE,
    FDE,
    INCOMPLETE_BAND,
    METRIC_VALUES,
    MISSING,
    NSE,
    ONSET,
    SLIP,
    UNDECIDED,
    Basis,
    Check,
    Finding,
    Quantity,
    all_checks,
    as_finding,
    peak,
    peak_hz,
)
from .spec import Study, study_from_dict

#: the studies the findings rest on (elastic-slip has no finding)
STUDIES = ("cof", "pattern", "position", "size")
#: the two contact parameters of the band
PENALTY = "contact.penalty_scale"
ELASTIC_SLIP = "contact.elastic_slip_mm"

#: roles of the run sets
NOMINAL, BAND, FLOOR, SPREAD = "nominal", "band", "floor", "spread"

#: (a) the Newton tolerance of the floor rerun: 30x below the nominal 3e-3
FLOOR_TOLERANCE = 1.0e-4
#: (a) the nominal Newton tolerance over FLOOR_TOLERANCE, as the report states it
NOMINAL_TOLERANCE_RATIO = 30
#: (a) an FDE whose tolerance-made part is at least this share of it is below the floor
FLOOR_SHARE = 0.5
#: (b) steps per sample of the spread rerun (2x the nominal 16)
SPREAD_STEPS = 32
#: metrics that exist only through friction: their spread is measured where FDE is resolved
FRICTION_METRICS = (FDE, SLIP, ONSET, ETA, ETA1_SHARE)

#: verdicts
HOLDS = "holds across the band"
DEPENDS = "depends on {}"
UNDECIDABLE = "undecidable"
INCOMPLETE = "band incomplete"


@dataclass(frozen=True)
class Point:
    """One run set of the stage: the quick studies with one config key set (none: nominal)."""

    key: str | None
    value: float | int | None
    role: str

    @property
    def parameter(self) -> str:
        """The key's last part (``penalty_scale``), or ``nominal``."""
        return NOMINAL if self.key is None else self.key.rsplit(".", 1)[-1]

    @property
    def name(self) -> str:
        """Folder name and label: ``penalty_scale=0.1``."""
        return NOMINAL if self.key is None else f"{self.parameter}={self.value:g}"

    @property
    def override(self) -> str | None:
        return None if self.key is None else f"{self.key}={self.value!r}"

    @property
    def label(self) -> str:
        """The point in words, with units: ``normal penalty 0.1 E/h``, ``elastic slip 1 µm``."""
        if self.key is None:
            return "the nominal contact model"
        if self.key == PENALTY:
            return f"normal penalty {self.value:g} E/h"
        if self.key == ELASTIC_SLIP:
            um = 1e3 * float(self.value)
            return f"elastic slip {um:g} µm" if um >= 1.0 else f"elastic slip {1e3 * um:g} nm"
        if self.key == "solver.newton_tolerance":
            return f"Newton tolerance {self.value:g}"
        if self.key == "solver.reduced_steps_per_sample":
            return f"{self.value} steps per sample"
        return self.name


NOMINAL_POINT = Point(None, None, NOMINAL)
BAND_FULL = (
    Point(PENALTY, 1.0e-2, BAND),
    Point(PENALTY, 1.0e-1, BAND),
    Point(ELASTIC_SLIP, 1.0e-4, BAND),
    Point(ELASTIC_SLIP, 1.0e-3, BAND),
)
BAND_QUICK = (Point(PENALTY, 1.0e-1, BAND), Point(ELASTIC_SLIP, 1.0e-3, BAND))
FLOOR_POINT = Point("solver.newton_tolerance", FLOOR_TOLERANCE, FLOOR)
SPREAD_POINT = Point("solver.reduced_steps_per_sample", SPREAD_STEPS, SPREAD)


def band(quick: bool) -> tuple[Point, ...]:
    """The band points (without the nominal one) of ``reproduce [--quick]``."""
    return BAND_QUICK if quick else BAND_FULL


def run_sets(quick: bool) -> tuple[Point, ...]:
    """Every run set of the stage: nominal, band, floor rerun, spread rerun."""
    return (NOMINAL_POINT, *band(quick), FLOOR_POINT, SPREAD_POINT)


def point_study(name: str, point: Point) -> Study:
    """The quick reduced-solver study ``name`` at ``point``.

    A band point sets its key on the damaged cases only: the pristine reference
    has no contact pair, so it stays the nominal one.  The floor and spread
    reruns set the solver key on the reference too (NSE against a like record).
    """
    st = study_from_dict(builtin_study(name, quick=True, solver="reduced"), name=name)
    if point.override is None:
        return st
    cases = tuple(replace(c, overrides=(*c.overrides, point.override)) for c in st.cases)
    ref = st.pristine
    if ref is not None and point.role != BAND:
        ref = replace(ref, overrides=(*ref.overrides, point.override))
    return replace(st, cases=cases, pristine=ref)


def tolerance_ratio(study: Study) -> float:
    """k = nominal Newton tolerance / FLOOR_TOLERANCE, from the study's first case."""
    return study.cases[0].config().solver.newton_tolerance / FLOOR_TOLERANCE


def record_duration_s(study: Study) -> float:
    """The record length T (s) of the study's sweep."""
    return study.cases[0].config().excitation.duration_s


# --- resolution ----------------------------------------------------------------------------


@dataclass(frozen=True)
class Resolution:
    """The resolution at the nominal point: FDE floors (a), spreads (b), record length (c)."""

    fde_floor_j: dict[str, dict[str, float]]  #: study -> case -> tolerance-made FDE (J)
    spread: dict[str, float]  #: metric -> relative run-to-run spread
    duration_s: float  #: record length T (s), for the peak resolution


def measure_floors(
    nominal: dict[str, Comparison], tight: dict[str, Comparison], k: float
) -> dict[str, dict[str, float]]:
    """floor_J = k / (k - 1) max(FDE(tol) - FDE(tol / k), 0) of every case run at both (J)."""
    out: dict[str, dict[str, float]] = {}
    for study, c in nominal.items():
        t = tight.get(study)
        if t is None:
            continue
        floors = {}
        for m in c.metrics:
            mt = t.metric(m.case)
            if m.fde_j is not None and mt is not None and mt.fde_j is not None:
                floors[m.case] = k / (k - 1.0) * max(m.fde_j - mt.fde_j, 0.0)
        out[study] = floors
    return out


def fde_resolved(value: float | None, floor: float | None) -> bool:
    """Rule (a): a positive FDE whose tolerance-made part is below FLOOR_SHARE of it."""
    return value is not None and floor is not None and value > 0 and floor < FLOOR_SHARE * value


def _metric_values(c: Comparison, case: str) -> dict[str, float | None]:
    m = c.metric(case)
    out = {k: (None if m is None else f(m)) for k, f in METRIC_VALUES.items()}
    out.update({peak(p): peak_hz(c, case, p) for p in PEAK_LABELS})
    return out


def measure_spread(
    nominal: dict[str, Comparison],
    rerun: dict[str, Comparison],
    floors: dict[str, dict[str, float]],
) -> dict[str, float]:
    """Rule (b): per metric, max over cases of |x_rerun - x_nominal| / |x_nominal|.

    Friction metrics count only the cases whose FDE is resolved (rule a): below
    the floor their change is the floor's, which rule (a) already covers.
    """
    spread: dict[str, float] = {}
    for study, c in nominal.items():
        r = rerun.get(study)
        if r is None:
            continue
        for m in c.metrics:
            resolved = fde_resolved(m.fde_j, floors.get(study, {}).get(m.case))
            a, b = _metric_values(c, m.case), _metric_values(r, m.case)
            for key, x in a.items():
                y = b.get(key)
                if x is None or y is None or x == 0 or (key in FRICTION_METRICS and not resolved):
                    continue
                spread[key] = max(spread.get(key, 0.0), abs(y - x) / abs(x))
    return spread


def peak_resolution_hz(f_a: float, f_b: float, duration_s: float) -> float:
    """Rule (c): max(SEPARATION_BINS / T, SEPARATION_FRACTION x mean f) (Hz)."""
    return max(SEPARATION_BINS / duration_s, SEPARATION_FRACTION * 0.5 * (f_a + f_b))


#: metric name -> (its name in a sentence, its unit)
METRIC_WORDS = {
    FDE: ("FDE", " J"),
    SLIP: ("slip fraction", ""),
    ONSET: ("first slip", " s"),
    NSE: ("NSE", ""),
    ETA: ("largest |eta_n|", ""),
    ETA1_SHARE: ("eta_1 share", ""),
    **{peak(p): (f"{p} peak", " Hz") for p in PEAK_LABELS},
}


def _words(metric: str) -> tuple[str, str]:
    return METRIC_WORDS.get(metric, (metric, ""))


def unresolved(item: Basis, study: str, res: Resolution) -> str | None:
    """Why ``item`` is below its resolution, as a clause of a sentence (None: resolved)."""
    floors = res.fde_floor_j.get(study, {})
    name, unit = _words(item.metric)
    if isinstance(item, Quantity):
        if item.metric != FDE:
            return None
        floor = floors.get(item.case)
        if floor is None:
            return f"no FDE floor was measured for {item.case} (its rerun has no result)"
        if not fde_resolved(item.value, floor):
            share = f" ({100 * floor / item.value:.0f} %)" if item.value > 0 else ""
            return (f"{item.case}'s FDE is below the FDE floor: {item.value:.3g} J, of which "
                    f"{floor:.3g} J{share} is made by the solver's Newton tolerance alone")
        return None
    if item.metric not in res.spread:
        return f"the run-to-run spread of the {name} was not measured"
    d = abs(item.value_a - item.value_b)
    tol = res.spread[item.metric] * max(abs(item.value_a), abs(item.value_b))
    if item.case_a == item.case_b and item.metric == ETA:
        what = (f"the largest |eta_n| of n = 1, 2 ({item.value_a:.3g}) and of n = 3 to 6 "
                f"({item.value_b:.3g}) of {item.case_a}")
    else:
        what = (f"the {name} of {item.case_a} ({item.value_a:.4g}{unit}) and of {item.case_b} "
                f"({item.value_b:.4g}{unit})")
    if item.metric == FDE:
        fa, fb = floors.get(item.case_a), floors.get(item.case_b)
        if fa is None or fb is None:
            missing = item.case_a if fa is None else item.case_b
            return f"no FDE floor was measured for {missing} (its rerun has no result)"
        tol += fa + fb
        if d <= tol:
            return (f"{what} differ by {d:.2g} J, within the run-to-run spread and the FDE "
                    f"floors ({tol:.2g} J)")
        return None
    if item.metric in (peak(p) for p in PEAK_LABELS):
        tol = max(tol, peak_resolution_hz(item.value_a, item.value_b, res.duration_s))
        if d <= tol:
            return f"{what} differ by {d:.3g} Hz, within the peak resolution of {tol:.3g} Hz"
        return None
    if d <= tol:
        return f"{what} differ by {d:.2g}{unit}, within the run-to-run spread of {tol:.2g}{unit}"
    return None


def why_unresolved(check: Check, res: Resolution) -> str | None:
    """The first reason a check's conclusion is not resolved (None: resolved)."""
    if check.conclusion is None:
        return MISSING
    for item in check.basis:
        reason = unresolved(item, check.study, res)
        if reason is not None:
            return reason
    return None


# --- verdicts ------------------------------------------------------------------------------


@dataclass(frozen=True)
class Verdict:
    """A finding's robustness across the band, the evidence per point, and the report's
    one-word verdict (studies/findings.py VERDICTS) with its reason, one sentence."""

    label: str
    evidence: str
    word: str = ""
    reason: str = ""


def _word(check: Check, reason: str | None) -> str:
    if reason is not None:
        return f"cannot tell ({reason})"
    return "agrees" if check.conclusion else "differs"


def _quoted(reason: str, check: Check) -> str:
    """A missing value's reason with the numbers that show which one is missing."""
    return f"{reason}: {check.ours}" if reason == MISSING else reason


def _sentence(text: str) -> str:
    return text[:1].upper() + text[1:] + ("" if text.endswith(".") else ".")


def _and(items: list[str]) -> str:
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


def verdict(nominal: Check, points: dict[Point, Check | None], res: Resolution) -> Verdict:
    """The verdict of one finding from its check at the nominal point and at each band point.

    ``depends on P: differs at v`` names each parameter and the values where the
    conclusion is the other one (``differs``/``agrees``) or falls below the resolution
    (``cannot tell``).  The word: :data:`UNDECIDED` (undecidable), ``depends``,
    ``incomplete``, else the conclusion's (``agrees``, ``differs``); the reason says
    which point and which number decide it.
    """
    reason = why_unresolved(nominal, res)
    lines = [f"nominal contact model: {_word(nominal, reason)}: {nominal.ours}"]
    agreement = "agrees with the paper" if nominal.conclusion else "differs from the paper"
    changes: dict[str, list[str]] = {}
    said: list[str] = []
    missing: list[Point] = []
    for p, check in points.items():
        if check is None:
            missing.append(p)
            lines.append(f"{p.label}: not run")
            continue
        why = why_unresolved(check, res)
        lines.append(f"{p.label}: {_word(check, why)}: {check.ours}")
        if why is not None:
            changes.setdefault(p.parameter, []).append(f"cannot tell at {p.value:g}")
            said.append(f"at {p.label} it cannot be told ({_quoted(why, check)})")
        elif check.conclusion != nominal.conclusion:
            word = "agrees" if check.conclusion else "differs"
            changes.setdefault(p.parameter, []).append(f"{word} at {p.value:g}")
            said.append(f"at {p.label} it {'agrees' if check.conclusion else 'differs'}")
    evidence = "; ".join(lines)
    if reason is not None:  # the band points are evidence only: nothing to compare with
        return Verdict(UNDECIDABLE, evidence, UNDECIDED,
                       _sentence(f"at the nominal contact model {_quoted(reason, nominal)}"))
    if changes:
        what = "; ".join(f"{k}: {', '.join(v)}" for k, v in changes.items())
        return Verdict(DEPENDS.format(what), evidence, DEPENDS_ON,
                       _sentence(f"{agreement} at the nominal contact model, but "
                                 + "; ".join(said)))
    word = AGREES if nominal.conclusion else DIFFERS
    if missing:
        return Verdict(INCOMPLETE, evidence, INCOMPLETE_BAND,
                       _sentence(f"{agreement} at the nominal contact model, but "
                                 f"{_and([p.label for p in missing])} has no result (a case "
                                 f"failed there)"))
    where = _and([p.label for p in points]) if points else ""
    return Verdict(HOLDS, evidence, word, _sentence(
        "the same conclusion, above its resolution, at the nominal contact model"
        + (f" and at {where}" if where else "")))


def resolution(
    nominal: dict[str, Comparison],
    floor_rerun: dict[str, Comparison],
    spread_rerun: dict[str, Comparison],
    k: float,
    duration_s: float,
) -> Resolution:
    """The nominal point's resolution from its two reruns."""
    floors = measure_floors(nominal, floor_rerun, k)
    return Resolution(floors, measure_spread(nominal, spread_rerun, floors), duration_s)


def assess(
    findings_of: list[Check],
    nominal: dict[str, Comparison],
    points: dict[Point, dict[str, Comparison]],
    res: Resolution,
) -> list[Finding]:
    """The report's findings (``findings_of``: the checks of its own comparisons) with the
    verdict of the same finding on the quick band (``nominal`` and the band ``points``)."""
    at_nominal = {c.key: c for c in all_checks(nominal)}
    at_point = {p: {c.key: c for c in all_checks(comps)} for p, comps in points.items()}
    out = []
    for check in findings_of:
        nom = at_nominal.get(check.key)
        if nom is None:
            out.append(as_finding(check, UNDECIDABLE, "not evaluated on the quick band",
                                  UNDECIDED, "The quick studies of the robustness stage do "
                                  "not evaluate this finding."))
            continue
        v = verdict(nom, {p: at_point[p].get(check.key) for p in points}, res)
        word, reason = v.word, v.reason
        if nom.ours != check.ours:  # the report's own data is not the quick band's (full run)
            reason = f"On the quick studies of the robustness stage: {reason[:1].lower()}" \
                     f"{reason[1:]}"
            if v.label == HOLDS:  # the band is stable; the agreement is the report's own data
                word = AGREES if check.conclusion else DIFFERS
                if check.conclusion is None:
                    word = UNDECIDED
        out.append(as_finding(check, v.label, v.evidence, word, reason))
    return out


def below_floor(nominal: dict[str, Comparison], res: Resolution) -> list[str]:
    """The cases (``study case``) with a positive FDE below the floor (rule a)."""
    return [
        f"{s} {m.case}"
        for s, c in nominal.items()
        for m in c.metrics
        if m.fde_j and not fde_resolved(m.fde_j, res.fde_floor_j.get(s, {}).get(m.case))
    ]


def describe(res: Resolution, points: tuple[Point, ...], nominal: dict[str, Comparison]) -> str:
    """One paragraph for the report: the band, the rules and the measured resolution."""
    spread = ", ".join(f"{_words(k)[0]} {100 * v:.2g} %" for k, v in res.spread.items())
    below = below_floor(nominal, res)
    return (
        "How the verdicts are reached: every finding is checked on the quick studies "
        "(reduced solver) at the nominal contact model and again at "
        + _and([p.label for p in points]) + ", one parameter at a time. A conclusion counts "
        "only where what it rests on stands above its resolution: the FDE floor (measured by "
        f"a rerun at a {NOMINAL_TOLERANCE_RATIO:g} times tighter Newton tolerance; cases "
        f"below it: {', '.join(below) or 'none'}), the run-to-run spread (measured by a rerun "
        f"at {SPREAD_STEPS} instead of 16 steps per sample: {spread or 'not measured'}) and "
        f"the peak resolution (two frequency bins, 2 / T with T = {res.duration_s:g} s, or "
        "0.2 % of the frequency, whichever is larger)."
    )
