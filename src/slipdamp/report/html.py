"""DIR/report.html: one page, every figure embedded (base64 PNG), no network needed.

Sections: the models of every case, the pristine verification (modes, Fig. 6;
FRF against the eigen-frequencies, Fig. 7), one section per study (figures,
peak table, separation, dissipation, eta_n and per-mode damping tables), our
Table 1 beside the paper's, the paper-vs-slipdamp findings (one verdict word
each, with the sentence of its reason), the nonlinear modes, run times,
configs, versions and a glossary.  Every table is a :class:`~.tables.Table`,
the same the study's tables.md renders.  Every figure has alt text and a
caption; the first appearance of each defined term in a section links to its
glossary entry (glossary.py).
"""

from __future__ import annotations

import base64
import html
import platform
from dataclasses import dataclass, field
from pathlib import Path

from .._version import __version__
from ..analysis.run_analysis import PEAK_LABELS
from ..io import write_text
from ..provenance import versions
from ..studies.compare import Comparison
from ..studies.findings import Finding, Table1Cell
from .glossary import Linker, glossary_html
from .tables import Mark, Table, findings_table, num, study_tables

CSS = """
body{font-family:DejaVu Sans,Arial,sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;
color:#222;line-height:1.45}
h1{font-size:1.6em}
h2{font-size:1.3em;border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}
h3{font-size:1.1em}img{max-width:100%;height:auto;display:block;margin:.6em 0}
table{border-collapse:collapse;margin:.8em 0;font-size:.9em}
td,th{border:1px solid #bbb;padding:.25em .5em;text-align:left;vertical-align:top}
th{background:#f0f0f0}td.n{text-align:right;white-space:nowrap}
.yes{color:#1a7f37;font-weight:bold}.no{color:#b3261e;font-weight:bold}.na{color:#777}
.warn{color:#9a6700;font-weight:bold}figure{margin:1em 0}
figcaption{font-size:.9em;color:#444}pre{background:#f7f7f7;padding:.6em;overflow-x:auto;font-size:.8em}
.grid{display:grid;grid-template-columns:repeat(auto-fill,minmax(320px,1fr));gap:.6em}
a.term{color:inherit;text-decoration:underline dotted}p.note{font-size:.85em;color:#555}
dl.glossary dt{font-weight:bold;margin-top:.5em}dl.glossary dd{margin-left:1.5em}
details summary{cursor:pointer;color:#555;font-size:.9em}nav{font-size:.9em}
"""

#: a study figure's name (after ``<study>_``) -> its caption; others are named by their file
FIGURE_CAPTIONS = {
    "displacement": "displacement at the load point against time, one panel per case",
    "frf": "point FRF of the cases (receptance at the load point)",
    "fde": "FDE against time, every case",
    "eta_nse": "eta_n of each damaged case by harmonic, and NSE",
    "modal_damping": "per-mode damping ratio (zeta) at the sweep's resonance crossings",
    "afdp": "AFDP against the study's parameter",
    "loops": "hysteresis loops of the debond region (friction force against slip) per "
             "harmonic n",
}

#: a case status -> what the report says
STATUS_WORDS = {"done": "computed", "skipped": "reused from an earlier run", "failed": "failed"}

#: the sections of the page, for its table of contents
SECTIONS = (("models", "Models"), ("verification", "Pristine beam"), ("studies", "Studies"),
            ("table1", "Table 1"), ("findings", "Paper vs slipdamp"),
            ("nlmodes", "Nonlinear modes"), ("runs", "Cases"), ("versions", "Versions"),
            ("glossary", "Glossary"))


@dataclass(frozen=True)
class CaseInfo:
    """One distinct case of the reproduction."""

    label: str
    hash: str
    status: str
    wall_time_s: float | None
    config_toml: str


@dataclass(frozen=True)
class Verification:
    """The pristine beam: its eigen-frequencies, its sweep's FRF peaks, their figures."""

    modes: dict[str, float]
    peaks: dict[str, float]
    figures: list[tuple[str, Path]] = field(default_factory=list)


@dataclass(frozen=True)
class NonlinearModes:
    """The backbone stage: its table, the damage-indicator figure, what was left out."""

    table: Table
    figure: Path | None
    skipped: list[str] = field(default_factory=list)


@dataclass(frozen=True)
class ReportContext:
    """Everything the report shows."""

    summary_line: str
    models: dict[str, Path]  #: case name -> model picture (PNG)
    verification: Verification
    comparisons: dict[str, Comparison]
    study_fig_dirs: dict[str, Path]
    table_1: dict[str, dict[str, Table1Cell]]
    findings: list[Finding]
    cases: list[CaseInfo]
    notes: str = ""
    #: how the robustness verdicts are reached (studies/robustness.py describe); "" without
    robustness_note: str = ""
    cpus: int | None = None
    git_commit: str | None = None
    nonlinear_modes: NonlinearModes | None = None


def _img(path: Path, caption: str, lk: Linker | None = None) -> str:
    """A figure embedded as base64 PNG: ``caption`` is its alt text and (linked) caption."""
    data = base64.b64encode(Path(path).read_bytes()).decode()
    cap = html.escape(caption)
    img = f'<img alt="{cap}" src="data:image/png;base64,{data}">'
    return f"<figure>{img}<figcaption>{lk(cap) if lk else cap}</figcaption></figure>"


def _p(text: str, lk: Linker) -> str:
    return f"<p>{lk(html.escape(text))}</p>"


def figure_caption(study_name: str, file_name: str) -> str:
    """The caption of a study figure ``<study>_<what>.png``: :data:`FIGURE_CAPTIONS`, or
    its name in words."""
    stem = Path(file_name).stem
    what = stem[len(study_name) + 1:] if stem.startswith(f"{study_name}_") else stem
    return FIGURE_CAPTIONS.get(what, what.replace("_", " "))


def _models(ctx: ReportContext, lk: Linker) -> list[str]:
    parts = ["<h2 id='models'>Models</h2>",
             _p("The finite-element model of each case the studies use: its layers, mesh, "
                "debonded region, clamp and load point.", lk),
             "<div class='grid'>"]
    parts += [_img(path, f"Model of the {name} case", lk) for name, path in ctx.models.items()]
    return parts + ["</div>"]


def _verification(ctx: ReportContext, lk: Linker) -> list[str]:
    v = ctx.verification
    parts = ["<h2 id='verification'>Pristine beam: modes and FRF (paper Figs 6, 7)</h2>"]
    parts += [_img(path, cap, lk) for cap, path in v.figures]
    rows = []
    for m in PEAK_LABELS:
        if m not in v.modes:
            continue
        p = num(v.peaks.get(m))
        diff = None if p is None else f"{100 * (v.peaks[m] / v.modes[m] - 1):+.3f} %"
        rows.append([m, f"{v.modes[m]:.2f}", num(v.peaks.get(m), "{:.2f}"), diff])
    header = ["mode", "eigen-frequency (Hz)", "FRF peak of the sweep (Hz)",
              "peak against eigen-frequency"]
    parts.append(Table("", header, rows, "The FRF peaks of the linear pristine beam's sweep "
                       "against its eigen-frequencies: their difference is the frequency error "
                       "of a swept-sine test of this length and rate. A dash: peak not "
                       "found.").to_html(linker=lk))
    return parts


def _study(name: str, comp: Comparison, fig_dir: Path, lk: Linker) -> list[str]:
    parts = [f'<h2 id="{name}">Study: {html.escape(comp.title)}</h2>']
    for fig in comp.figures:
        if fig.endswith(".png") and (fig_dir / fig).is_file():
            parts.append(_img(fig_dir / fig, f"{comp.title}: {figure_caption(name, fig)}", lk))
    return parts + [t.to_html(linker=lk) for t in study_tables(comp)]


def _separates(v: bool | None) -> str:
    return "not run" if v is None else ("separates" if v else "does not separate")


def _table_1(ctx: ReportContext, lk: Linker) -> list[str]:
    header = ["mode family", "debond size", "debond pattern", "layup (position)"]
    rows = []
    for fam, cols in ctx.table_1.items():
        cells = []
        for study in ("size", "pattern", "position"):
            c = cols[study]
            if c.ours is None:
                cells.append(f"not run (the paper: {_separates(c.paper)})")
                continue
            same = c.ours == c.paper
            cells.append(Mark(same, yes=f"{_separates(c.ours)}, as in the paper",
                              no=f"{_separates(c.ours)}; the paper: {_separates(c.paper)}"))
        rows.append([fam, *cells])
    return [
        "<h2 id='table1'>Table 1 from our data: which modes separate which configurations</h2>",
        Table("", header, rows, "Green: our data and the paper's Table 1 agree; red: they "
              "differ. A family separates a study's cases when one of its modes' FRF peaks "
              "differ by more than the separation threshold.").to_html(linker=lk),
    ]


def _findings(ctx: ReportContext, lk: Linker) -> list[str]:
    intro = ("Each finding of the paper beside what our data shows, with one verdict: "
             "agrees, differs, undecided, depends or incomplete (the glossary defines each), "
             "and the sentence that gives its reason. Behind 'per band point': the "
             "conclusion and numbers at each point of the contact-model band.")
    parts = ["<h2 id='findings'>Paper vs slipdamp</h2>", _p(intro, lk),
             findings_table(ctx.findings).to_html(linker=lk)]
    parts += [_p(n, lk) for n in (ctx.robustness_note, ctx.notes) if n]
    return parts


def _nonlinear_modes(ctx: ReportContext, lk: Linker) -> list[str]:
    nm = ctx.nonlinear_modes
    if nm is None:
        return []
    parts = [
        "<h2 id='nlmodes'>Nonlinear modes: friction damping against amplitude</h2>",
        _p("Backbones of B1, B2, B3 and T1 of every debond case, with the interface held "
           "shut by a clamping pressure (docs/nonlinear.md). The figure is the "
           "damage-indicator view: how much damping friction at the debond adds to each "
           "mode against how far the debond shifts its frequency between the stuck and "
           "open limits.", lk),
    ]
    if nm.figure is not None and Path(nm.figure).is_file():
        parts.append(_img(nm.figure, "Largest damping ratio of each mode against its "
                                     "stuck-open frequency shift, one point per debond case",
                          lk))
    parts.append(nm.table.to_html(linker=lk))
    if nm.skipped:
        items = "".join(f"<li>{lk(html.escape(s))}</li>" for s in nm.skipped)
        parts.append(f"<p>Not traced:</p><ul>{items}</ul>")
    return parts


def _cases(ctx: ReportContext, lk: Linker) -> list[str]:
    rows = [[c.label, c.hash, STATUS_WORDS.get(c.status, c.status),
             num(c.wall_time_s, "{:.0f}")] for c in ctx.cases]
    parts = [
        "<h2 id='runs'>Cases, run times, configurations</h2>",
        Table("", ["case", "folder (cases/)", "status", "run time (s)"], rows,
              "Each distinct case is computed once, in its folder under cases/, and reused "
              "by every study and later invocation that needs it. A dash: no run time "
              "recorded.").to_html(linker=lk),
    ]
    for c in ctx.cases:
        parts.append(
            f"<details><summary>{html.escape(c.label)} ({c.hash})</summary>"
            f"<pre>{html.escape(c.config_toml)}</pre></details>"
        )
    return parts


def _versions(ctx: ReportContext) -> list[str]:
    rows = [["slipdamp", __version__]] + [[k, v or "-"] for k, v in versions().items()]
    rows.append(["machine", f"{platform.machine()}, {ctx.cpus or 'unknown number of'} cores"])
    if ctx.git_commit:
        rows.append(["git commit", ctx.git_commit])
    return ["<h2 id='versions'>Versions</h2>", Table("", ["", "version"], rows).to_html()]


def _contents(ctx: ReportContext) -> str:
    skip = set() if ctx.nonlinear_modes is not None else {"nlmodes"}
    links = []
    for key, title in SECTIONS:
        if key in skip:
            continue
        if key == "studies":
            links += [f"<a href='#{n}'>{html.escape(c.title)}</a>"
                      for n, c in ctx.comparisons.items()]
            continue
        links.append(f"<a href='#{key}'>{title}</a>")
    return f"<nav>Contents: {' · '.join(links)}</nav>"


def write_report(out: Path, ctx: ReportContext) -> Path:
    """Write DIR/report.html from the reproduction's context."""
    lk = Linker()
    parts = [
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>",
        "<title>slipdamp reproduction</title>",
        f"<style>{CSS}</style></head><body>",
        "<h1>Friction-induced dissipation in debonded beams: reproduction with slipdamp</h1>",
        _p(ctx.summary_line, lk),
        _contents(ctx),
    ]
    parts += _models(ctx, lk.section()) + _verification(ctx, lk.section())
    for name, comp in ctx.comparisons.items():
        parts += _study(name, comp, ctx.study_fig_dirs[name], lk.section())
    parts += _table_1(ctx, lk.section()) + _findings(ctx, lk.section())
    parts += _nonlinear_modes(ctx, lk.section()) + _cases(ctx, lk.section())
    parts += _versions(ctx) + [glossary_html()]
    parts.append("</body></html>")
    path = Path(out) / "report.html"
    write_text(path, "\n".join(parts))
    return path
