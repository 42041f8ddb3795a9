"""The main job (``slipdamp reproduce``): the paper's results in one command.

1. the pristine beam's modes (paper Fig. 6) and its sweep FRF against them (Fig. 7);
2. the four studies of the paper (cof, pattern, position, size) and the
   elastic-slip study, all cases in one pool of workers (local processes, or
   a Dask cluster), each distinct case computed once in DIR/cases/<hash>/;
3. per study: comparison, tables and overlays in DIR/studies/<name>/;
4. DIR/report.html: every figure and table, the model pictures, our Table 1,
   the paper's findings beside ours, wall times, configs and versions.

``quick`` runs the same pipeline on coarse meshes and a 0.1-s sweep
(studies/builtin.py). A finished case is reused by a later invocation, so an
interrupted reproduction resumes with the same command.
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

from .io import write_json
from .provenance import git_commit
from .studies.builtin import ORDER, builtin_study
from .studies.findings import all_findings, table_1
from .studies.job import finish_study
from .studies.runner import run_study
from .studies.spec import CaseSpec, Study, study_from_dict


def reproduce(
    out: Path,
    quick: bool = False,
    solver: str = "reduced",
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool = True,
    studies: tuple[str, ...] = ORDER,
) -> dict:
    """Run the main job into ``out``; return the index written to DIR/reproduce.json."""
    t0 = time.perf_counter()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    specs = {
        n: study_from_dict(builtin_study(n, quick=quick, solver=solver), name=n) for n in studies
    }

    # every distinct case once, in one pool
    pool: dict[str, CaseSpec] = {}
    for n, st in specs.items():
        for c in st.all_cases():
            pool.setdefault(
                c.hash(), CaseSpec(f"{n}/{c.label}", c.base, c.overrides, c.base_config)
            )
    combined = Study("reproduce", "all cases", tuple(pool.values()), None)
    statuses = run_study(combined, out / "runs", workers, scheduler, progress, cases_root=out)
    by_hash = {s.hash: s for s in statuses.values()}

    comps: dict[str, dict] = {}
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
        comp = finish_study(sdir)
        if comp is not None:
            comps[n] = comp
            fig_dirs[n] = sdir / "figures"

    ctx = _context(out, specs, statuses, comps, fig_dirs, quick, solver, time.perf_counter() - t0)
    from .report import write_report

    report = write_report(out, ctx)
    failed = [s for s in statuses.values() if s.status == "failed"]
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
        "failed": [s.label for s in failed],
        "findings": ctx["findings"],
        "table_1": ctx["table_1"],
    }
    write_json(out / "reproduce.json", index)
    return index


def _context(out, specs, statuses, comps, fig_dirs, quick, solver, wall) -> dict:
    """What the report needs: model pictures, verification, comparisons, findings, cases."""
    from .figures.schematic import plot_model
    from .model import build_model
    from .modes.job import modal_analysis, write_modes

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

    # pristine verification: modes of the reference model and the peaks of its sweep
    ref_spec = next(st.pristine for st in specs.values() if st.pristine is not None)
    ref_hash = ref_spec.hash()
    modal = modal_analysis(ref_spec.config())
    vdir = out / "verification"
    write_modes(modal, vdir)
    modes = {m["label"]: m["frequency_hz"] for m in modal.to_dict()["modes"]}
    peaks = {}
    vfigs = [("Pristine mode shapes (paper Fig. 6)", vdir / "mode_shapes.png")]
    a_path = out / "cases" / ref_hash / "analysis.json"
    if a_path.is_file():
        peaks = json.loads(a_path.read_text())["frf_peaks_hz"]
        vfigs.append(
            (
                "Pristine point FRF of the sweep (paper Fig. 7)",
                out / "cases" / ref_hash / "figures" / "frf.png",
            )
        )
    cases = []
    for s in statuses.values():
        d = out / "cases" / s.hash
        cases.append(
            {
                "label": s.label,
                "hash": s.hash,
                "status": s.status,
                "wall_time_s": s.wall_time_s,
                "config_toml": (d / "config.toml").read_text()
                if (d / "config.toml").is_file()
                else "",
            }
        )
    n_done = sum(s.status in ("done", "skipped") for s in statuses.values())
    line = (
        f"{'Quick' if quick else 'Full'} reproduction, solver {solver}: "
        f"{n_done} of {len(statuses)} "
        f"distinct cases finished, {wall / 60:.1f} min for this invocation."
    )
    if quick:
        line += (
            " Quick mode: coarse meshes and a 0.1-s sweep (5-2000 Hz), so numbers are "
            "not the paper's; run without --quick for the 2-s sweeps."
        )
    return {
        "summary_line": line,
        "models": models,
        "verification": {"modes": modes, "peaks": peaks},
        "verification_figures": [(c, p) for c, p in vfigs if p.is_file()],
        "comparisons": comps,
        "study_fig_dirs": fig_dirs,
        "table_1": table_1(comps),
        "findings": all_findings(comps),
        "cases": cases,
        "cpus": os.cpu_count(),
        "git_commit": git_commit(),
        "notes": "Where the paper does not give a dimension or a contact parameter, slipdamp uses "
        "the documented defaults of DESIGN.md section 2 and docs/contact.md (elastic slip "
        "10 nm instead of the paper's 0.005 x element length, which never slips at 1 N).",
    }
