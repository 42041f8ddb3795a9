"""The report's text (report/html.py, tables.py, glossary.py) on a synthetic reproduction.

A pattern study built by hand, with the awkward values a real run can produce
(a NaN NSE, an eta_n entry that is NaN, a peak not found, a family with no
second peak, an AFDP of zero, a case without run time), and findings whose
robustness verdicts cover every word (agrees, differs, undecided, depends,
incomplete) from the verdict rules of studies/robustness.py.  The page must
show none of Python's values (None, nan, inf), one verdict word per finding
with a sentence of reason, alt text and a caption on every figure, and every
link must land on a glossary entry that exists.
"""

from __future__ import annotations

import re
from html.parser import HTMLParser
from pathlib import Path

import pytest
from helpers import leaked_values

from slipdamp.report import (
    CaseInfo,
    NonlinearModes,
    ReportContext,
    Table,
    Verification,
    write_report,
)
from slipdamp.report.glossary import BY_KEY, TERMS, Linker
from slipdamp.report.tables import findings_table, num, tables_markdown
from slipdamp.studies import robustness as rb
from slipdamp.studies.compare import Comparison, MetricRow, PeakRow, Separation
from slipdamp.studies.findings import VERDICTS, all_checks, all_findings, table_1

PENALTY_END = rb.Point(rb.PENALTY, 0.1, rb.BAND)
SLIP_END = rb.Point(rb.ELASTIC_SLIP, 1e-3, rb.BAND)
# a 1x1 PNG: the report embeds whatever the figures stage drew
PNG = bytes.fromhex(
    "89504e470d0a1a0a0000000d49484452000000010000000108060000001f15c489"
    "0000000d49444154789c6360000002000001e221bc330000000049454e44ae426082"
)


def row(case, fde, nse=1.0, onset=0.01, eta=None, wall=3.0) -> MetricRow:
    return MetricRow(case, fde, None if fde is None else fde / 0.1, 0.0, 0.2, eta, 54.0, 1e-4,
                     wall, onset, nse, {"B2": 0.004, "T1": -0.0003}, {"B2": 0.5})


def pattern(fde_tr, fde_lo, onset_lo=0.05, nse_tr=0.95) -> Comparison:
    rows = [
        row("longitudinal-20", fde_lo, 1.0, onset_lo, [1e-3, float("nan"), 0, 0, 0, 0]),
        row("transverse-20", fde_tr, nse_tr, 0.006, [2.0, 0.02, 0.01, 0, 0, 0], wall=None),
        row("pristine", 0.0, float("nan"), None, [0.0] * 6),
    ]
    peaks = [
        PeakRow("pristine", {"B1": 54.0, "B2": 338.0, "B3": 950.0, "T1": 960.0}, {}),
        PeakRow("longitudinal-20", {"B1": 54.0, "B2": 338.0, "B3": None, "T1": 958.0},
                {"B1": 0.0, "B2": 0.0, "B3": None, "T1": -0.2}),
        PeakRow("transverse-20", {"B1": 53.8, "B2": 337.6, "B3": 890.0, "T1": 880.0},
                {"B1": -0.4, "B2": -0.1, "B3": -6.3, "T1": -8.3}),
    ]
    separation = {"bending": Separation(False, "B2", 0.4, 0.02),
                  "torsion": Separation(False, None, 0.0, 0.0)}
    return Comparison("pattern", "Debond pattern", None, "pristine", peaks, separation, rows,
                      ["pattern_frf.png", "pattern_new_view.png", "pattern_frf.svg"])


def findings():
    """Every verdict word, from the verdict rules on hand-made band points."""
    nominal = {"pattern": pattern(7.7e-6, 4.7e-9)}
    floors = {"longitudinal-20": 0.0, "transverse-20": 1e-9, "pristine": 0.0}
    spread = {rb.FDE: 0.01, rb.SLIP: 0.01, rb.NSE: 1e-4, rb.ONSET: 0.01}
    res = rb.Resolution({"pattern": floors}, spread, 0.1)
    band = {
        # FDE holds; the onset cannot be told (no slip); NSE flips
        PENALTY_END: {"pattern": pattern(1e-5, 6e-9, None, 1.01)},
        SLIP_END: {"pattern": pattern(8e-6, 4e-9)},
    }
    found = rb.assess(all_checks(nominal), nominal, band, res)
    # a band point that failed: incomplete
    failed = rb.assess(all_checks(nominal), nominal, {**band, SLIP_END: {}}, res)
    # transverse-20's FDE all floor: undecided
    floored = rb.Resolution({"pattern": {**floors, "transverse-20": 8e-6}}, spread, 0.1)
    undecided = rb.assess(all_checks(nominal), nominal, band, floored)
    found += [failed[0], undecided[0]]
    return found, {f.verdict for f in found}


def context(tmp_path: Path) -> ReportContext:
    fig_dir = tmp_path / "figures"
    fig_dir.mkdir()
    for name in ("pattern_frf.png", "pattern_new_view.png"):
        (fig_dir / name).write_bytes(PNG)
    (tmp_path / "model.png").write_bytes(PNG)
    comp = pattern(7.7e-6, 4.7e-9)
    found, _ = findings()
    nm = NonlinearModes(Table("Nonlinear modes", ["case", "mode", "stuck (Hz)"],
                              [["transverse-20", "B1", "54.12"]]), None,
                        ["size-5 B3: no such stuck mode below 2000 Hz"])
    return ReportContext(
        summary_line="Quick reproduction with the reduced solver.",
        models={"transverse-20": tmp_path / "model.png"},
        verification=Verification({"B1": 54.1, "B2": 338.2, "B3": 951.0, "T1": 956.0},
                                  {"B1": 54.0, "B2": 338.0}, []),
        comparisons={"pattern": comp},
        study_fig_dirs={"pattern": fig_dir},
        table_1=table_1({"pattern": comp}),
        findings=found,
        cases=[CaseInfo("pattern/pristine", "abc123", "skipped", None, "[contact]\nmu = 0.3\n")],
        notes="Where the paper does not give a contact parameter, slipdamp uses its defaults.",
        robustness_note="How the verdicts are reached: see the glossary.",
        cpus=None,
        nonlinear_modes=nm,
    )


class _Page(HTMLParser):
    """The visible text of a page (no style, no attribute values), its images, links and
    ids, and the cells of the findings table."""

    def __init__(self):
        super().__init__()
        self.text: list[str] = []
        self.images: list[dict] = []
        self.hrefs: list[str] = []
        self.ids: set[str] = set()
        self.captions = 0
        self._skip = 0

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            self.ids.add(a["id"])
        if tag in ("style", "script"):
            self._skip += 1
        if tag == "img":
            self.images.append(a)
        if tag == "a" and "href" in a:
            self.hrefs.append(a["href"])
        if tag == "figcaption":
            self.captions += 1

    def handle_endtag(self, tag):
        if tag in ("style", "script"):
            self._skip -= 1

    def handle_data(self, data):
        if not self._skip:
            self.text.append(data)


def page(tmp_path) -> tuple[_Page, str]:
    path = write_report(tmp_path, context(tmp_path))
    html = path.read_text()
    p = _Page()
    p.feed(html)
    return p, html


def test_the_synthetic_findings_cover_every_verdict():
    found, words = findings()
    assert {"agrees", "undecided", "depends", "incomplete"} <= words
    for f in found:
        assert f.verdict in VERDICTS
        assert f.reason[0].isupper() and f.reason.endswith("."), f.reason


def test_report_shows_no_python_values(tmp_path):
    p, _ = page(tmp_path)
    text = " ".join(p.text)
    assert leaked_values(text) == []
    # the jargon the text used to carry, and the pairs of verdicts
    assert "tolerance-made" not in text and "agrees / " not in text and " / paper" not in text
    assert "None:" not in text
    # the family with no second peak says so in words (Table 1 finding)
    assert "no T1 peak found in two damaged cases" in text or "T1 peaks of the damaged" in text


def test_every_finding_has_one_verdict_word_and_a_sentence(tmp_path):
    found, _ = findings()
    table = findings_table(found)
    assert table.header == ["study", "the paper finds", "our data shows", "verdict", "why"]
    _, html = page(tmp_path)
    cells = re.findall(r'<a class="term" href="#g-(\w+)">(\w+)</a></span></td><td>', html)
    assert len(cells) == len(found)
    assert all(key == word and word in VERDICTS for key, word in cells)
    # the reasons name the point and the number that decide the verdict, in words
    depends = next(f for f in found if f.verdict == "depends")
    assert "normal penalty 0.1 E/h" in depends.reason
    incomplete = next(f for f in found if f.verdict == "incomplete")
    assert "elastic slip 1 µm has no result" in incomplete.reason
    # and without the robustness stage the verdict is the conclusion's, and says so
    plain = all_findings({"pattern": pattern(7.7e-6, 4.7e-9)})
    assert {f.verdict for f in plain} <= {"agrees", "differs", "undecided"}
    assert all("did not run" in f.reason or "cannot tell" in f.reason for f in plain)


def test_every_figure_has_alt_text_and_a_caption(tmp_path):
    p, _ = page(tmp_path)
    # the model and both study PNGs (the SVG is not embedded)
    assert len(p.images) == 3 and p.captions == 3
    alts = [i.get("alt", "") for i in p.images]
    assert all(len(a) > 10 for a in alts), alts
    assert "Debond pattern: point FRF of the cases (receptance at the load point)" in alts
    assert "Debond pattern: new view" in alts  # a figure without a caption: named by its file


def test_links_land_on_glossary_entries_and_terms_are_linked(tmp_path):
    p, html = page(tmp_path)
    targets = {h[1:] for h in p.hrefs if h.startswith("#")}
    assert targets <= p.ids
    assert {t.anchor for t in TERMS} <= p.ids
    # every term the body text uses is linked at least once
    linked = {t for t in targets if t.startswith("g-")}
    for key in ("fde", "afdp", "nse", "eta", "zeta", "backbone", "separation", "agrees",
                "depends", "undecided", "incomplete", "modes", "frf"):
        assert BY_KEY[key].anchor in linked, key


def test_linker_links_each_term_once_per_section():
    lk = Linker()
    once = lk("FDE and FDE floor; FDE again; eta_1 and |eta_n|; zeta, not eta")
    assert once.count('href="#g-fde"') == 1 and once.count('href="#g-floor"') == 1
    assert once.count('href="#g-eta"') == 1 and once.count('href="#g-zeta"') == 1
    assert lk.section()("FDE").count("href") == 1  # the next section links it again
    assert Linker()("size-5 stays, mu=0.3 links").count("href") == 1


def test_study_tables_have_indexed_columns_and_notes():
    md = tables_markdown(pattern(7.7e-6, 0.0))
    assert "| case | eta_1 | eta_2 | eta_3 | eta_4 | eta_5 | eta_6 |" in md
    assert "zeta T1 (%)" in md and "-0.03" in md  # negative damping kept, and explained
    assert "passed energy into the mode" in md
    assert leaked_values(md) == []


@pytest.mark.parametrize("value, expected", [(1e-3, "elastic slip 1 µm"),
                                             (1e-4, "elastic slip 100 nm")])
def test_band_points_in_words(value, expected):
    assert rb.Point(rb.ELASTIC_SLIP, value, rb.BAND).label == expected
    assert rb.Point(rb.PENALTY, 0.1, rb.BAND).label == "normal penalty 0.1 E/h"


def test_numbers_never_show_minus_zero_or_non_finite_values():
    assert num(-1e-7, "{:+.3f}") == "+0.000" and num(-1e-7, "{:.3f}") == "0.000"
    assert num(-0.0012, "{:+.3f}") == "-0.001" and num(-2e-9, "{:.3g}") == "-2e-09"
    assert num(float("nan")) is None and num(float("inf")) is None and num(None) is None
