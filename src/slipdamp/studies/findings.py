"""The paper's findings (Sections 3.2, 4.2, 5) beside what our comparisons show.

Each check reads the :class:`~.compare.Comparison` of a study and returns
:class:`Finding` rows: the finding as the paper states it, what our data
shows (numbers), and whether they agree (None where our data cannot tell).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .compare import Comparison

#: the paper's Table 1: does the family separate the configurations of a study?
PAPER_TABLE_1 = {
    "bending": {"size": True, "pattern": False, "position": True},
    "torsion": {"size": False, "pattern": True, "position": True},
}


@dataclass(frozen=True)
class Finding:
    """A finding of the paper beside what our data shows."""

    study: str
    paper: str  #: the finding as the paper states it
    ours: str  #: what our data shows, with numbers
    agrees: bool | None  #: None where our data cannot tell


@dataclass(frozen=True)
class Table1Cell:
    """Does a mode family separate a study's configurations: ours and the paper's mark."""

    ours: bool | None
    paper: bool


def _row(study, paper, ours, agrees) -> Finding:
    return Finding(study, paper, ours, agrees)


def _fmt(x, unit="", scale=1.0, digits=3):
    return "n/a" if x is None else f"{x * scale:.{digits}g}{unit}"


def cof_findings(c: Comparison) -> list[Finding]:
    rows = []
    dam = c.damaged()
    mu = np.array([float(m.case.split("=")[1]) for m in dam])
    afdp = np.array([m.afdp_w for m in dam])
    if len(mu) >= 3:
        i = int(np.argmin(afdp))
        interior = 0 < i < len(mu) - 1
        spread = afdp.max() / afdp.min() if afdp.min() > 0 else np.inf
        rows.append(
            _row(
                "cof",
                "AFDP varies only moderately with mu and has a local minimum near mu = 1.1 "
                "(Fig. 8b)",
                f"AFDP {1e3 * afdp.min():.3g}-{1e3 * afdp.max():.3g} mW (max/min {spread:.2f}); "
                f"lowest at mu = {mu[i]:g}"
                + (" (interior minimum)" if interior else " (at the end of the range)"),
                bool(interior and abs(mu[i] - 1.1) <= 0.21),
            )
        )
        slip = np.array([m.fraction_slip or 0.0 for m in dam])
        rows.append(
            _row(
                "cof",
                "higher mu moves the interface from gross slip towards partial slip / sticking",
                f"slip fraction of pair-steps {slip[0]:.4f} at mu = {mu[0]:g}, "
                f"{slip[-1]:.4f} at mu = {mu[-1]:g}",
                bool(slip[-1] < slip[0]),
            )
        )
        lead = [int(np.argmax(np.abs(m.eta_n))) + 1 for m in dam]
        rows.append(
            _row(
                "cof",
                "dissipation is dominated by the low-order components (eta_1, eta_2)",
                "largest |eta_n| at n = "
                + ", ".join(f"{n} (mu={x:g})" for n, x in zip(lead, mu, strict=True)),
                all(n <= 2 for n in lead),
            )
        )
    return rows


def pattern_findings(c: Comparison) -> list[Finding]:
    lo, tr = c.metric("longitudinal-20"), c.metric("transverse-20")
    if lo is None or tr is None:
        return []
    rows = [
        _row(
            "pattern",
            "the transverse debond dissipates more in total (larger FDE, Fig. 16)",
            f"FDE transverse {_fmt(tr.fde_j, ' mJ', 1e3)}, "
            f"longitudinal {_fmt(lo.fde_j, ' mJ', 1e3)}",
            tr.fde_j > lo.fde_j,
        ),
        _row(
            "pattern",
            "the transverse debond starts sliding earlier",
            f"first slip transverse {_fmt(tr.slip_onset_s, ' s')}, "
            f"longitudinal {_fmt(lo.slip_onset_s, ' s')}",
            None
            if tr.slip_onset_s is None or lo.slip_onset_s is None
            else tr.slip_onset_s < lo.slip_onset_s,
        ),
    ]
    if tr.nse is not None and lo.nse is not None:
        rows.append(
            _row(
                "pattern",
                "NSE is higher for the transverse debond (Fig. 17b)",
                f"NSE transverse {tr.nse:.4f}, longitudinal {lo.nse:.4f}",
                tr.nse > lo.nse,
            )
        )
    s = {
        m: [c.shift(k, m) for k in ("longitudinal-20", "transverse-20")]
        for m in ("B1", "B3", "T1")
    }
    if all(v is not None for vals in s.values() for v in vals):
        b1 = max(abs(v) for v in s["B1"])
        hi = min(max(abs(v) for v in s["B3"]), max(abs(v) for v in s["T1"]))
        rows.append(
            _row(
                "pattern",
                "B1 almost unaffected; B3 and T1 are the informative modes (Fig. 15)",
                f"largest |shift| B1 {b1:.2f} %, B3 {max(abs(v) for v in s['B3']):.2f} %, "
                f"T1 {max(abs(v) for v in s['T1']):.2f} %",
                bool(hi > b1),
            )
        )
    return rows


def position_findings(c: Comparison) -> list[Finding]:
    sy, asy = c.metric("symmetric-20"), c.metric("asymmetric-20")
    if sy is None or asy is None:
        return []
    rows = [
        _row(
            "position",
            "the asymmetric debond accumulates the larger total FDE (Fig. 21)",
            f"FDE asymmetric {_fmt(asy.fde_j, ' mJ', 1e3)}, "
            f"symmetric {_fmt(sy.fde_j, ' mJ', 1e3)}",
            asy.fde_j > sy.fde_j,
        ),
    ]
    for mode in ("B3", "T1"):
        a, s = c.shift("asymmetric-20", mode), c.shift("symmetric-20", mode)
        if a is not None and s is not None:
            rows.append(
                _row(
                    "position",
                    f"the symmetric debond lowers {mode} more than the asymmetric one (Fig. 20)",
                    f"{mode} shift symmetric {s:+.2f} %, asymmetric {a:+.2f} %",
                    s < a,
                )
            )
    ea, es = np.asarray(asy.eta_n), np.asarray(sy.eta_n)
    share = lambda e: float(np.abs(e[0]) / max(np.abs(e).sum(), 1e-300))  # noqa: E731
    rows.append(
        _row(
            "position",
            "asymmetric: fundamental-dominated dissipation; symmetric: stronger "
            "superharmonics (Fig. 22a)",
            f"eta_1 share of sum |eta_n|: asymmetric {share(ea):.2f}, symmetric {share(es):.2f}",
            share(ea) > share(es),
        )
    )
    if sy.nse is not None and asy.nse is not None:
        rows.append(
            _row(
                "position",
                "the symmetric debond has the higher NSE (Fig. 22b)",
                f"NSE symmetric {sy.nse:.4f}, asymmetric {asy.nse:.4f}",
                sy.nse > asy.nse,
            )
        )
    return rows


def size_findings(c: Comparison) -> list[Finding]:
    m = {k: c.metric(k) for k in ("size-5", "size-10", "size-20")}
    if any(v is None for v in m.values()):
        return []
    f = {k: v.fde_j for k, v in m.items()}
    rows = [
        _row(
            "size",
            "FDE does not grow monotonically with size: 10 % ends above 20 % (Fig. 26)",
            "FDE " + ", ".join(f"{k} {1e3 * v:.3g} mJ" for k, v in f.items()),
            f["size-10"] > f["size-20"],
        )
    ]
    t1 = [c.shift(k, "T1") for k in m]
    if all(v is not None for v in t1):
        rows.append(
            _row(
                "size",
                "T1 drops below the pristine beam in every damaged case (Fig. 25)",
                "T1 shifts " + ", ".join(f"{v:+.2f} %" for v in t1),
                all(v < 0 for v in t1),
            )
        )
    b3 = [c.shift(k, "B3") for k in m]
    if all(v is not None for v in b3):
        rows.append(
            _row(
                "size",
                "B3 drops more with larger debonds (Fig. 25)",
                "B3 shifts " + ", ".join(f"{v:+.2f} %" for v in b3),
                b3[2] < b3[1] < b3[0],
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


def all_findings(comps: dict[str, Comparison]) -> list[Finding]:
    rows = []
    for name, fn in (
        ("cof", cof_findings),
        ("pattern", pattern_findings),
        ("position", position_findings),
        ("size", size_findings),
    ):
        if name in comps:
            rows += fn(comps[name])
    for fam, cols in table_1(comps).items():
        for study, v in cols.items():
            if v.ours is None:
                continue
            sep = comps[study].separation[fam]
            rows.append(
                _row(
                    "Table 1",
                    f"{fam} modes {'do' if v.paper else 'do not'} separate the {study} cases",
                    f"{fam} {'separates' if v.ours else 'does not separate'} them "
                    f"({sep.mode}: {sep.max_difference_hz:.2f} Hz)",
                    v.ours == v.paper,
                )
            )
    return rows
