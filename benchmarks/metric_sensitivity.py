"""What SE_RMS^(1), eta_1 and NSE measure, and how they move with their choices.

For an analysed sweep run (``slipdamp run ... --out RUN``) prints:

* the strain energy's mean and its band RMS (Eq. 25's formula) around f1,
  2 f1 and 3 f1: a mode vibrating at f1 has its strain energy at 0 and 2 f1,
  so the band at f1 holds what is left of the cross terms;
* SE_RMS^(1) and eta_1 for the PSD windows hann (the default), boxcar and
  tukey, and for band half-widths 0.05, 0.1 (the paper's) and 0.2;
* with ``--nse DAMAGED PRISTINE`` pairs (repeatable), NSE of each pair, to
  show what moves it (e.g. the same case at mu = 0 and mu = 1.1).

Usage::

    python benchmarks/metric_sensitivity.py RUN [--nse RUN_A PRISTINE ...]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from slipdamp.analysis.energy import nse, se_rms_band
from slipdamp.record import results

WINDOWS = ("hann", "boxcar", ("tukey", 0.25))
HALF_WIDTHS = (0.05, 0.1, 0.2)


def _record(run: Path):
    rec = results.read(run / "results.h5", ["time", "energy/strain", "energy/friction"])
    t = rec["time"]
    return rec["energy/strain"], 1.0 / (t[1] - t[0]), rec


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", type=Path)
    ap.add_argument("--nse", nargs=2, action="append", default=[], type=Path,
                    metavar=("DAMAGED", "PRISTINE"))
    args = ap.parse_args()
    a = json.loads((args.run / "analysis.json").read_text())
    f1 = a["f1_hz"]
    s_1 = a["s_hyst_j"][0]
    se, fs, _ = _record(args.run)
    print(f"run {args.run}: f1 = {f1:.3f} Hz, S_hyst,1 = {s_1:.4g} J")
    print()
    print("| quantity | J |")
    print("| --- | --- |")
    print(f"| mean strain energy | {se.mean():.4g} |")
    for n in (1, 2, 3):
        print(f"| band RMS around {n} f1 (Eq. 25 formula, hann, h = 0.1) | "
              f"{se_rms_band(se, fs, n * f1, half_width=0.1 / n):.4g} |")
    print()
    print("| window | half-width | SE_RMS^(1) (J) | eta_1 |")
    print("| --- | --- | --- | --- |")
    for w in WINDOWS:
        for h in HALF_WIDTHS:
            v = se_rms_band(se, fs, f1, half_width=h, window=w)
            name = w if isinstance(w, str) else f"{w[0]} {w[1]}"
            print(f"| {name} | {h} | {v:.4g} | {s_1 / v:.4g} |")
    if args.nse:
        print()
        print("| damaged | pristine | NSE | FDE (J) |")
        print("| --- | --- | --- | --- |")
        for d, p in args.nse:
            sd, fsd, rd = _record(d)
            sp, _, _ = _record(p)
            print(f"| {d} | {p} | {nse(sd, sp, fsd):.5f} | {rd['energy/friction'][-1]:.4g} |")


if __name__ == "__main__":
    main()
