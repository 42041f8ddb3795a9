"""Nonlinear-mode backbones of the debond cases: friction damping as a damage indicator.

For each case (transverse-20, longitudinal-20, symmetric-20, size-5, size-10,
size-20; clamping pressure --pressure-mpa) and mode (B1, B2, B3, T1; a label a
case does not have below the cut-off is skipped with a note) the backbone of
the nonlinear mode is traced by ``slipdamp nlmodes`` (jobs/nlmodes.py: EPMC
with harmonics 0..3, or the cheap QSMA with ``--method qsma``) over
``--levels`` automatic amplitudes, and one markdown table row is printed:

* stuck and open-limit frequency (Hz), and the shift between them (% of stuck);
* the frequency shift from the stuck limit to the largest converged amplitude
  (% of stuck);
* the largest damping ratio (%), and the tip amplitude (mm) and modal
  amplitude (kg^0.5 m) at which it occurs;
* the damping ratio at a common tip amplitude ``--tip-mm`` (linear in
  log tip amplitude between converged levels; blank out of range);
* levels converged, the wall time (s) of the reduction and the backbone, and
  a note (skipped, failed, timed out, slow, non-converged levels, the tip
  range when it misses --tip-mm, and where the automatic range ends when it
  is not at gross slip: at the estimated first opening of a pair, or at
  100 x its low end when a pair opens before that; fe.amplitude_range).

Each backbone runs in a child process (BLAS single-threaded, as in
run_nlmodes) that is ended after ``--timeout`` seconds.  Written:
OUT/<case>/<mode>/backbone.json (jobs.nlmodes.write_nlmodes), OUT/summary.json
(the table's rows) and the figure (default docs/figures/backbones_damage.png
for EPMC, OUT/backbones_damage.png for QSMA): the largest damping ratio of
each mode and case against the stuck-to-open frequency drop (with the peak
damping ratio of a single Jenkins slider, Delta f / (pi f_stuck), for
reference), and the B1 backbones zeta(tip amplitude) of every case.
``--replot`` rebuilds the table and figure from OUT without computing.  Usage::

    python benchmarks/backbones.py [--method epmc|qsma] [--out DIR] [--cases C ...]
        [--modes M ...] [--pressure-mpa 0.01] [--levels 20] [--harmonics 3]
        [--tip-mm 0.1] [--timeout 300] [--figure FILE.png | --no-figure] [--replot]
"""

from __future__ import annotations

import argparse
import math
import multiprocessing as mp
import os
import time
import traceback
from pathlib import Path

import numpy as np

CASES = ("transverse-20", "longitudinal-20", "symmetric-20", "size-5", "size-10", "size-20")
MODES = ("B1", "B2", "B3", "T1")
#: a backbone slower than this is flagged "slow" in the table (s)
SLOW_S = 60.0
FIGURE = Path(__file__).resolve().parent.parent / "docs" / "figures" / "backbones_damage.png"


# ---------------------------------------------------------------- computation


def _child(conn, case: str, mode: str, args: dict, out_dir: str) -> None:
    """Reduce, trace and write one backbone; send (status, payload) back."""
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
                "NUMBA_NUM_THREADS"):
        os.environ[var] = "1"
    try:
        from threadpoolctl import threadpool_limits

        with threadpool_limits(1):
            _backbone(conn, case, mode, args, out_dir)
    except Exception as exc:  # reported in the table, the sweep goes on
        conn.send(("fail", f"{type(exc).__name__}: {exc}".splitlines()[0]
                   + "\n" + traceback.format_exc()))
    finally:
        conn.close()


def _backbone(conn, case: str, mode: str, args: dict, out_dir: str) -> None:
    from slipdamp.config import case_config
    from slipdamp.errors import InputError
    from slipdamp.jobs.nlmodes import prepare_nlmodes, run_nlmodes, write_nlmodes
    from slipdamp.model import build_model
    from slipdamp.nonlinear.fe import amplitude_range

    t0 = time.perf_counter()
    cfg = case_config(case, [f"contact.clamping_pressure_mpa={args['pressure_mpa']}"])
    model = build_model(cfg)
    try:
        setup = prepare_nlmodes(
            cfg, mode, method=args["method"], levels=args["levels"],
            harmonics=args["harmonics"] if args["method"] == "epmc" else None,
            name=case, model=model,
        )
    except InputError as exc:
        if exc.where == "--mode":
            conn.send(("skip", exc.reason))
            return
        raise
    t_prep = time.perf_counter() - t0
    result = run_nlmodes(setup)
    write_nlmodes(result, Path(out_dir), figure=False)
    d = result.to_dict()
    d["prepare_time_s"] = t_prep
    r = amplitude_range(setup.fe, setup.mode)
    end = "slip" if r.high == r.slip else ("opening" if r.high == r.opening else "min-span")
    d["amplitude_range"] = {"low": r.low, "slip": r.slip, "opening": r.opening,
                            "high": r.high, "end": end}
    conn.send(("ok", d))


def compute(case: str, mode: str, args: argparse.Namespace, out_dir: Path) -> dict:
    """One backbone in a child process, ended after args.timeout s."""
    ctx = mp.get_context("fork")
    recv, send = ctx.Pipe(duplex=False)
    opts = {"method": args.method, "levels": args.levels, "harmonics": args.harmonics,
            "pressure_mpa": args.pressure_mpa}
    t0 = time.perf_counter()
    proc = ctx.Process(target=_child, args=(send, case, mode, opts, str(out_dir)))
    proc.start()
    send.close()
    if recv.poll(args.timeout):
        try:
            status, payload = recv.recv()
        except EOFError:
            status, payload = "fail", f"child exited with code {proc.exitcode}"
    else:
        status, payload = "timeout", f"timed out after {args.timeout:g} s"
        proc.terminate()
    proc.join(10)
    if proc.is_alive():
        proc.kill()
        proc.join()
    wall = time.perf_counter() - t0
    row = {"case": case, "mode": mode, "status": status, "elapsed_s": wall}
    if status == "ok":
        row["json"] = str(out_dir / "backbone.json")
        row["amplitude_range"] = payload.pop("amplitude_range")
        row["prepare_time_s"] = payload.pop("prepare_time_s")
        row["backbone"] = payload
    else:
        row["message"] = payload
    return row


# ---------------------------------------------------------------- evaluation


def evaluate(d: dict, tip_mm: float) -> dict:
    """The table's numbers from one backbone.json dict."""
    ok = np.asarray(d["converged"], dtype=bool)
    a = np.asarray(d["amplitude"], dtype=float)
    tip = np.asarray(d["tip_amplitude_mm"], dtype=float)
    f = np.asarray(d["frequency_hz"], dtype=float)
    z = np.asarray(d["damping_ratio"], dtype=float)
    f0 = float(d["stuck_frequency_hz"])
    fo = d["open_frequency_hz"]
    e = {"stuck_hz": f0, "open_hz": fo, "n_levels": int(a.size), "n_converged": int(ok.sum()),
         "open_shift_pct": None if fo is None else 100.0 * (fo - f0) / f0,
         "shift_pct": None, "zeta_max": None, "tip_at_max_mm": None, "a_at_max": None,
         "zeta_at_tip": None, "a_max": None, "tip_max_mm": None,
         "peak_at_end": False}
    if not ok.any():
        return e
    a, tip, f, z = a[ok], tip[ok], f[ok], z[ok]
    i = int(np.argmax(z))
    e.update(shift_pct=100.0 * (f[-1] - f0) / f0, zeta_max=float(z[i]),
             peak_at_end=bool(i == z.size - 1 and z.size > 1),
             tip_at_max_mm=float(tip[i]), a_at_max=float(a[i]),
             a_max=float(a[-1]), tip_max_mm=float(tip[-1]))
    order = np.argsort(tip)
    lt, zs = np.log(tip[order]), z[order]
    if tip.size >= 2 and np.all(np.diff(lt) > 0) and lt[0] <= math.log(tip_mm) <= lt[-1]:
        e["zeta_at_tip"] = float(np.interp(math.log(tip_mm), lt, zs))
    return e


def _pct(v):
    return None if v is None else 100.0 * v


def _f(v, fmt: str) -> str:
    return "" if v is None else format(v, fmt)


def _fz(v) -> str:
    """A damping ratio (%): "0" below 1e-10 % (round-off of a stuck mode)."""
    return "" if v is None else ("0" if abs(v) < 1e-10 else format(v, ".3g"))


def table(rows: list[dict], args: argparse.Namespace) -> str:
    """The markdown table of all rows."""
    head = ["case", "mode", "stuck (Hz)", "open (Hz)", "Δf open (%)", "Δf a_max (%)",
            "ζ_max (%)", "tip @ ζ_max (mm)", "a @ ζ_max (kg^0.5 m)",
            f"ζ @ {args.tip_mm:g} mm (%)", "converged", "wall (s)", "note"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        note = ""
        if r["status"] != "ok":
            msg = r["message"].splitlines()[0]
            note = {"skip": "skipped: ", "fail": "FAILED: ", "timeout": "FAILED: "}[r["status"]]
            note += msg.replace("|", "/")
            cells = [r["case"], r["mode"]] + [""] * 9 + [f"{r['elapsed_s']:.1f}", note]
            lines.append("| " + " | ".join(cells) + " |")
            continue
        e = r["eval"]
        notes = []
        bad = np.flatnonzero(~np.asarray(r["backbone"]["converged"], dtype=bool)) + 1
        if bad.size:
            notes.append(f"level{'s' if bad.size > 1 else ''} {','.join(map(str, bad))} "
                         f"of {e['n_levels']} not converged")
        if e["peak_at_end"]:
            notes.append("ζ still rising at the last level")
        rng = r.get("amplitude_range")
        if rng and rng["end"] == "opening":
            notes.append("range ends at first opening")
        elif rng and rng["end"] == "min-span":
            notes.append(f"opens at {rng['opening'] / rng['low']:.3g} x a_low: range 100 x a_low")
        if r["elapsed_s"] > SLOW_S:
            notes.append(f"slow (> {SLOW_S:g} s)")
        if e["zeta_at_tip"] is None and e["tip_max_mm"] is not None:
            notes.append(f"tip range {e['tip_min_mm']:.3g}..{e['tip_max_mm']:.3g} mm")
        cells = [
            r["case"], r["mode"], _f(e["stuck_hz"], ".3f"), _f(e["open_hz"], ".3f"),
            _f(e["open_shift_pct"], ".3g"), _f(e["shift_pct"], ".3g"),
            _fz(_pct(e["zeta_max"])), _f(e["tip_at_max_mm"], ".3g"),
            _f(e["a_at_max"], ".3g"), _fz(_pct(e["zeta_at_tip"])),
            f"{e['n_converged']}/{e['n_levels']}", f"{r['elapsed_s']:.1f}", "; ".join(notes),
        ]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


# ---------------------------------------------------------------- figure


def figure(rows: list[dict], path: Path, method: str, pressure_mpa: float,
           tip_mm: float) -> list[Path]:
    """Damage-indicator panel and B1 backbones panel (figures/style.py)."""
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    from slipdamp.figures.style import SMALL, WIDTH_IN, save_figure, style

    cases = list(dict.fromkeys(r["case"] for r in rows))
    modes = list(dict.fromkeys(r["mode"] for r in rows))
    markers = dict(zip(cases, "osD^vP*X", strict=False))
    colours = {m: f"C{i}" for i, m in enumerate(modes)}
    ok = [r for r in rows if r["status"] == "ok" and r["eval"]["zeta_max"] is not None
          and r["eval"]["open_shift_pct"] is not None]
    with style():
        fig = Figure(figsize=(WIDTH_IN, 3.8), layout="constrained")
        ax_d, ax_b = fig.subplots(1, 2)
        x = [-r["eval"]["open_shift_pct"] for r in ok]
        y = [100 * r["eval"]["zeta_max"] for r in ok]
        pos = [v for v in x if v > 0]
        logx = len(pos) == len(x) and len(x) > 1 and max(x) / min(x) > 100
        zpos = [v for v in y if v > 0]
        for r, xv, yv in zip(ok, x, y, strict=True):
            if yv > 0 and (xv > 0 or not logx):
                ax_d.plot(xv, yv, markers[r["case"]], color=colours[r["mode"]], ms=6,
                          mfc="none", mew=1.4)
        xr = [v for v in x if v > 0]
        if xr:
            # one Jenkins element in parallel with the rest of the stiffness: its peak
            # damping ratio is k_t / (2 pi k) with k_t / k = 1 - (f_open / f_stuck)^2
            xs = np.geomspace(min(xr), max(xr), 50) if logx else np.linspace(0, max(xr), 50)
            ax_d.plot(xs, xs / np.pi, color="0.5", ls="--", lw=1.0, zorder=0)
            h_ref = Line2D([], [], color="0.5", ls="--", lw=1.0,
                           label="Δf / (π f$_{stuck}$)")
        if zpos and max(zpos) / min(zpos) > 10:
            ax_d.set_yscale("log")
        if logx:
            ax_d.set_xscale("log")
        ax_d.set_xlabel("frequency drop stuck → open, (f$_{stuck}$ − f$_{open}$)/f$_{stuck}$ (%)")
        ax_d.set_ylabel("largest damping ratio ζ$_{max}$ (%)")
        ax_d.grid(True, which="major", lw=0.4, alpha=0.5)
        h_modes = [Line2D([], [], color=colours[m], ls="-", lw=2, label=m) for m in modes]
        h_cases = [Line2D([], [], color="k", ls="", marker=markers[c], mfc="none", label=c)
                   for c in cases]
        if xr:
            h_cases.append(h_ref)
        leg = ax_d.legend(handles=h_modes, fontsize=SMALL, loc="upper left", ncol=2)
        ax_d.add_artist(leg)
        ax_d.legend(handles=h_cases, fontsize=SMALL, loc="lower right")
        ax_d.set_title("damage indicator: peak friction damping")

        b1 = [r for r in rows if r["status"] == "ok" and r["mode"] == "B1"]
        peaks = []
        for i, r in enumerate(b1):
            d = r["backbone"]
            conv = np.asarray(d["converged"], dtype=bool)
            tip = np.asarray(d["tip_amplitude_mm"], dtype=float)[conv]
            z = 100 * np.asarray(d["damping_ratio"], dtype=float)[conv]
            if z.size:
                peaks.append(float(z.max()))
            ax_b.plot(tip, z, "-", marker=markers[r["case"]], ms=3.5, color=f"C{i}",
                      label=r["case"])
        ax_b.set_xscale("log")
        ax_b.axvline(tip_mm, color="0.5", ls=":", lw=1.0, label=f"{tip_mm:g} mm")
        if peaks and min(peaks) > 0 and max(peaks) / min(peaks) > 30:
            ax_b.set_yscale("log")
            ax_b.set_ylim(bottom=min(peaks) / 10, top=2 * max(peaks))
        else:
            ax_b.set_ylim(bottom=0.0)
        ax_b.set_xlabel("tip amplitude (mm)")
        ax_b.set_ylabel("damping ratio ζ (%)")
        ax_b.grid(True, which="major", lw=0.4, alpha=0.5)
        ax_b.legend(fontsize=SMALL, loc="best")
        ax_b.set_title("B1 backbones")
        fig.suptitle(f"nonlinear modes ({method.upper()}), clamping pressure "
                     f"{pressure_mpa:g} MPa")
        return save_figure(fig, path, formats=("png",))


# ---------------------------------------------------------------- main


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--method", choices=("epmc", "qsma"), default="epmc")
    ap.add_argument("--out", type=Path, help="output directory (default backbones-METHOD)")
    ap.add_argument("--cases", nargs="+", default=list(CASES))
    ap.add_argument("--modes", nargs="+", default=list(MODES))
    ap.add_argument("--pressure-mpa", type=float, default=0.01,
                    help="contact.clamping_pressure_mpa (default 0.01)")
    ap.add_argument("--levels", type=int, default=20, help="automatic amplitude levels")
    ap.add_argument("--harmonics", type=int, default=3, help="EPMC harmonics 0..H")
    ap.add_argument("--tip-mm", type=float, default=0.1,
                    help="common tip amplitude of the zeta column (mm)")
    ap.add_argument("--timeout", type=float, default=300.0,
                    help="end a backbone after this many seconds")
    ap.add_argument("--figure", type=Path, help="figure path (PNG)")
    ap.add_argument("--no-figure", action="store_true")
    ap.add_argument("--replot", action="store_true",
                    help="rebuild table and figure from OUT/summary.json, no computation")
    args = ap.parse_args()
    out = args.out or Path(f"backbones-{args.method}")
    fig_path = args.figure or (FIGURE if args.method == "epmc" else out / "backbones_damage.png")

    from slipdamp.io import write_json

    t_all = time.perf_counter()
    if args.replot:
        import json

        rows = json.loads((out / "summary.json").read_text())["rows"]
        for r in rows:
            if r["status"] == "ok":
                r["backbone"] = json.loads(Path(r["json"]).read_text())
    else:
        rows = []
        for case in args.cases:
            for mode in args.modes:
                r = compute(case, mode, args, out / case / mode)
                rows.append(r)
                print(f"<!-- {case} {mode}: {r['status']} {r['elapsed_s']:.1f} s -->",
                      flush=True)
    for r in rows:
        if r["status"] == "ok":
            r["eval"] = evaluate(r["backbone"], args.tip_mm)
            tip = np.asarray(r["backbone"]["tip_amplitude_mm"], dtype=float)
            r["eval"]["tip_min_mm"] = float(tip.min())
    if not args.replot:
        write_json(out / "summary.json", {
            "method": args.method, "pressure_mpa": args.pressure_mpa, "levels": args.levels,
            "harmonics": args.harmonics if args.method == "epmc" else None,
            "tip_mm": args.tip_mm,
            "rows": [{k: v for k, v in r.items() if k != "backbone"} for r in rows],
        })
    total = time.perf_counter() - t_all
    harm = f", harmonics 0..{args.harmonics}" if args.method == "epmc" else ""
    print(f"\n### Backbones, {args.method.upper()}{harm}, {args.levels} automatic levels, "
          f"clamping pressure {args.pressure_mpa:g} MPa\n")
    print(table(rows, args))
    n_ok = sum(r["status"] == "ok" for r in rows)
    print(f"\n{n_ok} backbones of {len(rows)}; total wall time {total:.0f} s"
          + (" (replot)" if args.replot else ""))
    if not args.no_figure:
        for p in figure(rows, fig_path, args.method, args.pressure_mpa, args.tip_mm):
            print(f"wrote {p}")


if __name__ == "__main__":
    main()
