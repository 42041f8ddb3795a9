"""CalculiX (ccx) on the full transient deck: agreement with slipdamp and what ccx's contact does.

Every number of docs/interop.md, section "CalculiX transient deck", comes from
one of these commands (ccx on PATH, one thread per ccx run):

    .venv/bin/python benchmarks/ccx_transient.py frequency  # ~1 min: frequency steps
    .venv/bin/python benchmarks/ccx_transient.py compare    # ~3 min: the tests' cases
    .venv/bin/python benchmarks/ccx_transient.py variants   # ~3 min: contact formulations
    .venv/bin/python benchmarks/ccx_transient.py long       # ~6 min: 20-ms sweep, contact
    .venv/bin/python benchmarks/ccx_transient.py long --cases pristine   # ~2 min
    .venv/bin/python benchmarks/ccx_transient.py explicit   # ~2 min: *DYNAMIC, EXPLICIT
    .venv/bin/python benchmarks/ccx_transient.py default    # ~2 min: transverse-20, 20 increments

Cases (tests/verification/test_ccx_transient.py): the 100-mm beam (20 x 2 x [1, 2]
mesh, B1 ~ 492 Hz), 1 N at the free-end top corner, sweep 300 -> 800 Hz in 5 ms;
ccx increments of 2e-5 s; our explicit run recorded at 100 kHz.  "damped" adds
Rayleigh damping alpha = 300 /s (5 % of critical at B1) to the pristine beam.  ``long`` is the
same beam under 250 -> 1000 Hz in 20 ms.  Every debonded case (``compare``'s
"contact" and "open", ``variants``, ``long``, ``default``) runs at the normal
penalty ``contact.penalty_scale=0.1`` (:data:`CONTACT`), as the test does: at
the default 0.001 ccx's contact stops with "too many cutbacks" within the
5-ms sweep (docs/interop.md).  Our record is low-pass filtered
(8th-order Butterworth at 35 kHz), so ccx's history goes through the same
filter before the comparison ("nrms": rms of the difference over rms of ours).

``variants`` rewrites the contact part of the exported deck into the other
formulations ccx offers and reports how far each gets (ccx stops with
"too many cutbacks" when it cannot converge).
"""

from __future__ import annotations

import argparse
import re
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import scipy.signal as sig

from slipdamp.config import case_config
from slipdamp.errors import RunError
from slipdamp.interop.ccx import read_frequencies, read_node_print, run_ccx
from slipdamp.interop.inp import inp_text, interface_faces, write_inp
from slipdamp.jobs.run import run
from slipdamp.model import build_model
from slipdamp.modes import solve_modes
from slipdamp.record import results
from slipdamp.solver.explicit import prepare

TESTS = Path(__file__).resolve().parents[1] / "tests"
sys.path[:0] = [str(TESTS), str(TESTS / "verification")]
from helpers import DEBOND, SHORT  # noqa: E402  (the tests' beam and debond)
from test_ccx import match_modes, torsion_mass_factor  # noqa: E402  (the modal test's matching)
from test_ccx_transient import SWEEP  # noqa: E402  (the tests' sweep)

LONG = [
    "excitation.f_start_hz=250",
    "excitation.f_end_hz=1000",
    "excitation.duration_s=0.02",
    "output.sample_rate_hz=100000",
]
DT = 2e-5
IFACE_PRINT = "*NODE PRINT, NSET=IFACE_LOWER\nU\n*NODE PRINT, NSET=IFACE_UPPER\nU\n"
#: the normal penalty of every debonded case, where ccx's contact converges (docs/interop.md)
CONTACT = ["contact.penalty_scale=0.1"]


def nrms(a, ref) -> float:
    return float(np.sqrt(np.mean((a - ref) ** 2) / np.mean(ref**2)))


def as_recorded(cfg, model, t, u, t_rec):
    """ccx's history from rest through our record's anti-alias filter, at the record times."""
    g = prepare(cfg, model).grid
    tf = np.arange(0.0, t_rec[-1] + g.dt / 2, g.dt)
    uf = sig.sosfilt(g.sos, np.interp(tf, np.r_[0.0, t], np.r_[0.0, u]))
    return np.interp(t_rec, tf, uf)


def ccx(deck_text: str, work: Path, name: str, timeout: float = 1800):
    """Run a deck; return (dat path or None, wall s, last converged time s, error line)."""
    deck = work / f"{name}.inp"
    deck.write_text(deck_text)
    t0 = time.perf_counter()
    try:
        dat, err = run_ccx(deck, threads=1, timeout=timeout), ""
    except RunError as exc:
        dat, err = None, next((ln for ln in str(exc).splitlines() if "*ERROR" in ln), str(exc))
    wall = time.perf_counter() - t0
    rows = [ln.split() for ln in (work / f"{name}.sta").read_text().splitlines()[2:]]
    done = [float(r[4]) for r in rows if len(r) >= 7 and not r[2].endswith("U")]
    return dat, wall, (done[-1] if done else 0.0), err.strip()


def ours(cfg, work: Path, name: str):
    t0 = time.perf_counter()
    s = run(cfg, work / name, progress=False, analyze=False, overwrite=True).summary
    wall = time.perf_counter() - t0
    names = ["time", "response/displacement", "contact/state", "contact/pressure"]
    rec = results.read(work / name / "results.h5", names if cfg.debond else names[:2])
    return rec, s, wall


def gaps(dat):
    _, _, ul = read_node_print(dat, "IFACE_LOWER")
    _, _, uu = read_node_print(dat, "IFACE_UPPER")
    return uu[:, :, 2] - ul[:, :, 2]


def compare(work: Path, sweep: list[str], cases, dt: float = DT) -> None:
    for case in cases:
        extra = {"pristine": [], "damped": ["solver.rayleigh_alpha_per_s=300"]}.get(
            case, [DEBOND, *CONTACT]
        )
        cfg = case_config("pristine", SHORT + extra + sweep)
        model = build_model(cfg)
        text = inp_text(
            cfg, model, step="transient", interface="open" if case == "open" else "contact",
            dt_s=dt,
        )
        if cfg.debond:
            text = text.replace("*END STEP", IFACE_PRINT + "*END STEP")
        dat, wall, reached, err = ccx(text, work, case)
        rec, s, wall_ours = ours(cfg, work, f"ours_{case}")
        print(
            f"{case}: ccx {wall:.1f} s (reached {reached:g} s {err}), ours {wall_ours:.1f} s "
            f"({s['n_steps']} steps)"
        )
        if dat is None:
            continue
        t, _, u = read_node_print(dat)
        mine = rec["response/displacement"]
        m = rec["time"] <= t[-1] * (1 + 1e-9)
        filt = as_recorded(cfg, model, t, u[:, 0, 2], rec["time"][m])
        raw = np.interp(rec["time"][m], np.r_[0.0, t], np.r_[0.0, u[:, 0, 2]])
        print(
            f"  {t.size} increments; load point nrms {nrms(filt, mine[m]):.4f} "
            f"(unfiltered {nrms(raw, mine[m]):.4f}); peak ccx / ours "
            f"{np.abs(filt).max() / np.abs(mine[m]).max():.4f} ({np.abs(mine).max():.3e} m)"
        )
        if cfg.debond:
            g = gaps(dat)
            closed = float((rec["contact/state"] > 0).mean())
            pmax = float(rec["contact/pressure"].max())
            print(
                f"  ccx: largest overlap {-g.min():.3g} m, closed {np.mean(g < 0):.3f} of the "
                f"pair samples; ours: closed {closed:.3f}, largest pressure {pmax:.3g} Pa "
                f"(penetration {pmax / s['penalty_normal_pa_per_m']:.3g} m), "
                f"FDE {s['fde_j']:.3g} J"
            )


def frequency(work: Path) -> None:
    """ccx's frequency step of the full-model deck against solve_modes, first 8 modes."""
    runs = [
        ("transverse-20", [], "open", "open"),
        ("transverse-20", [], "bonded", "stuck"),
        ("pristine", SHORT, "open", "stuck"),
    ]
    for case, extra, interface, limit in runs:
        cfg = case_config(case, extra + ["modes.count=16"])
        model = build_model(cfg)
        deck = work / f"{case}_{interface}_{len(extra)}.inp"
        write_inp(cfg, model, deck, step="frequency", interface=interface)
        f_ccx = read_frequencies(run_ccx(deck, threads=1))
        modes = solve_modes(model, 16, limit=limit)
        factor = torsion_mass_factor(model)
        j = match_modes(modes, f_ccx, factor)  # torsion matched after the lumped-mass factor
        print(
            f"{case}{' (100-mm beam)' if extra else ''}, {interface} deck vs {limit} limit "
            f"(torsion factor {factor:.4f}):"
        )
        for i in range(8):
            f, g = modes.frequencies_hz[i], f_ccx[j[i]]
            diff = 100 * (g / f - 1)
            print(f"  {modes.labels[i]:4s} ours {f:9.2f} Hz  ccx {g:9.2f} Hz  {diff:+.2f} %")


def variants(work: Path) -> None:
    cfg = case_config("pristine", SHORT + [DEBOND] + SWEEP + CONTACT)
    model = build_model(cfg)
    base = inp_text(cfg, model, step="transient", interface="contact", dt_s=DT)
    (f,) = interface_faces(model)
    all_faces = "*SURFACE, NAME=IFACE1_SLAVE, TYPE=ELEMENT\n" + "".join(
        f"{e + 1}, S1\n" for e in f.upper
    )
    inner = re.search(r"\*SURFACE, NAME=IFACE1_SLAVE, TYPE=ELEMENT\n(?:.*S1\n)+", base).group(0)
    no_friction = re.compile(r"\*FRICTION\n.*\n")
    n2f = ("TYPE=SURFACE TO SURFACE", "TYPE=NODE TO SURFACE, SMALL SLIDING")
    slope = re.compile(r"(PRESSURE-OVERCLOSURE=LINEAR\n)(\S+)\n")
    nodal = "*SURFACE, NAME=IFACE1_NODES, TYPE=NODE\nIFACE_UPPER\n"

    def node_to_face(text: str, slave: str) -> str:
        # node-to-face needs the tension sigma_inf at large clearance: 1 Pa here
        text = slope.sub(r"\g<1>\g<2>, 1.\n", text.replace(*n2f))
        if slave == "nodes":
            text = text.replace("*SURFACE INTERACTION", nodal + "*SURFACE INTERACTION")
            text = text.replace("IFACE1_SLAVE, IFACE1_MASTER", "IFACE1_NODES, IFACE1_MASTER")
        return text

    cases = {
        "face-to-face, slave faces clear of the front, mu 1.1 (the export)": base,
        "face-to-face, slave faces clear of the front, frictionless": no_friction.sub("", base),
        "face-to-face, all debonded faces, mu 1.1": base.replace(inner, all_faces),
        "face-to-face, all debonded faces, frictionless": no_friction.sub(
            "", base.replace(inner, all_faces)
        ),
        "face-to-face, all debonded faces, mu 1.1, *CLEARANCE 10 nm": base.replace(
            inner, all_faces
        ).replace(
            "IFACE1_SLAVE, IFACE1_MASTER\n",
            "IFACE1_SLAVE, IFACE1_MASTER\n"
            "*CLEARANCE, MASTER=IFACE1_MASTER, SLAVE=IFACE1_SLAVE, VALUE=1e-8\n",
        ),
        "node-to-face, slave = upper copies (nodal), mu 1.1": node_to_face(base, "nodes"),
        "node-to-face, slave = upper copies (nodal), frictionless": no_friction.sub(
            "", node_to_face(base, "nodes")
        ),
        "node-to-face, slave = all debonded faces, mu 1.1": node_to_face(
            base.replace(inner, all_faces), "faces"
        ),
    }
    # a static preload step (0.05 MPa squeezing every pair) before the sweep, friction on
    squeeze = 0.05e6 * model.pairs.area
    cload = "".join(
        f"{b + 1}, 3, {-q:.10g}\n{a + 1}, 3, {q:.10g}\n"
        for a, b, q in zip(model.pairs.lower, model.pairs.upper, squeeze, strict=True)
    )
    static = f"*STEP\n*STATIC\n1., 1.\n*CLOAD\n{cload}*END STEP\n"
    for label, text in (("all debonded faces", base.replace(inner, all_faces)), ("clear", base)):
        head = text[: text.index("*STEP, INC")]
        cases[f"static preload 0.05 MPa, face-to-face, {label}, mu 1.1"] = head + static
    for i, (label, text) in enumerate(cases.items()):
        _, wall, reached, err = ccx(text, work, f"variant{i}", timeout=600)
        print(f"{label}: reached {reached:g} s in {wall:.1f} s {err}")


def explicit(work: Path, seconds: float) -> None:
    cfg = case_config("pristine")
    model = build_model(cfg)
    text = inp_text(cfg, model, step="transient", interface="open", duration_s=3e-4, dt_s=3e-7)
    text = text.replace("*DYNAMIC, ALPHA=-0.05", "*DYNAMIC, EXPLICIT")
    for element in ("C3D8I", "C3D8"):
        deck = work / f"explicit_{element}.inp"
        deck.write_text(text.replace("TYPE=C3D8I", f"TYPE={element}"))
        t0 = time.perf_counter()
        try:
            dat = run_ccx(deck, threads=1, timeout=seconds)
        except RunError:
            dat = deck.with_suffix(".dat")
        wall = time.perf_counter() - t0
        t, _, _ = read_node_print(dat)
        print(
            f"*DYNAMIC, EXPLICIT with {element}: {t.size} output blocks in {wall:.1f} s, "
            f"last time {t[-1]:.4g} s of 3e-4 s"
        )


def default_deck(work: Path, n_increments: int) -> None:
    cfg = case_config("transverse-20", CONTACT)
    model = build_model(cfg)
    text = inp_text(cfg, model, step="transient", interface="contact",
                    duration_s=n_increments * 1e-5)
    dat, wall, reached, err = ccx(text, work, "transverse20")
    rows = [ln.split() for ln in (work / "transverse20.sta").read_text().splitlines()[2:]]
    its = [int(r[3]) for r in rows if len(r) >= 7]
    print(
        f"transverse-20 contact deck, {n_increments} increments of 1e-5 s: reached {reached:g} s "
        f"in {wall:.1f} s {err}; iterations per increment {its}"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "what", choices=("frequency", "compare", "variants", "long", "explicit", "default")
    )
    ap.add_argument("--work", type=Path, default=None, help="keep the ccx files here")
    ap.add_argument("--seconds", type=float, default=60.0, help="explicit: ccx time limit")
    ap.add_argument("--dt", type=float, default=DT, help="compare, long: ccx increment (s)")
    ap.add_argument(
        "--cases",
        nargs="+",
        choices=("pristine", "damped", "contact", "open"),
        help="compare (default: all four), long (default: contact)",
    )
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="ccx_transient_") as tmp:
        work = args.work or Path(tmp)
        work.mkdir(parents=True, exist_ok=True)
        if args.what == "frequency":
            frequency(work)
        elif args.what == "compare":
            compare(work, SWEEP, args.cases or ("pristine", "damped", "contact", "open"), args.dt)
        elif args.what == "long":
            compare(work, LONG, args.cases or ("contact",), args.dt)
        elif args.what == "variants":
            variants(work)
        elif args.what == "explicit":
            explicit(work, args.seconds)
        else:
            default_deck(work, 20)


if __name__ == "__main__":
    main()
