"""Validation table and overlay figure: reduced-order runs against explicit runs.

Each ``--pair LABEL EXPLICIT_DIR REDUCED_DIR`` names two finished runs of the
same case (``slipdamp run ... --out DIR``, analysed).  Prints a markdown
table of every metric of issue 6 -- the FRF peaks the explicit run's
analysis labelled (summary.json ``frf_peak_labels``; one the reduced run
lacks fails), FDE, eta_1..6, energy balance -- with the relative differences
and whether each meets its goal (peaks 1 %, FDE 10 %, eta_n 15 % or within
0.02 x max |eta_n|), then the rest of the energy book, which is not a goal
but tells where a FDE gap went: the stick-branch work, the viscous work (the
explicit solver's numerical damping is booked there) and all three losses
together.  Writes an overlay of the time histories (output displacement
envelope; FDE and all losses) to ``--figure``.  Usage::

    python benchmarks/reduced_validation.py --pair default EXP RED [--pair ...] \
        --figure docs/figures/reduced_validation.png
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from slipdamp.figures.style import save_figure, style
from slipdamp.record import results


def _summary(d: Path) -> dict:
    s = json.loads((d / "summary.json").read_text())
    rec = results.read(d / "results.h5", ["energy/viscous"])
    s["viscous_j"] = float(rec["energy/viscous"][-1])
    return s


def peaks(s: dict) -> dict[str, float]:
    """The run's labelled FRF peaks (label -> Hz), in the summary's order (by frequency)."""
    return dict(zip(s["frf_peak_labels"], s["frf_peaks_hz"], strict=True))


def losses(s: dict) -> float:
    """All dissipated energy (J): FDE + stick-branch work + viscous work."""
    return s["fde_j"] + s["stick_loss_j"] + s["viscous_j"]


def rows(label: str, e: dict, r: dict) -> list[str]:
    out = []
    pe, pr = peaks(e), peaks(r)
    for k in pe:
        fe = pe[k]
        if k not in pr:
            out.append(f"| {label} | {k} peak (Hz) | {fe:.3f} | (none) | | NO |")
            continue
        fr = pr[k]
        d = fr / fe - 1
        out.append(f"| {label} | {k} peak (Hz) | {fe:.3f} | {fr:.3f} | {100 * d:+.3f} % | "
                   f"{'yes' if abs(d) <= 0.01 else 'NO'} |")
    d = r["fde_j"] / e["fde_j"] - 1
    out.append(f"| {label} | FDE (mJ) | {1e3 * e['fde_j']:.3f} | {1e3 * r['fde_j']:.3f} | "
               f"{100 * d:+.1f} % | {'yes' if abs(d) <= 0.10 else 'NO'} |")
    big = max(abs(x) for x in e["eta_n"])
    for n, (a, b) in enumerate(zip(e["eta_n"], r["eta_n"], strict=True), start=1):
        rel = (b - a) / abs(a) if a else float("inf")
        ok = abs(rel) <= 0.15 or abs(b - a) <= 0.02 * big
        out.append(f"| {label} | eta_{n} | {a:.4g} | {b:.4g} | {100 * rel:+.0f} % | "
                   f"{'yes' if ok else 'NO'} |")
    out.append(f"| {label} | energy balance | {100 * e['energy_balance_error']:.3f} % | "
               f"{100 * r['energy_balance_error']:.3f} % | | "
               f"{'yes' if r['energy_balance_error'] < 0.005 else 'NO'} |")
    for name, fe, fr in (("stick-branch work (mJ)", e["stick_loss_j"], r["stick_loss_j"]),
                         ("viscous work (mJ)", e["viscous_j"], r["viscous_j"])):
        out.append(f"| {label} | {name} | {1e3 * fe:.3f} | {1e3 * fr:.3f} | | (no goal) |")
    fe, fr = losses(e), losses(r)
    out.append(f"| {label} | all losses (mJ) | {1e3 * fe:.3f} | {1e3 * fr:.3f} | "
               f"{100 * (fr / fe - 1):+.1f} % | (no goal) |")
    out.append(f"| {label} | wall time (s) | {e['wall_time_s']:.0f} | {r['wall_time_s']:.0f} | "
               f"{e['wall_time_s'] / r['wall_time_s']:.1f}x | |")
    return out


def envelope(x: np.ndarray, n: int) -> np.ndarray:
    m = len(x) // n
    return np.abs(x[: m * n]).reshape(m, n).max(axis=1)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--pair", nargs=3, action="append", required=True,
                    metavar=("LABEL", "EXPLICIT", "REDUCED"))
    ap.add_argument("--figure", type=Path)
    args = ap.parse_args()
    print("| case | metric | explicit | reduced | difference | goal met |")
    print("| --- | --- | --- | --- | --- | --- |")
    for label, de, dr in args.pair:
        for line in rows(label, _summary(Path(de)), _summary(Path(dr))):
            print(line)
    if args.figure is None:
        return
    with style():
        fig, axes = plt.subplots(len(args.pair), 2, figsize=(11, 2.8 * len(args.pair)),
                                 squeeze=False, layout="constrained")
    names = ["time", "response/displacement", "energy/friction", "energy/stick_loss",
             "energy/viscous"]
    for i, (label, de, dr) in enumerate(args.pair):
        for d, kind, ls, c in ((de, "explicit", "-", "C0"), (dr, "reduced", "--", "C1")):
            rec = results.read(Path(d) / "results.h5", names)
            t = rec["time"]
            n = 200
            axes[i, 0].semilogy(t[: len(t) // n * n : n], envelope(rec[names[1]], n) * 1e3,
                                ls, color=c, label=kind)
            axes[i, 1].plot(t, rec[names[2]] * 1e3, ls, color=c, label=f"{kind}: FDE")
            axes[i, 1].plot(t, sum(rec[k] for k in names[2:]) * 1e3, ls, color=c, lw=0.8,
                            alpha=0.6, label=f"{kind}: FDE + stick + viscous")
        axes[i, 0].set(xlabel="time (s)", ylabel="|u_out| envelope (mm)", title=label)
        axes[i, 1].set(xlabel="time (s)", ylabel="dissipated energy (mJ)", title=label)
        axes[i, 0].legend()
        axes[i, 1].legend()
    for p in save_figure(fig, args.figure, formats=("png",)):
        print(f"wrote {p}")


if __name__ == "__main__":
    main()
