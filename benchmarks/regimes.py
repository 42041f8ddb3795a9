"""Interface regimes of a finished run: open / stick / slip fractions and FDE over time.

Reads DIR/results.h5 and prints, per time window, the share of pair-steps in
each state, the sweep frequency, the FDE gained in the window and the largest
pressure; with --figure FILE.png it also draws them.  Usage::

    python benchmarks/regimes.py DIR [--windows 20] [--figure regimes.png]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from slipdamp.contact.states import OPEN, SLIP, STICK
from slipdamp.record import results


def regimes(path: Path, n_windows: int) -> dict[str, np.ndarray]:
    d = results.read(path, ["time", "excitation/frequency", "contact/state_counts",
                            "energy/friction", "contact/pressure"])
    t = d["time"]
    edges = np.linspace(0, len(t) - 1, n_windows + 1).astype(int)
    out = {k: [] for k in ("t0", "t1", "f0", "f1", "open", "stick", "slip", "dfde", "pmax")}
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        c = d["contact/state_counts"][a:b].sum(axis=0).astype(float)
        c /= max(c.sum(), 1.0)
        out["t0"].append(t[a])
        out["t1"].append(t[b])
        out["f0"].append(d["excitation/frequency"][a])
        out["f1"].append(d["excitation/frequency"][b])
        out["open"].append(c[OPEN])
        out["stick"].append(c[STICK])
        out["slip"].append(c[SLIP])
        out["dfde"].append(d["energy/friction"][b] - d["energy/friction"][a])
        p = d["contact/pressure"][a:b]
        out["pmax"].append(float(p.max()) if p.size else 0.0)
    return {k: np.asarray(v) for k, v in out.items()}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("run_dir", type=Path)
    ap.add_argument("--windows", type=int, default=20)
    ap.add_argument("--figure", type=Path)
    args = ap.parse_args()
    s = json.loads((args.run_dir / "summary.json").read_text())
    r = regimes(args.run_dir / "results.h5", args.windows)
    print(f"{args.run_dir}: elastic slip {s['elastic_slip_m']:.3g} m, FDE {s['fde_j']:.4g} J, "
          f"AFDP {s['afdp_w']:.4g} W, balance error {100 * s['energy_balance_error']:.3f} %")
    print(f"{'t [s]':>13} {'f [Hz]':>13} {'open':>6} {'stick':>6} {'slip':>6} "
          f"{'dFDE [J]':>10} {'p_max [Pa]':>10}")
    for i in range(len(r["t0"])):
        print(f"{r['t0'][i]:5.2f}-{r['t1'][i]:5.2f}  {r['f0'][i]:6.0f}-{r['f1'][i]:6.0f} "
              f"{r['open'][i]:6.3f} {r['stick'][i]:6.3f} {r['slip'][i]:6.3f} "
              f"{r['dfde'][i]:10.3g} {r['pmax'][i]:10.3g}")
    if args.figure:
        from matplotlib.figure import Figure

        fig = Figure(figsize=(8, 4.5), layout="constrained")
        ax = fig.add_subplot()
        tm = 0.5 * (r["t0"] + r["t1"])
        for k in ("open", "stick", "slip"):
            ax.plot(tm, r[k], marker="o", label=k)
        ax.set_xlabel("time (s)")
        ax.set_ylabel("share of pair-steps (-)")
        ax.legend(loc="center left")
        ax2 = ax.twinx()
        ax2.semilogy(tm, np.maximum(r["dfde"], 1e-15), "k--", label="FDE per window")
        ax2.set_ylabel("FDE gained per window (J)")
        ax.set_title(f"interface regimes, elastic slip {s['elastic_slip_m']:.3g} m")
        fig.savefig(args.figure, dpi=150)
        print(f"wrote {args.figure}")


if __name__ == "__main__":
    main()
