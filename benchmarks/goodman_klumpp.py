"""Verification: frictional slip damping of a two-layer cantilever (Goodman & Klumpp 1956).

Two identical layers (thickness h each, width b, length L) are pressed
together by a uniform clamping pressure p over the whole interface (Coulomb
friction mu) and bonded only at the clamp; the tip force P(t) = P0 sin(2 pi f t)
is cycled slowly.  Elementary beam theory (docs/goodman_klumpp.md) gives

    P_cr = 4 mu p b h / 3                                  slip onset
    D    = 8 mu p L^3 (P0 - P_cr) / (E h^2)  (P0 > P_cr)   loss per cycle
         = P_cr (P0 - P_cr) L^3 / (2 E I1),  I1 = b h^3 / 12
    p_opt = 3 P0 / (8 mu b h),  D_max = 3 P0^2 L^3 / (2 E b h^3)

and D = 0 for p >= 2 p_opt (no slip).  This script runs slipdamp's explicit
solver for a few pressures around p_opt, measures the friction work (FDE) over
one steady cycle [T, 2T] after a settling cycle, prints the table and writes
docs/figures/goodman_klumpp.png (loss per cycle versus pressure, closed form
and FE, and the hysteresis loop at the optimum).

FE model: L = 100 mm, b = 10 mm, 2 + 2 mm aluminium (E = 69 GPa), nu = 0
(beam theory has no anticlastic coupling), mu = 0.5, P0 = 10 N, interface
fully debonded (only the clamp nodes at x = 0 are shared).  The tip load is
split P/2 + P/2 onto the two layers at (L, b/2, h) -- the z dofs of the lower
and the upper twin of the tip interface pair (helper :func:`split_tip_load`;
slipdamp itself loads one node).  Quasi-static: f = 5 Hz against B1 = 322 Hz
(stuck) / 161 Hz (slipping); mass-proportional Rayleigh damping alpha = 400/s
(20 % of critical at 161 Hz; at 5 Hz its force is ~1 % of the elastic force)
damps the ringing that every stick/slip switch starts.

    .venv/bin/python benchmarks/goodman_klumpp.py            # 7 pressures, ~10 min 1 thread
    .venv/bin/python benchmarks/goodman_klumpp.py --checks   # + sensitivity runs (~5 min)
    .venv/bin/python benchmarks/goodman_klumpp.py --pressures 1.0 --no-figure

Set NUMBA_NUM_THREADS to limit the cores the kernel uses.
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from slipdamp.config import case_config
from slipdamp.contact.law import CAPPED
from slipdamp.contact.states import OPEN, SLIP, STICK
from slipdamp.model import build_model
from slipdamp.record import schema
from slipdamp.solver.explicit import advance, initial_state, prepare

ROOT = Path(__file__).resolve().parents[1]
FIGURE = ROOT / "docs" / "figures" / "goodman_klumpp.png"


@dataclass(frozen=True)
class Beam:
    """Two identical layers; SI units."""

    length: float = 0.100
    width: float = 0.010
    h: float = 0.002  # thickness of ONE layer
    E: float = 69e9
    rho: float = 2766.0
    mu: float = 0.5
    P0: float = 10.0

    @property
    def I1(self) -> float:
        return self.width * self.h**3 / 12.0

    def p_crit_load(self, p: float) -> float:
        """Tip load at slip onset, P_cr = 4 mu p b h / 3 (N)."""
        return 4.0 * self.mu * p * self.width * self.h / 3.0

    def loss(self, p):
        """Closed-form energy loss per cycle D(p) (J), vectorised over p (Pa)."""
        p = np.asarray(p, dtype=float)
        pc = 4.0 * self.mu * p * self.width * self.h / 3.0
        return np.where(pc < self.P0, pc * (self.P0 - pc) * self.length**3 / (2 * self.E * self.I1),
                        0.0)

    @property
    def p_opt(self) -> float:
        """Pressure of maximum loss, 3 P0 / (8 mu b h) (Pa): P_cr(p_opt) = P0 / 2."""
        return 3.0 * self.P0 / (8.0 * self.mu * self.width * self.h)

    @property
    def loss_max(self) -> float:
        return 3.0 * self.P0**2 * self.length**3 / (2.0 * self.E * self.width * self.h**3)

    def compliances(self) -> tuple[float, float]:
        """Tip compliance stuck (bonded, I = 8 I1) and slipping (two free layers, 2 I1), m/N."""
        L3 = self.length**3
        return L3 / (3 * self.E * 8 * self.I1), L3 / (3 * self.E * 2 * self.I1)

    def loop(self, p: float) -> tuple[np.ndarray, np.ndarray]:
        """Closed-form steady loop (P, u_tip) as a closed polygon (N, m)."""
        cb, cs = self.compliances()
        pc = min(self.p_crit_load(p), self.P0)
        U = cb * pc + cs * (self.P0 - pc)
        P = np.array([-self.P0, -self.P0 + 2 * pc, self.P0, self.P0 - 2 * pc, -self.P0])
        u = np.array([-U, -U + 2 * cb * pc, U, U - 2 * cb * pc, -U])
        return P, u


@dataclass(frozen=True)
class Run:
    """FE settings (frequency, damping, contact, mesh)."""

    nx: int = 50
    ny: int = 2
    nz: int = 1
    freq_hz: float = 5.0
    alpha: float = 400.0
    elastic_slip_mm: float = 1e-4
    penalty_scale: float = 1.0
    tip_load: str = "split"  # "split" (P/2 per layer) or "top" (one node, top surface)
    settle_cycles: float = 1.0
    sample_rate_hz: float = 2000.0


def gk_config(beam: Beam, run: Run, p: float):
    """slipdamp config of the Goodman-Klumpp beam at clamping pressure p (Pa)."""
    L, W, h = beam.length * 1e3, beam.width * 1e3, beam.h * 1e3
    ov = [
        f"geometry.length_mm={L}",
        f"geometry.width_mm={W}",
        f"geometry.layers_mm=[{h}, {h}]",
        f"material.youngs_modulus_gpa={beam.E / 1e9}",
        f"material.density_kg_m3={beam.rho}",
        "material.poisson_ratio=0.0",
        f"mesh.nx={run.nx}",
        f"mesh.ny={run.ny}",
        f"mesh.nz_per_layer=[{run.nz}, {run.nz}]",
        f"debond=[{{interface = 1, x_mm = [0.0, {L}], y_mm = [0.0, {W}]}}]",
        f"contact.mu={beam.mu}",
        f"contact.elastic_slip_mm={run.elastic_slip_mm}",
        f"contact.penalty_scale={run.penalty_scale}",
        f"contact.clamping_pressure_mpa={p / 1e6!r}",
        "excitation.kind='harmonic'",
        f"excitation.frequency_hz={run.freq_hz}",
        f"excitation.amplitude_n={beam.P0}",
        f"excitation.f_end_hz={run.sample_rate_hz / 4}",
        f"excitation.duration_s={(run.settle_cycles + 1.0) / run.freq_hz!r}",
        f"excitation.point_mm=[{L}, {W / 2}, {2 * h}]",
        f"output.sample_rate_hz={run.sample_rate_hz}",
        f"solver.rayleigh_alpha_per_s={run.alpha}",
    ]
    return case_config("pristine", ov)


def tip_pair(model, beam: Beam) -> int:
    """Index of the contact pair at the tip, mid-width."""
    X = model.mesh.nodes[model.pairs.lower]
    hit = np.isclose(X[:, 0], beam.length) & np.isclose(X[:, 1], beam.width / 2)
    if not hit.any():
        raise ValueError("no interface pair at (L, W/2): mesh.ny must be even")
    return int(np.flatnonzero(hit)[0])


def split_tip_load(problem, model, beam: Beam):
    """Problem whose tip force goes half to each layer at (L, W/2, h), along z.

    The kernel applies F(t) * load_dir[c] to dof load_dofs[c] (c = 0..2) and
    books the work the same way, so three arbitrary dofs can share the load:
    the z dofs of the lower and upper twin of the tip pair get 1/2 each.  Each
    layer then carries its beam-theory share P/2 and the contact does not have
    to pass the load through the interface (with the load on the top face, an
    upward force must be carried by the clamping pressure near the tip).
    """
    k = tip_pair(model, beam)
    lo, up = int(model.pairs.lower[k]), int(model.pairs.upper[k])
    load = problem.load._replace(
        dofs=np.array([3 * lo + 2, 3 * up + 2, 3 * up + 2]),
        direction=np.array([0.5, 0.5, 0.0]),
        out_dof=3 * up + 2,
    )
    return dataclasses.replace(problem, load=load)


def advance_all(problem, state):
    """advance() to the end of the run; the records of every sample."""
    return advance(problem, state, problem.grid.n_samples - state.sample).buffers


def slip_onset(rec, model, beam: Beam, run: Run, fs: float):
    """Load change from the extreme (N) at which pairs on the mid-width line start slipping.

    Looks at the half cycle after the first load extreme of the measured cycle
    (t = (settle + 1/4) T): the first sample, after it has stuck, at which each pair slips.
    Returns (x of the pairs in m, load drop in N, NaN where a pair never slips).
    """
    T = 1.0 / run.freq_hz
    i_peak = int(round((run.settle_cycles + 0.25) * T * fs))
    i_end = int(round((run.settle_cycles + 0.75) * T * fs))
    X = model.mesh.nodes[model.pairs.lower]
    line = np.flatnonzero(np.isclose(X[:, 1], beam.width / 2))
    line = line[np.argsort(X[line, 0])]
    st = rec.state[i_peak:i_end + 1, line]
    t = (i_peak + np.arange(st.shape[0])) / fs
    s_ext = np.sin(2 * np.pi * (run.settle_cycles + 0.25))
    drop = beam.P0 * np.abs(s_ext - np.sin(2 * np.pi * run.freq_hz * t))
    # slip continues up to the extreme: take the first SLIP after the pair has stuck
    stuck = np.maximum.accumulate(st == STICK, axis=0)
    reslip = (st == SLIP) & stuck
    first = np.argmax(reslip, axis=0)
    d = drop[first].astype(float)
    d[~reslip.any(axis=0)] = np.nan
    return X[line, 0], d


def run_case(beam: Beam, run: Run, p: float) -> dict:
    """One FE run at clamping pressure p (Pa): loss per cycle and diagnostics."""
    t0 = time.perf_counter()
    cfg = gk_config(beam, run, p)
    model = build_model(cfg)
    problem = prepare(cfg, model)
    if run.tip_load == "split":
        problem = split_tip_load(problem, model, beam)
    state = initial_state(model, problem)
    t1 = time.perf_counter()
    rec = advance_all(problem, state)
    wall = time.perf_counter() - t1
    fs = problem.grid.sample_rate
    T = 1.0 / run.freq_hz
    i0 = int(round(run.settle_cycles * T * fs))
    i1 = int(round((run.settle_cycles + 1.0) * T * fs))
    e = rec.energy
    cyc = slice(i0, i1 + 1)
    x_on, drop_on = slip_onset(rec, model, beam, run, fs)

    def change(column):
        return float(e[i1, column] - e[i0, column])

    return {
        "p": p,
        "D_fe": change(schema.FRICTION),
        "D_cf": float(beam.loss(p)),
        "W_ext": change(schema.EXTERNAL_WORK),
        "E_visc": change(schema.VISCOUS),
        "open_max": float((rec.counts[cyc, OPEN] / rec.counts[cyc].sum(axis=1)).max()),
        "capped": float(state.arrays.work[CAPPED]),
        "F": rec.filtered[cyc, schema.CH_FORCE].copy(),
        "u": rec.filtered[cyc, schema.CH_DISPLACEMENT].copy(),
        "x_onset": x_on,
        "drop_onset": drop_on,
        "n_steps": problem.grid.n_steps,
        "dt": problem.grid.dt,
        "dofs": model.n_dofs,
        "setup_s": t1 - t0,
        "wall_s": wall,
    }


def rel(a: float, b: float) -> float:
    return 100.0 * (a / b - 1.0) if b else float("nan")


def print_table(beam: Beam, rows: list[dict]) -> None:
    print(f"{'p MPa':>8} {'p/p_opt':>7} {'P_cr N':>7} {'D_cf mJ':>8} {'D_FE mJ':>8} "
          f"{'err %':>6} {'W_ext mJ':>8} {'E_visc mJ':>9} {'open':>5} {'wall s':>6}")
    for r in rows:
        print(f"{r['p'] / 1e6:8.4f} {r['p'] / beam.p_opt:7.3f} {beam.p_crit_load(r['p']):7.3f} "
              f"{1e3 * r['D_cf']:8.3f} {1e3 * r['D_fe']:8.3f} {rel(r['D_fe'], r['D_cf']):+6.2f} "
              f"{1e3 * r['W_ext']:8.3f} {1e3 * r['E_visc']:9.3f} {r['open_max']:5.2f} "
              f"{r['wall_s']:6.1f}")


def print_onset(beam: Beam, r: dict) -> None:
    """Load drop at slip onset along x (theory: 2 P_cr at every x)."""
    x, d = r["x_onset"], r["drop_onset"]
    pick = [0, 1, 2, len(x) // 4, len(x) // 2, 3 * len(x) // 4, len(x) - 2, len(x) - 1]
    cells = ", ".join(f"x={1e3 * x[i]:.0f}mm: {d[i]:.2f}" for i in sorted(set(pick)))
    print(f"  slip onset at p/p_opt = {r['p'] / beam.p_opt:.2f}, load drop from peak (N) "
          f"[theory 2 P_cr = {2 * beam.p_crit_load(r['p']):.2f} at every x]: {cells}")


def write_figure(beam: Beam, rows: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    p = np.linspace(0.0, 2.2 * beam.p_opt, 400)
    fig, (a, b) = plt.subplots(1, 2, figsize=(10.5, 4.2), constrained_layout=True)
    a.plot(p / 1e6, 1e3 * beam.loss(p), "k-", label="closed form (beam theory, Goodman & Klumpp)")
    a.plot([r["p"] / 1e6 for r in rows], [1e3 * r["D_fe"] for r in rows], "o", color="C3",
           label="slipdamp FE (friction work, 1 cycle)")
    a.axvline(beam.p_opt / 1e6, color="0.6", lw=0.8, ls="--")
    a.annotate(r"$p_{opt} = 3P_0/(8\mu b h)$", (beam.p_opt / 1e6, 1e3 * beam.loss_max),
               xytext=(6, -28), textcoords="offset points", fontsize=8)
    a.set_xlabel("clamping pressure p (MPa)")
    a.set_ylabel("energy loss per cycle D (mJ)")
    a.set_title(f"L = {beam.length * 1e3:.0f} mm, 2 x {beam.h * 1e3:.0f} mm, "
                f"b = {beam.width * 1e3:.0f} mm, $\\mu$ = {beam.mu}, $P_0$ = {beam.P0:.0f} N",
                fontsize=9)
    a.set_xlim(0, p[-1] / 1e6)
    a.set_ylim(0, None)
    a.legend(fontsize=8, loc="lower center")
    best = min(rows, key=lambda r: abs(r["p"] / beam.p_opt - 1.0))
    P, u = beam.loop(best["p"])
    b.plot(1e3 * u, P, "k-", label="closed form")
    b.plot(1e3 * best["u"], best["F"], "-", color="C3", lw=1.0, label="FE")
    b.set_xlabel("tip deflection (mm)")
    b.set_ylabel("tip force P (N)")
    b.set_title(f"steady loop (cycle 2) at p = {best['p'] / 1e6:.3f} MPa", fontsize=9)
    b.legend(fontsize=8)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=130)
    print(f"wrote {path}")


def checks(beam: Beam) -> None:
    """Sensitivity at p_opt on a cheaper set-up (nx = 25, f = 10 Hz, alpha = 800 / s)."""
    base = Run(nx=25, freq_hz=10.0, alpha=800.0, settle_cycles=0.5)
    variants = [
        ("baseline (nx 25, f 10 Hz, alpha 800)", base),
        ("elastic slip 1e-3 mm", dataclasses.replace(base, elastic_slip_mm=1e-3)),
        ("elastic slip 1e-5 mm", dataclasses.replace(base, elastic_slip_mm=1e-5)),
        ("penalty_scale 0.1", dataclasses.replace(base, penalty_scale=0.1)),
        ("penalty_scale 10", dataclasses.replace(base, penalty_scale=10.0)),
        ("nz 2 per layer", dataclasses.replace(base, nz=2)),
        ("nx 50", dataclasses.replace(base, nx=50)),
        ("alpha 400", dataclasses.replace(base, alpha=400.0)),
        ("tip load on the top face (one node)", dataclasses.replace(base, tip_load="top")),
    ]
    print(f"\nsensitivity at p_opt = {beam.p_opt / 1e6:.4f} MPa "
          f"(closed form {1e3 * beam.loss_max:.3f} mJ)")
    print(f"{'variant':<40} {'D_FE mJ':>8} {'err %':>6} {'open':>5} {'dt ns':>6} {'wall s':>6}")
    for name, run in variants:
        r = run_case(beam, run, beam.p_opt)
        print(f"{name:<40} {1e3 * r['D_fe']:8.3f} {rel(r['D_fe'], r['D_cf']):+6.2f} "
              f"{r['open_max']:5.2f} {1e9 * r['dt']:6.1f} {r['wall_s']:6.1f}", flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pressures", type=float, nargs="+",
                    default=[0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 1.75],
                    help="clamping pressures as multiples of p_opt")
    ap.add_argument("--nx", type=int, default=50)
    ap.add_argument("--nz", type=int, default=1, help="elements through each layer")
    ap.add_argument("--freq", type=float, default=5.0, help="load frequency (Hz)")
    ap.add_argument("--alpha", type=float, default=400.0, help="Rayleigh alpha (1/s)")
    ap.add_argument("--elastic-slip-mm", type=float, default=1e-4)
    ap.add_argument("--penalty-scale", type=float, default=1.0)
    ap.add_argument("--tip-load", choices=["split", "top"], default="split")
    ap.add_argument("--checks", action="store_true", help="also run the sensitivity study")
    ap.add_argument("--no-figure", action="store_true")
    ap.add_argument("--figure", type=Path, default=FIGURE)
    args = ap.parse_args()

    beam = Beam()
    run = Run(nx=args.nx, nz=args.nz, freq_hz=args.freq, alpha=args.alpha,
              elastic_slip_mm=args.elastic_slip_mm, penalty_scale=args.penalty_scale,
              tip_load=args.tip_load)
    cb, cs = beam.compliances()
    print(f"beam: L = {beam.length * 1e3:.0f} mm, b = {beam.width * 1e3:.0f} mm, "
          f"2 x {beam.h * 1e3:.0f} mm, E = {beam.E / 1e9:.0f} GPa, nu = 0, mu = {beam.mu}, "
          f"P0 = {beam.P0} N")
    print(f"closed form: p_opt = {beam.p_opt / 1e6:.4f} MPa, D_max = {1e3 * beam.loss_max:.3f} mJ,"
          f" tip compliance stuck {cb * 1e6:.2f} / slipping {cs * 1e6:.2f} um/N")
    print(f"FE: {run}")
    t0 = time.perf_counter()
    rows = []
    for k in args.pressures:
        r = run_case(beam, run, k * beam.p_opt)
        rows.append(r)
        print(f"  p/p_opt = {k:.3f}: D_FE = {1e3 * r['D_fe']:.3f} mJ "
              f"(closed form {1e3 * r['D_cf']:.3f}), {r['dofs']} dofs, {r['n_steps']} steps "
              f"of {1e9 * r['dt']:.0f} ns, {r['wall_s']:.1f} s", flush=True)
    print()
    print_table(beam, rows)
    for r in rows:
        if abs(r["p"] / beam.p_opt - 1.0) < 1e-9 or r is rows[-1]:
            print_onset(beam, r)
    print(f"total wall time {time.perf_counter() - t0:.0f} s")
    if not args.no_figure:
        write_figure(beam, rows, args.figure)
    if args.checks:
        checks(beam)


if __name__ == "__main__":
    main()
