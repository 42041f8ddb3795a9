"""The main job (``slipdamp reproduce``): the paper's results in one command.

1. the pristine beam's modes (paper Fig. 6) and its sweep FRF against them (Fig. 7);
2. the four studies of the paper (cof, pattern, position, size) and the
   elastic-slip study, all cases in one pool of workers (local processes, or
   a Dask cluster), each distinct case computed once in DIR/cases/<hash>/;
3. per study: comparison, tables and overlays in DIR/studies/<name>/;
4. the robustness stage (studies/robustness.py): the quick studies again at
   each point of the contact-parameter band and at a tighter Newton tolerance
   and a finer step (the resolution floors), in DIR/robustness/<point>/;
   every finding gets a verdict beside its agreement (DIR/findings.md);
5. the backbones of B1, B2, B3 and T1 of every debond case of the studies
   (jobs/backbones.py) in DIR/nlmodes/, with the damage-indicator view;
6. DIR/report.html: every figure and table, the model pictures, our Table 1,
   the paper's findings beside ours, the nonlinear modes, wall times, configs
   and versions.

``quick`` runs the same pipeline on coarse meshes and a 0.1-s sweep
(studies/builtin.py). A finished case is reused by a later invocation, so an
interrupted reproduction resumes with the same command.
"""

from __future__ import annotations

import json
import os
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path

from ..figures.schematic import plot_model
from ..io import write_json, write_text
from ..model import build_model
from ..modes.report import modal_analysis
from ..provenance import git_commit
from ..report import CaseInfo, NonlinearModes, ReportContext, Verification, write_report
from ..report.tables import findings_table
from ..studies import robustness as rb
from ..studies.builtin import ORDER, builtin_study
from ..studies.compare import Comparison
from ..studies.findings import Finding, all_checks, all_findings, table_1
from ..studies.spec import CaseSpec, Study, study_from_dict
from .backbones import CASES as BACKBONE_CASES
from .backbones import run_backbones
from .modes import write_modes
from .study import CaseStatus, finish_study, run_study

#: what the report says of the parameters the paper does not give
NOTES = (
    "Where the paper does not give a dimension or a contact parameter, slipdamp uses "
    "its documented defaults (docs/model.md, docs/contact.md): an elastic slip of 10 nm "
    "instead of the paper's 0.005 times the element length, with which nothing slips at a "
    "1-N load."
)
#: the reason of the findings' verdicts without the robustness stage
NO_ROBUSTNESS = ("The robustness stage did not run (--no-robustness): each verdict is the "
                 "conclusion at the nominal contact model, not checked against the resolution "
                 "floors or the contact-model band.")


def reproduce(
    out: Path,
    quick: bool = False,
    solver: str = "reduced",
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool = True,
    studies: tuple[str, ...] = ORDER,
    robustness: bool = True,
) -> dict:
    """Run the main job into ``out``; return the index written to DIR/reproduce.json.

    ``robustness``: run the robustness stage (the findings' verdicts across the band).
    """
    t0 = time.perf_counter()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    specs = {
        n: study_from_dict(builtin_study(n, quick=quick, solver=solver), name=n) for n in studies
    }
    statuses = _run_cases(out, specs, workers, scheduler, progress)
    comps, fig_dirs = _finish_studies(out, specs, statuses)
    robust = (
        _robustness(out, quick, solver, studies, comps, workers, scheduler, progress)
        if robustness
        else None
    )
    backbones = run_backbones(out, _debond_cases(specs), quick=quick,
                              progress=print if progress else None)
    ctx = _context(out, specs, statuses, comps, fig_dirs, quick, solver, time.perf_counter() - t0)
    ctx = replace(ctx, nonlinear_modes=NonlinearModes(backbones.table(), backbones.figure,
                                                      backbones.skipped))
    if robust is not None:
        ctx = replace(ctx, findings=robust.findings, robustness_note=robust.note)
    elif not robustness:
        ctx = replace(ctx, robustness_note=NO_ROBUSTNESS)
    report = write_report(out, ctx)
    notes = " ".join(n for n in (ctx.robustness_note, ctx.notes) if n)
    write_text(out / "findings.md", findings_table(ctx.findings, "Paper vs slipdamp").to_markdown()
               + f"\n{notes}\n")
    index = {
        "quick": quick,
        "solver": solver,
        "wall_time_s": time.perf_counter() - t0,
        "report": str(report.relative_to(out)),
        "studies": {n: f"studies/{n}/comparison.json" for n in comps},
        "cases": {
            s.label: {
                "hash": s.hash,
                "status": s.status,
                "wall_time_s": s.wall_time_s,
                "error": s.error,
            }
            for s in statuses.values()
        },
        "failed": [s.label for s in statuses.values() if s.status == "failed"],
        "backbones": {f"{r.case} {r.mode}": str(r.path.relative_to(out)) for r in backbones.rows},
        "findings": [asdict(f) for f in ctx.findings],
        "robustness": None if robust is None else robust.index,
        "table_1": {fam: {k: asdict(v) for k, v in cols.items()}
                    for fam, cols in ctx.table_1.items()},
    }
    write_json(out / "reproduce.json", index)
    return index


def _debond_cases(specs: dict[str, Study]) -> tuple[str, ...]:
    """The named debond cases (jobs/backbones.py CASES) the studies are built on."""
    used = {c.base for st in specs.values() for c in st.cases}
    return tuple(c for c in BACKBONE_CASES if c in used)


def _run_cases(out: Path, specs: dict[str, Study], workers, scheduler, progress,
               figures: bool = True):
    """Every distinct case of every study once, in one pool."""
    pool: dict[str, CaseSpec] = {}
    for n, st in specs.items():
        for c in st.all_cases():
            pool.setdefault(
                c.hash(), CaseSpec(f"{n}/{c.label}", c.base, c.overrides, c.base_config)
            )
    combined = Study("reproduce", "all cases", tuple(pool.values()), None)
    return run_study(combined, out / "runs", workers, scheduler, progress, cases_root=out,
                     figures=figures)


def _finish_studies(
    out: Path, specs: dict[str, Study], statuses: dict[str, CaseStatus], figures: bool = True
):
    """Per study: its study.json over the shared cases, its comparison and overlays."""
    by_hash = {s.hash: s for s in statuses.values()}
    comps: dict[str, Comparison] = {}
    fig_dirs: dict[str, Path] = {}
    for n, st in specs.items():
        sdir = out / "studies" / n
        sdir.mkdir(parents=True, exist_ok=True)
        cases = []
        for c in st.all_cases():
            s = by_hash[c.hash()]
            cases.append(
                {
                    "label": c.label,
                    "hash": s.hash,
                    "status": s.status,
                    "wall_time_s": s.wall_time_s,
                    "error": s.error,
                }
            )
        write_json(
            sdir / "study.json",
            {
                "cases_root": os.path.relpath(out, sdir),
                "name": st.name,
                "title": st.title,
                "parameter": st.parameter,
                "cases": cases,
            },
        )
        comp = finish_study(sdir, figures)
        if comp is not None:
            comps[n] = comp
            fig_dirs[n] = sdir / "figures"
    return comps, fig_dirs


@dataclass(frozen=True)
class _Robustness:
    """What the robustness stage gives the report and the index."""

    findings: list[Finding]
    note: str
    index: dict


def _robustness(out, quick, solver, studies, main, workers, scheduler, progress):
    """The quick studies at every run set of studies/robustness.py, each in
    DIR/robustness/<point>/ (cases/, studies/), resumable like the main cases; the
    nominal set of ``reproduce --quick`` (reduced solver) is the main run itself.  A study
    with a failed case at a point is left out there (its findings: "not run").  None
    without a study that findings rest on."""
    t0 = time.perf_counter()
    names = [n for n in rb.STUDIES if n in studies]
    if not names:
        return None
    comps: dict[rb.Point, dict[str, Comparison]] = {}
    failed: list[str] = []
    for point in rb.run_sets(quick):
        if point.role == rb.NOMINAL and quick and solver == "reduced":
            comps[point] = {n: main[n] for n in names if n in main}
            continue
        if progress:
            print(f"robustness: {point.name}", flush=True)
        specs = {n: rb.point_study(n, point) for n in names}
        root = out / "robustness" / point.name
        # the band points' cases feed the verdicts only: no figures of their own
        statuses = _run_cases(root, specs, workers, scheduler, progress, figures=False)
        point_comps, _ = _finish_studies(root, specs, statuses, figures=False)
        status = {s.hash: s.status for s in statuses.values()}
        bad = {n for n, st in specs.items()
               if any(status.get(c.hash()) == "failed" for c in st.all_cases())}
        failed += [f"{point.name}/{s.label}" for s in statuses.values() if s.status == "failed"]
        comps[point] = {n: c for n, c in point_comps.items() if n not in bad}
    nominal = comps[rb.NOMINAL_POINT]
    first = rb.point_study(names[0], rb.NOMINAL_POINT)
    res = rb.resolution(nominal, comps[rb.FLOOR_POINT], comps[rb.SPREAD_POINT],
                        rb.tolerance_ratio(first), rb.record_duration_s(first))
    band = rb.band(quick)
    findings = rb.assess(all_checks(main), nominal, {p: comps[p] for p in band}, res)
    index = {
        "band": [p.name for p in band],
        "run_sets": {p.name: p.role for p in rb.run_sets(quick)},
        "fde_floor_j": res.fde_floor_j,
        "below_floor": rb.below_floor(nominal, res),
        "spread": res.spread,
        "peak_resolution_duration_s": res.duration_s,
        "failed": failed,
        "wall_time_s": time.perf_counter() - t0,
    }
    return _Robustness(findings, rb.describe(res, band, nominal), index)


def _model_pictures(out: Path, specs: dict[str, Study]) -> dict[str, Path]:
    models: dict[str, Path] = {}
    mdir = out / "models"
    mdir.mkdir(exist_ok=True)
    for st in specs.values():
        for c in st.all_cases():
            name = c.base or "case"
            if name in models:
                continue
            cfg = c.config()
            path = mdir / f"{name}.png"
            plot_model(cfg, build_model(cfg), path=path, name=name)
            models[name] = path
    return models


def _verification(out: Path, specs: dict[str, Study]) -> Verification:
    """The pristine reference's modes and the peaks of its sweep (paper Figs 6, 7)."""
    ref_spec = next(st.pristine for st in specs.values() if st.pristine is not None)
    modal = modal_analysis(ref_spec.config())
    vdir = out / "verification"
    write_modes(modal, vdir)
    modes = {m["label"]: m["frequency_hz"] for m in modal.to_dict()["modes"]}
    figures = [("Pristine mode shapes (paper Fig. 6)", vdir / "mode_shapes.png")]
    peaks = {}
    case = out / "cases" / ref_spec.hash()
    if (case / "analysis.json").is_file():
        peaks = json.loads((case / "analysis.json").read_text())["frf_peaks_hz"]
        figures.append(("Pristine point FRF of the sweep (paper Fig. 7)",
                        case / "figures" / "frf.png"))
    return Verification(modes, peaks, [(c, p) for c, p in figures if p.is_file()])


def _context(out, specs, statuses, comps, fig_dirs, quick, solver, wall) -> ReportContext:
    """What the report needs: model pictures, verification, comparisons, findings, cases."""
    cases = []
    for s in statuses.values():
        config = out / "cases" / s.hash / "config.toml"
        toml = config.read_text() if config.is_file() else ""
        cases.append(CaseInfo(s.label, s.hash, s.status, s.wall_time_s, toml))
    n_done = sum(s.status in ("done", "skipped") for s in statuses.values())
    line = (
        f"{'Quick' if quick else 'Full'} reproduction with the {solver} solver: "
        f"{n_done} of {len(statuses)} "
        f"distinct cases finished, {wall / 60:.1f} min for this invocation."
    )
    if quick:
        line += (
            " Quick mode: coarse meshes and a 0.1-s sweep (5-2000 Hz), so numbers are "
            "not the paper's; run without --quick for the 2-s sweeps."
        )
    return ReportContext(
        summary_line=line,
        models=_model_pictures(out, specs),
        verification=_verification(out, specs),
        comparisons=comps,
        study_fig_dirs=fig_dirs,
        table_1=table_1(comps),
        findings=all_findings(comps),
        cases=cases,
        notes=NOTES,
        cpus=os.cpu_count(),
        git_commit=git_commit(),
    )
