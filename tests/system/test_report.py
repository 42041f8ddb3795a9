"""reproduce --quick on one study: report.html loads in headless Chromium, every image
decodes and has alt text, and the page a reader sees holds no Python value.

The pattern study is the smallest real input that fills every section of the
report: the models, the pristine verification, a study with its figures and
tables, Table 1, the findings, the nonlinear modes (QSMA backbones of its two
debond cases), the cases, the versions and the glossary.  The robustness
verdicts' wording is tested on synthetic band points in
tests/unit/test_report_text.py.
"""

import json
import shutil

import pytest
from helpers import leaked_values

from slipdamp.jobs.reproduce import reproduce
from slipdamp.studies.findings import VERDICTS

pytestmark = pytest.mark.slow

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.fixture(scope="module")
def quick_pattern(tmp_path_factory):
    out = tmp_path_factory.mktemp("repro")
    # the robustness stage (12 more cases) is left out here; tests/unit/test_robustness.py
    index = reproduce(out, quick=True, studies=("pattern",), workers=2, progress=False,
                      robustness=False)
    return out, index


def test_reproduce_writes_report_and_findings(quick_pattern):
    out, index = quick_pattern
    assert index["failed"] == []
    assert (out / "studies" / "pattern" / "comparison.json").is_file()
    comp = json.loads((out / "studies" / "pattern" / "comparison.json").read_text())
    assert {m["case"] for m in comp["metrics"]} == {"longitudinal-20", "transverse-20", "pristine"}
    assert any(r["study"] == "pattern" for r in index["findings"])
    assert set(index["table_1"]["torsion"]) == {"size", "pattern", "position"}
    html = (out / "report.html").read_text()
    for section in ("Models", "Paper vs slipdamp", "Table 1", "Versions", "pattern"):
        assert section in html
    assert "http://" not in html and "https://" not in html  # self-contained
    assert "<th>verdict</th><th>why</th>" in html and "id='glossary'" in html
    assert index["robustness"] is None and "| verdict | why |" in (out / "findings.md").read_text()
    # without the robustness stage each verdict is the conclusion's, and the reason says so
    assert all(f["verdict"] in VERDICTS and f["reason"].endswith(".") for f in index["findings"])


@pytest.mark.skipif(CHROMIUM is None, reason="chromium not installed (.ci/run installs it)")
def test_report_loads_in_headless_chromium(quick_pattern):
    playwright = pytest.importorskip("playwright.sync_api")
    out, _ = quick_pattern
    errors: list[str] = []
    with playwright.sync_playwright() as p:
        browser = p.chromium.launch(
            executable_path=CHROMIUM,
            args=[
                "--no-sandbox",
                "--disable-gpu",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                "--no-first-run",
            ],
        )
        page = browser.new_page()
        page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
        page.on("pageerror", lambda e: errors.append(str(e)))
        page.goto((out / "report.html").as_uri(), wait_until="load")
        images = page.evaluate(
            "Array.from(document.images).map(i => ({alt: i.alt, ok: i.complete && "
            "i.naturalWidth > 0, caption: !!i.closest('figure')?.querySelector('figcaption')}))"
        )
        text = page.evaluate("document.body.innerText")
        broken = page.evaluate(
            "Array.from(document.querySelectorAll('a[href^=\"#\"]'))"
            ".map(a => a.getAttribute('href').slice(1))"
            ".filter(id => !document.getElementById(id))"
        )
        verdicts = page.evaluate(
            "Array.from(document.querySelectorAll('#findings ~ table')).slice(0, 1)"
            ".flatMap(t => Array.from(t.rows).slice(1).map(r => r.cells[3].innerText.trim()))"
        )
        title = page.title()
        browser.close()
    assert title == "slipdamp reproduction"
    comp = json.loads((out / "studies" / "pattern" / "comparison.json").read_text())
    study_pngs = [f for f in comp["figures"] if f.endswith(".png")]
    # 3 models, 2 verification figures, the study's figures, the damage-indicator view
    assert len(images) == 3 + 2 + len(study_pngs) + 1
    assert all(i["ok"] for i in images)
    assert all(len(i["alt"]) > 10 and i["caption"] for i in images), images
    assert len({i["alt"] for i in images}) == len(images)  # each figure told apart
    assert leaked_values(text) == []
    assert "tolerance-made" not in text and "None:" not in text
    assert broken == []
    assert verdicts and set(verdicts) <= set(VERDICTS)
    assert errors == []
