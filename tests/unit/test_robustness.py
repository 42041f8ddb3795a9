"""The robustness verdicts (studies/robustness.py) on synthetic comparisons.

Each test builds the comparisons of a study at the nominal point and at the
band points by hand, so the expected verdict follows from the numbers alone:
a conclusion the same everywhere holds, one that flips at the penalty's upper
end depends on it, a quantity below the Newton floor and a difference inside
the run-to-run spread are undecidable, and the floors, spreads and peak
resolution are the closed forms of the module docstring.
"""

from __future__ import annotations

import pytest

from slipdamp.report.tables import cell_text, findings_table
from slipdamp.studies import robustness as rb
from slipdamp.studies.compare import Comparison, MetricRow, PeakRow, Separation
from slipdamp.studies.findings import (
    FDE,
    SLIP,
    Difference,
    Quantity,
    all_checks,
    all_findings,
    cof_checks,
    pattern_checks,
    peak,
    position_checks,
)

T_QUICK = 0.1  # record length of the quick sweeps (s)
PENALTY_END = rb.Point(rb.PENALTY, 0.1, rb.BAND)
SLIP_END = rb.Point(rb.ELASTIC_SLIP, 1e-3, rb.BAND)


def row(case, fde=None, slip=None, eta=None, nse=None, onset=None) -> MetricRow:
    return MetricRow(
        case=case,
        fde_j=fde,
        afdp_w=None if fde is None else fde / T_QUICK,
        stick_loss_j=0.0,
        fraction_slip=slip,
        eta_n=eta,
        f1_hz=None,
        energy_balance_error=None,
        wall_time_s=None,
        slip_onset_s=onset,
        nse=nse,
    )


def comparison(name, rows, peaks=None) -> Comparison:
    peaks = peaks or {}
    ref = peaks.get("pristine", {})
    prows = [
        PeakRow(
            case,
            dict(p),
            {m: 100.0 * (f / ref[m] - 1.0) if m in ref else None for m, f in p.items()},
        )
        for case, p in peaks.items()
    ]
    separation = {"bending": Separation(False, "B2", 0.26, 0.026),
                  "torsion": Separation(True, "T1", 111.0, 5.6)}
    return Comparison(name, name, None, "pristine", prows, separation, rows)


def pattern(fde_tr, fde_lo, nse_tr=0.95, nse_lo=1.0) -> Comparison:
    return comparison(
        "pattern",
        [
            row("longitudinal-20", fde_lo, 0.1, [1e-3, 0, 0, 0, 0, 0], nse_lo, 0.05),
            row("transverse-20", fde_tr, 0.2, [2.0, 0.02, 0.01, 0, 0, 0], nse_tr, 0.006),
            row("pristine", 0.0),
        ],
    )


def resolution(floors=None, spread=None, T=T_QUICK) -> rb.Resolution:
    base = {FDE: 0.01, SLIP: 0.01, "NSE": 1e-4, "first slip (s)": 0.01, "|eta_n|": 0.01,
            "eta_1 share": 0.01}
    base.update({peak(m): 1e-5 for m in ("B1", "B2", "B3", "T1")})
    base.update(spread or {})
    return rb.Resolution(floors or {}, base, T)


def one(checks, key):
    return next(c for c in checks if c.key == key)


PATTERN_FLOORS = {"pattern": {"longitudinal-20": 0.0, "transverse-20": 1e-9, "pristine": 0.0}}


def test_same_conclusion_everywhere_holds_across_the_band():
    res = resolution(PATTERN_FLOORS)
    nominal = one(pattern_checks(pattern(7.7e-6, 4.7e-9)), "pattern.fde")
    points = {
        PENALTY_END: one(pattern_checks(pattern(1.0e-5, 6.0e-9)), "pattern.fde"),
        SLIP_END: one(pattern_checks(pattern(8.3e-8, 1.0e-9)), "pattern.fde"),
    }
    v = rb.verdict(nominal, points, res)
    assert nominal.conclusion is True
    assert v.label == rb.HOLDS == "holds across the band"
    # the evidence names every point with its numbers
    assert "nominal contact model: agrees" in v.evidence
    assert "normal penalty 0.1 E/h: agrees" in v.evidence
    assert "elastic slip 1 µm: agrees" in v.evidence
    # the report's one word and its reason, naming the points in words
    assert v.word == "agrees" and v.reason == (
        "The same conclusion, above its resolution, at the nominal contact model and at "
        "normal penalty 0.1 E/h and elastic slip 1 µm.")


def test_flip_at_the_penalty_upper_end_depends_on_penalty_scale():
    res = resolution(PATTERN_FLOORS)
    nominal = one(pattern_checks(pattern(7.7e-6, 4.7e-9)), "pattern.fde")
    mid = rb.Point(rb.PENALTY, 0.01, rb.BAND)
    points = {
        mid: one(pattern_checks(pattern(8.0e-6, 1.0e-8)), "pattern.fde"),
        PENALTY_END: one(pattern_checks(pattern(2.0e-6, 5.0e-6)), "pattern.fde"),  # flipped
        SLIP_END: one(pattern_checks(pattern(8.3e-8, 1.0e-9)), "pattern.fde"),
    }
    v = rb.verdict(nominal, points, res)
    assert v.label == "depends on penalty_scale: differs at 0.1"
    assert "elastic_slip_mm" not in v.label and "0.01" not in v.label
    assert "normal penalty 0.1 E/h: differs" in v.evidence
    assert v.word == "depends" and v.reason == (
        "Agrees with the paper at the nominal contact model, but at normal penalty 0.1 E/h "
        "it differs.")


def test_band_point_inside_the_spread_depends_on_it():
    """A conclusion that shrinks into the spread at a band point is not robust there."""
    res = resolution(PATTERN_FLOORS, {"NSE": 1e-3})
    nominal = one(pattern_checks(pattern(7.7e-6, 4.7e-9, 0.95, 1.0)), "pattern.nse")
    points = {PENALTY_END: one(pattern_checks(pattern(7.7e-6, 4.7e-9, 0.9999, 0.9995)),
                               "pattern.nse")}
    # the conclusion flips at the band point, but by less than the spread: "cannot tell"
    assert nominal.conclusion is False and points[PENALTY_END].conclusion is True
    v = rb.verdict(nominal, points, res)
    assert v.label == "depends on penalty_scale: cannot tell at 0.1"


def position(fde_sym, eta_sym) -> Comparison:
    return comparison(
        "position",
        [
            row("symmetric-20", fde_sym, 0.04, eta_sym, 1.01),
            row("asymmetric-20", 7.7e-6, 0.19, [2.0, 0.02, 0.01, 0.005, 0.002, 0.001], 1.006),
            row("pristine", 0.0),
        ],
    )


def test_fde_below_the_newton_floor_is_undecidable():
    """symmetric-20's FDE drops 30x with a 30x tighter tolerance: all of it is the floor."""
    eta_sym = [5.6e-6, 8e-9, 4e-8, 6.7e-8, 7.3e-8, 5.7e-7]
    nominal = position(1.48e-9, eta_sym)
    tight = position(4.8e-11, eta_sym)  # the rerun at tolerance / 30
    k = 30.0
    floors = rb.measure_floors({"position": nominal}, {"position": tight}, k)
    assert floors["position"]["symmetric-20"] == pytest.approx(k / (k - 1) * (1.48e-9 - 4.8e-11))
    assert floors["position"]["asymmetric-20"] == 0.0
    res = resolution(floors)
    check = one(position_checks(nominal), "position.superharmonics")
    v = rb.verdict(check, {PENALTY_END: check}, res)
    assert v.label == rb.UNDECIDABLE
    assert "symmetric-20's FDE is below the FDE floor" in v.evidence
    assert v.word == "undecided" and v.reason.startswith(
        "At the nominal contact model symmetric-20's FDE is below the FDE floor: 1.48e-09 J, "
        "of which 1.48e-09 J (100 %) is made by the solver's Newton tolerance alone")
    assert rb.below_floor({"position": nominal}, res) == ["position symmetric-20"]
    # control: an FDE the tighter tolerance leaves alone is resolved, the verdict decided
    real = rb.measure_floors({"position": nominal}, {"position": nominal}, k)
    assert rb.verdict(check, {PENALTY_END: check}, resolution(real)).label == rb.HOLDS


def cof(slips) -> Comparison:
    mus = (0.1, 0.3, 0.5, 0.7, 0.9, 1.1, 1.3, 1.5)
    rows = [
        row(f"mu={mu:g}", 2e-3 + 1e-4 * mu, s, [2.0, 0.02, 0.01, 0.0, 0.0, 0.0])
        for mu, s in zip(mus, slips, strict=True)
    ]
    return comparison("cof", rows + [row("pristine", 0.0)])


def test_difference_within_the_run_to_run_spread_is_undecidable():
    """Slip 0.210 -> 0.202 with mu against a measured spread of 4.5 %: undecidable."""
    slips = [0.210, 0.213, 0.214, 0.213, 0.211, 0.211, 0.200, 0.202]
    nominal = cof(slips)
    rerun = cof([0.955 * s for s in slips])  # every slip fraction 4.5 % lower in the rerun
    floors = rb.measure_floors({"cof": nominal}, {"cof": nominal}, 30.0)
    spread = rb.measure_spread({"cof": nominal}, {"cof": rerun}, floors)
    assert spread[SLIP] == pytest.approx(0.045)
    assert spread[FDE] == 0.0  # the FDE did not move between the two runs
    check = one(cof_checks(nominal), "cof.slip_falls")
    assert check.conclusion is True and check.basis == (
        Difference(SLIP, "mu=0.1", 0.210, "mu=1.5", 0.202),)
    v = rb.verdict(check, {}, resolution(floors, {SLIP: spread[SLIP]}))
    assert v.label == rb.UNDECIDABLE and "within the run-to-run spread" in v.evidence
    assert "the slip fraction of mu=0.1 (0.21) and of mu=1.5 (0.202) differ by 0.008" in v.reason
    # 0.008 <= 0.045 x 0.210; against a 1 % spread it is resolved (0.008 > 0.0021)
    assert rb.verdict(check, {}, resolution(floors, {SLIP: 0.01})).label == rb.HOLDS


def test_spread_leaves_out_friction_metrics_of_cases_below_the_floor():
    eta = [5.6e-6, 8e-9, 4e-8, 6.7e-8, 7.3e-8, 5.7e-7]
    nominal, tight = position(1.48e-9, eta), position(4.8e-11, eta)
    floors = rb.measure_floors({"position": nominal}, {"position": tight}, 30.0)
    rerun = position(1.68e-9, eta)  # the floor grows with the steps: +13 %
    spread = rb.measure_spread({"position": nominal}, {"position": rerun}, floors)
    assert spread[FDE] == 0.0  # asymmetric did not move; symmetric's change is the floor's
    assert spread["NSE"] == 0.0


def test_peak_differences_need_two_frequency_bins():
    """Rule (c): 14 Hz between T1 peaks is below 2 / 0.1 s = 20 Hz, above 2 / 2 s."""
    q = Quantity(FDE, "size-5", 1e-7)
    d = Difference(peak("T1"), "pristine", 922.7, "size-5", 908.6)
    floors = {"size": {"size-5": 0.0}}
    assert rb.unresolved(q, "size", resolution(floors)) is None
    assert "peak resolution" in rb.unresolved(d, "size", resolution(floors, T=0.1))
    assert rb.peak_resolution_hz(922.7, 908.6, 0.1) == pytest.approx(20.0)
    assert rb.peak_resolution_hz(922.7, 908.6, 2.0) == pytest.approx(0.002 * 915.65)
    assert rb.unresolved(d, "size", resolution(floors, T=2.0)) is None


def test_missing_band_point_is_incomplete_and_missing_nominal_undecidable():
    res = resolution(PATTERN_FLOORS)
    nominal = one(pattern_checks(pattern(7.7e-6, 4.7e-9)), "pattern.fde")
    assert rb.verdict(nominal, {PENALTY_END: None}, res).label == rb.INCOMPLETE
    onset = one(pattern_checks(pattern(7.7e-6, 4.7e-9)), "pattern.onset")
    assert onset.conclusion is True
    no_slip = comparison("pattern", [row("longitudinal-20", 0.0, 0.0, [0.0] * 6, 1.0, None),
                                     row("transverse-20", 7.7e-6, 0.2, [2, 0, 0, 0, 0, 0],
                                         0.95, 0.006)])
    nominal_none = one(pattern_checks(no_slip), "pattern.onset")
    assert nominal_none.conclusion is None
    assert rb.verdict(nominal_none, {PENALTY_END: onset}, res).label == rb.UNDECIDABLE


def test_assess_keeps_agreement_and_adds_the_verdict():
    main = {"pattern": pattern(4.28e-3, 4.66e-6)}  # the report's own (full) comparison
    nominal = {"pattern": pattern(7.7e-6, 4.7e-9)}
    band = {PENALTY_END: {"pattern": pattern(2.0e-6, 5.0e-6)}, SLIP_END: {}}
    found = rb.assess(all_checks(main), nominal, band, resolution(PATTERN_FLOORS))
    plain = all_findings(main)
    assert [(f.study, f.paper, f.ours, f.agrees) for f in found] == [
        (f.study, f.paper, f.ours, f.agrees) for f in plain]
    fde = next(f for f in found if "dissipates more" in f.paper)
    assert fde.robustness == "depends on penalty_scale: differs at 0.1"
    assert "elastic slip 1 µm: not run" in fde.evidence
    # the report's own (full) data differs from the band's: the reason says whose it is
    assert fde.verdict == "depends"
    assert fde.reason.startswith("On the quick studies of the robustness stage: agrees")
    table = findings_table(found)
    assert table.header[-2:] == ["verdict", "why"]
    cells = next(r for r in table.rows if r[1] == fde.paper)
    assert cell_text(cells[3]) == "depends" and cells[4].text == fde.reason
    assert cells[4].more == fde.evidence
    # not assessed: the conclusion's own word, and the reason says the stage did not run
    assert cell_text(findings_table(plain).rows[0][3]) == "agrees"
    assert "robustness stage" in findings_table(plain).rows[0][4].text


def test_point_studies_reuse_the_nominal_cases_and_keep_the_reference():
    nominal = rb.point_study("pattern", rb.NOMINAL_POINT)
    band = rb.point_study("pattern", PENALTY_END)
    floor = rb.point_study("pattern", rb.FLOOR_POINT)
    from slipdamp.studies.builtin import builtin_study
    from slipdamp.studies.spec import study_from_dict

    quick = study_from_dict(builtin_study("pattern", quick=True, solver="reduced"))
    assert nominal.hashes() == quick.hashes()  # reproduce --quick's own cases are the nominal
    assert band.hashes()["pristine"] == quick.hashes()["pristine"]
    assert band.hashes()["transverse-20"] != quick.hashes()["transverse-20"]
    assert band.cases[1].config().contact.penalty_scale == 0.1
    assert floor.pristine.config().solver.newton_tolerance == rb.FLOOR_TOLERANCE
    assert rb.tolerance_ratio(nominal) == pytest.approx(30.0)
    assert rb.record_duration_s(nominal) == T_QUICK
    assert [p.name for p in rb.run_sets(quick=True)] == [
        "nominal", "penalty_scale=0.1", "elastic_slip_mm=0.001", "newton_tolerance=0.0001",
        "reduced_steps_per_sample=32"]
    assert len(rb.band(quick=False)) == 4
