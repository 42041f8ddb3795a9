"""Tables built once as data and rendered to HTML (the report) or Markdown (tables.md).

A :class:`Table` holds a header and rows of cells; a cell is text, a number
already formatted, a :class:`Mark` (yes / no / not available), a
:class:`Word` (a verdict linked to its glossary entry), a :class:`Detail`
(a sentence with more behind a click) or None (a dash).  The builders below
make the tables of a study's comparison; the report adds its own (Table 1,
findings, cases) from the same class.  Numbers that are not finite never
reach a cell (:func:`num` gives a dash).
"""

from __future__ import annotations

import html
import math
import re
from collections.abc import Callable
from dataclasses import dataclass, field

from ..analysis.run_analysis import PEAK_LABELS
from ..studies.compare import Comparison
from ..studies.findings import (
    AGREES,
    DEPENDS_ON,
    DIFFERS,
    INCOMPLETE_BAND,
    UNDECIDED,
    Finding,
)


@dataclass(frozen=True)
class Mark:
    """A yes / no / unknown cell, with the words it shows (``yes``, ``no``)."""

    value: bool | None
    yes: str = "yes"
    no: str = "no"


@dataclass(frozen=True)
class Word:
    """A one-word verdict, styled by ``css`` and linked to the glossary entry ``term``."""

    text: str
    css: str = ""
    term: str | None = None


@dataclass(frozen=True)
class Detail:
    """A sentence, with ``more`` behind a click (``label``) in HTML, after it in Markdown."""

    text: str
    more: str = ""
    label: str = "details"


Cell = str | Mark | Word | Detail | None
#: what a table's HTML passes its escaped text through (report/glossary.py Linker)
Linker = Callable[[str], str]


def _plain(text: str) -> str:
    return text


@dataclass(frozen=True)
class Table:
    """A titled table of text cells, with a note below it (what a dash means, units)."""

    title: str
    header: list[str]
    rows: list[list[Cell]] = field(default_factory=list)
    note: str = ""

    def to_markdown(self, level: int = 2) -> str:
        """The table under a Markdown heading of ``level``."""
        lines = [f"{'#' * level} {self.title}", ""]
        lines.append("| " + " | ".join(self.header) + " |")
        lines.append("|" + " --- |" * len(self.header))
        for r in self.rows:
            lines.append("| " + " | ".join(cell_text(c).replace("|", "\\|") for c in r) + " |")
        if self.note:
            lines += ["", self.note]
        return "\n".join(lines) + "\n"

    def to_html(self, level: int = 3, linker: Linker | None = None) -> str:
        """The table under an HTML heading of ``level`` (no heading for an empty title);
        ``linker`` links the defined terms of its text to the glossary."""
        lk = linker or _plain
        h = "".join(f"<th>{lk(html.escape(c))}</th>" for c in self.header)
        body = "".join(
            "<tr>" + "".join(f"<td{_align(c)}>{_html(c, lk)}</td>" for c in r) + "</tr>"
            for r in self.rows
        )
        head = f"<h{level}>{lk(html.escape(self.title))}</h{level}>" if self.title else ""
        note = f"<p class='note'>{lk(html.escape(self.note))}</p>" if self.note else ""
        return f"{head}<table><tr>{h}</tr>{body}</table>{note}"


def cell_text(c: Cell) -> str:
    """The plain text of a cell (a dash for None, the mark's word)."""
    if c is None:
        return "-"
    if isinstance(c, Mark):
        return "not available" if c.value is None else (c.yes if c.value else c.no)
    if isinstance(c, Word):
        return c.text
    if isinstance(c, Detail):
        return f"{c.text} ({c.label}: {c.more})" if c.more else c.text
    return c


#: a cell that is a number (with a unit, a percentage or a shift in parentheses), or a dash
_NUMBER = re.compile(r"^(?:[-+]?\d[\d.]*(?:e[-+]?\d+)? ?%?(?: \([-+]?[\d.]+ %\))?|-)$")


def _align(c: Cell) -> str:
    """Numbers and dashes right-aligned, text left."""
    return " class='n'" if c is None or (isinstance(c, str) and _NUMBER.match(c)) else ""


def _html(c: Cell, lk: Linker = _plain) -> str:
    if isinstance(c, Mark):
        cls = "na" if c.value is None else ("yes" if c.value else "no")
        return f'<span class="{cls}">{lk(html.escape(cell_text(c)))}</span>'
    if isinstance(c, Word):
        text = html.escape(c.text)
        if c.term is not None:
            text = f'<a class="term" href="#g-{c.term}">{text}</a>'
        return f'<span class="{c.css}">{text}</span>'
    if isinstance(c, Detail):
        more = ""
        if c.more:
            more = (f"<details><summary>{html.escape(c.label)}</summary>"
                    f"{html.escape(c.more)}</details>")
        return lk(html.escape(c.text)) + more
    return lk(html.escape(cell_text(c)))


def num(x: float | None, fmt: str = "{:.4g}", scale: float = 1.0) -> str | None:
    """``x * scale`` formatted; None (a dash) for a missing or non-finite value."""
    if x is None or not math.isfinite(x):
        return None
    out = fmt.format(x * scale)
    if out.startswith("-") and not any(d in "123456789" for d in out.split("e")[0]):
        out = ("+" if "+" in fmt else "") + out[1:]  # a value that rounds to zero: no "-0.000"
    return out


#: what a dash means in a table of a study
DASH = "A dash: no value (the peak was not found, or the record has none)."


def peak_table(c: Comparison) -> Table:
    """FRF peaks (Hz) of every case with their shift against the pristine beam."""
    rows = []
    for r in c.peaks:
        cells: list[Cell] = [r.case]
        for m in PEAK_LABELS:
            f, s = r.peaks_hz.get(m), r.shifts_pct.get(m)
            shift = "" if s is None or not math.isfinite(s) else f" ({s:+.2f} %)"
            cells.append(None if num(f) is None else f"{f:.2f}{shift}")
        rows.append(cells)
    return Table("FRF peaks (Hz) and their shift against the pristine beam",
                 ["case", *PEAK_LABELS], rows, DASH)


def separation_table(c: Comparison) -> Table:
    """Whether each mode family separates the damaged cases (the paper's Table 1): the
    largest peak difference of the family's modes against its separation threshold."""
    rows: list[list[Cell]] = []
    for fam, s in c.separation.items():
        thr = (s.max_difference_hz / s.ratio_to_threshold
               if s.mode is not None and s.ratio_to_threshold > 0 else None)
        rows.append([fam, Mark(s.separates), s.mode,
                     None if s.mode is None else f"{s.max_difference_hz:.2f}",
                     num(thr, "{:.3g}")])
    header = ["mode family", "separates the damaged cases", "by mode",
              "largest peak difference (Hz)", "separation threshold (Hz)"]
    return Table("Do the FRF peaks separate the damaged cases? (paper Table 1)", header, rows,
                 "A family separates the cases when the peaks of one of its modes differ by "
                 "more than the separation threshold. A dash: no mode of the family has "
                 "peaks in two damaged cases that differ.")


def dissipation_table(c: Comparison) -> Table:
    """FDE, AFDP, slip fraction, first slip, NSE, energy balance error and run time of
    every case."""
    header = ["case", "FDE (mJ)", "AFDP (mW)", "slip fraction", "first slip (s)", "NSE",
              "energy balance error", "run time (s)"]
    rows = [
        [
            m.case,
            num(m.fde_j, scale=1e3),
            num(m.afdp_w, scale=1e3),
            num(m.fraction_slip),
            num(m.slip_onset_s, "{:.3g}"),
            num(m.nse),
            num(m.energy_balance_error, "{:.3%}"),
            num(m.wall_time_s, "{:.0f}"),
        ]
        for m in c.metrics
    ]
    return Table("Dissipation", header, rows,
                 "A dash: no value (no slip, so no first slip; NSE of the pristine beam "
                 "itself; a figure the record does not hold).")


def eta_table(c: Comparison) -> Table:
    """The paper's harmonic dissipation index eta_n, n = 1..6, of every case."""
    n = max((len(m.eta_n or []) for m in c.metrics), default=6) or 6
    rows = [
        [m.case] + [num(m.eta_n[k], "{:.3g}") if m.eta_n and k < len(m.eta_n) else None
                    for k in range(n)]
        for m in c.metrics
    ]
    return Table("Friction work by harmonic: eta_n", ["case"] + [f"eta_{k + 1}" for k in range(n)],
                 rows, "eta_n: the friction work in the band around n times the B1 resonance "
                 "over SE_RMS. A dash: no value.")


def damping_table(c: Comparison) -> Table | None:
    """Per-mode damping (zeta, %) of B1, B2, B3, T1 at the sweep's crossings, with the
    material damping's share of each (%; the rest is friction's: analysis/modal_damping.py).
    None if no case has it."""
    if not any(m.modal_damping for m in c.metrics):
        return None
    rows = [
        [m.case] + _percent(m.modal_damping) + _percent(m.modal_material_share)
        for m in c.metrics
    ]
    header = (["case"] + [f"zeta {k} (%)" for k in PEAK_LABELS]
              + [f"material share {k} (%)" for k in PEAK_LABELS])
    return Table("Per-mode damping at the sweep's resonance crossings", header, rows,
                 "zeta: the damping ratio of each mode where the sweep crosses it; the "
                 "material share is the part of it the material damping does, the rest is "
                 "friction's and the contact's. A negative zeta: in that cycle the contact "
                 "passed energy into the mode. A dash: the mode was not crossed or not found.")


def _percent(values: dict[str, float] | None) -> list[Cell]:
    """Fractions (%) per mode of B1, B2, B3, T1 (damping ratios, shares); a dash where
    missing."""
    values = values or {}
    return [num(values.get(k), "{:.3g}", 100.0) for k in PEAK_LABELS]


#: a verdict word -> its css class in the report
VERDICT_CSS = {AGREES: "yes", DIFFERS: "no", UNDECIDED: "warn", DEPENDS_ON: "warn",
               INCOMPLETE_BAND: "warn"}


def findings_table(findings: list[Finding], title: str = "") -> Table:
    """The paper's findings beside ours: one verdict word (linked to its glossary entry)
    and the sentence of its reason, with the evidence per band point behind it
    (studies/robustness.py)."""
    header = ["study", "the paper finds", "our data shows", "verdict", "why"]
    rows: list[list[Cell]] = [
        [f.study, f.paper, f.ours,
         Word(f.verdict, VERDICT_CSS.get(f.verdict, ""), f.verdict or None),
         Detail(f.reason, f.evidence, "per band point")]
        for f in findings
    ]
    return Table(title, header, rows)


def study_tables(c: Comparison) -> list[Table]:
    """The tables of one study, in the order the report and tables.md show them."""
    tables = [peak_table(c), separation_table(c), dissipation_table(c), eta_table(c)]
    return tables + [t for t in (damping_table(c),) if t is not None]


def tables_markdown(c: Comparison) -> str:
    """DIR/tables.md of a study."""
    return f"# {c.title}\n\n" + "\n".join(t.to_markdown() for t in study_tables(c))
