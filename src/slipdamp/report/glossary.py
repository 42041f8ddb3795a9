"""The report's glossary: every defined term once, and the links to it from the text.

A :class:`Term` has an anchor, a name, a definition of one to three sentences
and the words that stand for it in the report's text.  :class:`Linker` links
the first appearance of each term in one section of the report (its headings,
table headers and cells, captions and paragraphs) to the term's entry of the
glossary section (:func:`glossary_html`), so that a reader meets every defined
word with its definition one click away, and a section is not a sea of links.
"""

from __future__ import annotations

import html
import re
from dataclasses import dataclass, field


@dataclass(frozen=True)
class Term:
    """One glossary entry."""

    key: str  #: anchor id (``g-<key>``)
    name: str  #: the term as the glossary lists it
    definition: str  #: plain text, one to three sentences
    #: regular expressions of the words in the text that link here (matched whole)
    words: tuple[str, ...] = ()

    @property
    def anchor(self) -> str:
        """The id of its glossary entry."""
        return f"g-{self.key}"


#: verdicts of the findings (studies/findings.py VERDICTS), each a glossary entry
VERDICT_TERMS = (
    Term("agrees", "agrees",
         "Our data shows what the paper finds, and (when the robustness stage ran) it shows "
         "it, above its resolution, at every point of the contact-model band."),
    Term("differs", "differs",
         "Our data shows the opposite of what the paper finds, and (when the robustness "
         "stage ran) it does so, above its resolution, at every point of the band."),
    Term("undecided", "undecided",
         "Our data cannot tell at the nominal contact model: a value the finding needs is "
         "missing, or the quantity or difference it rests on is below its resolution "
         "(FDE floor, run-to-run spread or peak resolution)."),
    Term("depends", "depends",
         "The conclusion at the nominal contact model is resolved, but at a point of the "
         "contact-model band it is the other one or falls below its resolution: it depends "
         "on a contact parameter the paper does not give."),
    Term("incomplete", "incomplete",
         "A point of the contact-model band has no result (one of its cases failed), so the "
         "finding could not be checked there."),
)

TERMS: tuple[Term, ...] = (
    Term("modes", "B1, B2, B3, T1",
         "The first three bending modes (the beam bending in the direction of the load) and "
         "the first torsion mode (twist about the beam axis) of the cantilevered beam, named "
         "by their mode shape.",
         (r"B1", r"B2", r"B3", r"T1")),
    Term("frf", "FRF",
         "Frequency response function: the displacement at the load point divided by the "
         "force (receptance, m/N), estimated from the swept-sine record. Its peaks are the "
         "resonance frequencies of the beam as it vibrates in the sweep.",
         (r"FRFs?",)),
    Term("pristine", "pristine beam",
         "The same beam without a debond, the reference every shift and NSE is taken "
         "against.",
         (r"pristine",)),
    Term("mu", "mu",
         "The Coulomb friction coefficient of the debond's contact faces.",
         (r"mu",)),
    Term("fde", "FDE",
         "Frictional dissipated energy: the work of the friction forces while the debond's "
         "faces slide, summed over the interface and the whole record (J; the paper's Eq. "
         "23). Zero for an interface that only sticks or opens.",
         (r"FDE",)),
    Term("afdp", "AFDP",
         "Average frictional dissipated power: FDE divided by the record length (W).",
         (r"AFDP",)),
    Term("slip", "slip fraction",
         "The share of the contact pairs and samples in which a pair slides (rather than "
         "sticks or is open), over the record.",
         (r"slip fractions?",)),
    Term("onset", "first slip",
         "The time (s) at which the first contact pair starts to slide.",
         (r"first slip",)),
    Term("se-rms", "SE_RMS",
         "The RMS of the beam's strain energy in the band 0.9-1.1 f1 around the B1 "
         "resonance f1 (J; the paper's Eq. 24).",
         (r"SE_RMS(?:\^\(1\))?",)),
    Term("eta", "eta_n",
         "The paper's harmonic dissipation index (Eq. 25): the friction work in the band "
         "around n times the B1 resonance (n = 1 to 6) divided by SE_RMS. An index to "
         "compare runs analysed alike, not a loss factor; the eta_1 share is eta_1 over the "
         "sum of all |eta_n|.",
         (r"\|?eta_n\|?", r"eta_[1-6]", r"eta_1 share")),
    Term("nse", "NSE",
         "Normalised strain energy (the paper's Eq. 26): the time integral of the damaged "
         "beam's strain energy over that of the pristine beam in the same sweep. Below 1 "
         "the damaged beam stores less; friction damping the resonance crossings does that.",
         (r"NSE",)),
    Term("zeta", "per-mode damping (zeta)",
         "The damping ratio of one mode where the sweep crosses its resonance, from the "
         "mode's energy balance over that cycle: zeta = D / (4 pi U), D the energy the mode "
         "loses in the cycle, U its energy. It counts friction, material damping and the "
         "energy the contact passes to other modes, so it can come out negative where the "
         "contact feeds a mode.",
         (r"zeta", r"per-mode damping", r"damping ratios?")),
    Term("material-share", "material share",
         "The part of a mode's per-mode damping that its material (viscous) damping does; "
         "the rest is friction's and the contact's.",
         (r"material shares?",)),
    Term("balance", "energy balance error",
         "The largest mismatch of the solver's energy bookkeeping (work of the load against "
         "kinetic, strain and contact energy plus everything dissipated), relative to the "
         "work of the load: a health figure of the run.",
         (r"(?:energy )?balance error",)),
    Term("limits", "stuck and open limits",
         "The two linear beams that bracket the debonded one: the interface stuck (bonded "
         "through the contact stiffness) and the interface open (no contact). A debonded "
         "mode's frequency lies between its stuck and its open frequency.",
         (r"stuck", r"open limits?", r"stuck-open")),
    Term("backbone", "backbone",
         "A nonlinear mode's frequency and damping ratio as functions of its vibration "
         "amplitude, from the stuck limit at small amplitude towards gross slip.",
         (r"backbones?",)),
    Term("nlmodes", "nonlinear mode",
         "The free periodic vibration of the beam with friction at the debond, one per "
         "linear mode, whose frequency and damping change with amplitude.",
         (r"nonlinear modes?",)),
    Term("epmc", "EPMC",
         "Extended periodic motion concept: the nonlinear mode computed by harmonic balance "
         "as a periodic motion in which an artificial negative damping makes up exactly for "
         "the friction loss; that damping gives the damping ratio.",
         (r"EPMC",)),
    Term("qsma", "QSMA",
         "Quasi-static modal analysis: the beam loaded statically in the shape of its stuck "
         "mode; the secant stiffness gives the frequency and Masing's rules the damping at "
         "each amplitude. Cheaper than EPMC; used by the quick reproduction.",
         (r"QSMA",)),
    Term("clamping", "clamping pressure",
         "A uniform pressure (MPa) holding the debond's faces together, so that the "
         "interface has a stuck limit to start the backbone from.",
         (r"clamping(?: pressure)?",)),
    Term("damage-indicator", "damage indicator",
         "The figure of the largest damping ratio friction gives each mode against the "
         "frequency shift between its stuck and open limits, one point per debond case.",
         (r"damage[- ]indicator",)),
    Term("separation", "separation threshold",
         "Two configurations are told apart by a mode when its FRF peaks differ by more "
         "than max(2 / T, 0.2 % of the frequency): two frequency bins of the record of "
         "length T, the smallest difference one sweep resolves (the peak resolution).",
         (r"separation threshold", r"separat(?:e|es|ion)", r"peak resolution")),
    Term("table1", "Table 1",
         "The paper's table of which mode family (bending or torsion) tells the "
         "configurations of the size, pattern and position studies apart.",
         (r"Table 1",)),
    Term("nominal", "nominal contact model",
         "slipdamp's default contact parameters: normal penalty 1e-3 E/h and elastic slip "
         "10 nm.",
         (r"nominal(?: contact model)?",)),
    Term("band", "contact-model band",
         "The values of the two contact parameters the paper does not give at which the "
         "robustness stage repeats the quick studies, one parameter moved at a time: the "
         "normal penalty up to 0.1 E/h and the elastic slip up to 1 µm.",
         (r"contact-model band", r"band points?", r"across the band", r"robustness stage")),
    Term("penalty", "normal penalty",
         "The normal stiffness of the contact per unit area, as a multiple of E/h (Young's "
         "modulus over the layer thickness); config key contact.penalty_scale.",
         (r"normal penalty", r"penalty_scale")),
    Term("elastic-slip", "elastic slip",
         "The tangential displacement a stuck contact pair takes before it slides (the "
         "stiffness of the regularised Coulomb law); config key contact.elastic_slip_mm.",
         (r"elastic slip", r"elastic_slip_mm")),
    Term("floor", "FDE floor",
         "The FDE the solver's Newton tolerance makes by itself where the faces barely "
         "slide, measured by rerunning the case at a 30 times tighter tolerance. An FDE at "
         "least half of which is floor is not resolved.",
         (r"FDE floor",)),
    Term("spread", "run-to-run spread",
         "How much a result moves when the time step is halved (16 against 32 steps per "
         "sample); a difference smaller than that is not resolved.",
         (r"run-to-run spread",)),
    Term("verdict", "verdict",
         "One word per finding: agrees, differs, undecided, depends or incomplete (the "
         "entries below), with the sentence that gives its reason.",
         (r"verdicts?",)),
    *VERDICT_TERMS,
)

BY_KEY = {t.key: t for t in TERMS}

# word-ish boundaries: no letter, digit, underscore, hyphen or slash directly before or after
_EDGE_L, _EDGE_R = r"(?<![\w/-])", r"(?![\w/-])"


def _pattern() -> tuple[re.Pattern[str], list[tuple[str, Term]]]:
    # a word that starts in lower case links at the start of a sentence too
    alts = [(f"[{w[0]}{w[0].upper()}]{w[1:]}" if w[0].islower() else w, t)
            for t in TERMS for w in t.words]
    alts.sort(key=lambda a: -len(a[0]))  # longest first: "FDE floor" before "FDE"
    groups = "|".join(f"(?P<t{i}>{w})" for i, (w, _) in enumerate(alts))
    return re.compile(f"{_EDGE_L}(?:{groups}){_EDGE_R}"), alts


_RE, _ALTS = _pattern()


def link(term: Term, text_html: str) -> str:
    """``text_html`` (already escaped) as a link to ``term``'s glossary entry."""
    return f'<a class="term" href="#{term.anchor}">{text_html}</a>'


@dataclass
class Linker:
    """Links the first appearance of each term in one section of the report.

    Call it on escaped text (no tags); it returns the text with links.  ``used``
    collects every term linked by any linker sharing it, so the glossary can check
    that each entry is reached.
    """

    used: set[str] = field(default_factory=set)
    seen: set[str] = field(default_factory=set)

    def __call__(self, text_html: str) -> str:
        def sub(m: re.Match[str]) -> str:
            term = _ALTS[int(m.lastgroup[1:])][1]
            if term.key in self.seen:
                return m.group(0)
            self.seen.add(term.key)
            self.used.add(term.key)
            return link(term, m.group(0))

        return _RE.sub(sub, text_html)

    def section(self) -> Linker:
        """A linker for the next section: terms link again, ``used`` is shared."""
        return Linker(self.used)

    def term(self, key: str, text: str) -> str:
        """``text`` escaped and linked to the entry ``key`` (an explicit link)."""
        self.used.add(key)
        return link(BY_KEY[key], html.escape(text))


def glossary_html() -> str:
    """The glossary section: every term with its anchor and definition."""
    items = "".join(
        f'<dt id="{t.anchor}">{html.escape(t.name)}</dt><dd>{html.escape(t.definition)}</dd>'
        for t in TERMS
    )
    return f"<h2 id='glossary'>Glossary</h2><dl class='glossary'>{items}</dl>"
