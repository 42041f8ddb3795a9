"""Convergence of the nonlinear modes in the harmonics H and the AFT time samples N.

Two studies, printed as markdown tables (BLAS on one thread, one solve at a time):

1. ``jenkins``: the 1-DOF Jenkins oscillator (m = 1, k = 1, Jenkins kt = 1,
   fs = 0.1, so x_s = fs / kt = 0.1) at X = 2 x_s and 10 x_s, X the first
   harmonic's amplitude.

   * harmonics [1] at N = 32 .. 1024: the EPMC omega and zeta against the
     one-harmonic closed form (describing function)

         theta* = arccos(1 - 2 x_s / X),  k_J = (kt / pi)(theta* - sin(2 theta*) / 2),
         omega^2 = k + k_J,  D = 4 fs (X - x_s),  zeta = D / (2 pi omega^2 X^2),

     the error of the AFT's sampling of the stick-slip switches alone, and its
     observed order p = log2(|e(N / 2)| / |e(N)|);
   * odd harmonic sets [1], [1, 3], ..., [1, 3, .., 15] at N = 512: the change
     of omega and zeta against the richest set (the multi-harmonic correction)
     and the third harmonic's content |X_3| / |X_1|.

2. ``beam``: transverse-20 with a clamping pressure (default 0.01 MPa), the
   reduced debonded FE model of nonlinear/fe.py.  Per mode (default B1 and
   T1), amplitudes picked from the automatic levels (fe.default_amplitudes):
   a stuck one (the level nearest 10 x the lowest, where the linear shape's
   largest pair slip is 0.1 gamma_crit), the damping peak of an EPMC backbone
   at the default harmonics over all levels, and the largest level (for T1
   by default only the peak, ``--other-levels``).  Each amplitude is solved on
   its own from the linear mode (no continuation, so that each row's wall
   time is that of one EPMC solve and the result does not depend on the
   ladder of levels; a solve that fails is retried by continuation over the
   ``--ladder`` automatic levels below, "ladder" in the conv column):

   * H = 1, 2, 3, 5, 7 (harmonics 0..H) at the default N = max(64, 16 H),
     relative to H = 7; check rows after the reference (``--checks``: 0..7
     at N = 256, 0..9, 0..11, and the odd sets 0, 1, 3, .., 15 and .., 19,
     which are cheaper and exact where the even harmonics vanish, as at
     micro-slip without opening; for T1 ``--other-checks``, 0..7 at N = 256
     and 0..11) are relative to H = 7 as well;
   * N = 32, 64, 128, 256 at H = 3, relative to N = 256.

   A configuration whose estimated cost (from the finished one of the largest
   n_coeff^2 N^2, scaled by n_coeff^2 N^2) exceeds ``--budget`` seconds for
   all its levels is skipped and says so.

Usage::

    .venv/bin/python benchmarks/nonlinear_convergence.py                 # both, ~15 min
    .venv/bin/python benchmarks/nonlinear_convergence.py --part jenkins  # seconds
    .venv/bin/python benchmarks/nonlinear_convergence.py --part beam --modes B1 \\
        [--clamping-mpa 0.01] [--levels 30] [--budget 180] [--checks 9 odd15@512]

(``--checks`` with nothing after it: no check rows.)
"""

from __future__ import annotations

import argparse
import math
import platform
import time
from dataclasses import dataclass

import numpy as np
from threadpoolctl import threadpool_limits

from slipdamp.config import case_config
from slipdamp.model import build_model
from slipdamp.nonlinear import Harmonics, Jenkins, System, epmc
from slipdamp.nonlinear.fe import (
    SLIP_LOW,
    default_amplitudes,
    fe_system,
    mode_index,
    stuck_mode_labels,
)

# ------------------------------------------------------------------ output


def table(headers: list[str], rows: list[list[str]]) -> str:
    """A markdown table, columns padded to their widest cell."""
    cells = [headers, *rows]
    w = [max(len(r[i]) for r in cells) for i in range(len(headers))]

    def line(r: list[str]) -> str:
        return "| " + " | ".join(c.rjust(w[i]) for i, c in enumerate(r)) + " |"

    return "\n".join([line(headers), "|" + "|".join("-" * (x + 1) + ":" for x in w) + "|",
                      *map(line, rows)])


def rel(x: float, ref: float, floor: float = 0.0) -> str:
    """x / ref - 1 in e-notation; "-" where |ref| <= floor (no meaningful relative change)."""
    if not (math.isfinite(x) and math.isfinite(ref)) or abs(ref) <= floor:
        return "-"
    return f"{x / ref - 1.0:+.2e}"


#: damping ratios below this are "stuck" (round-off of a zero dissipation): no relative change
ZETA_FLOOR = 1e-12

# ------------------------------------------------------------ 1. Jenkins

K, KT, FS = 1.0, 1.0, 0.1  # N/m, N/m, N
XS = FS / KT  # m, slip displacement
JENKINS_X = (2.0, 10.0)  # amplitudes in units of x_s
JENKINS_N = (32, 64, 128, 256, 512, 1024)
JENKINS_SETS = ([1], [1, 3], [1, 3, 5], [1, 3, 5, 7], list(range(1, 16, 2)))
JENKINS_SET_N = 512


def jenkins_closed_form(X: float) -> tuple[float, float]:
    """One-harmonic omega (rad/s) and zeta of the Jenkins oscillator at amplitude X > x_s."""
    th = math.acos(1.0 - 2.0 * XS / X)
    w2 = K + KT / math.pi * (th - math.sin(2.0 * th) / 2.0)
    return math.sqrt(w2), 4.0 * FS * (X - XS) / (2.0 * math.pi * w2 * X**2)


def jenkins_system() -> System:
    return System(np.eye(1), K * np.eye(1)).add(Jenkins([1.0], KT, FS))


def jenkins_study() -> None:
    s = jenkins_system()
    print(f"## Jenkins oscillator: m = 1, k = {K:g}, kt = {KT:g}, fs = {FS:g} (x_s = {XS:g})\n")
    print("### Harmonics [1]: EPMC against the one-harmonic closed form, against N\n")
    print("p = log2(|e(N/2)| / |e(N)|), the observed order of the AFT sampling error.\n")
    for xr in JENKINS_X:
        X = xr * XS
        w_ref, z_ref = jenkins_closed_form(X)
        rows, prev = [], None
        for N in JENKINS_N:
            t0 = time.perf_counter()
            b = epmc(s, amplitudes=[X], harmonics=[1], n_time=N)
            dt = time.perf_counter() - t0
            ew, ez = b.omega[0] / w_ref - 1.0, b.zeta[0] / z_ref - 1.0
            rows.append([str(N), f"{b.omega[0]:.10f}", f"{ew:+.2e}",
                         _order(ew, prev[0]) if prev else "-", f"{b.zeta[0]:.8e}", f"{ez:+.2e}",
                         _order(ez, prev[1]) if prev else "-",
                         "yes" if b.converged[0] else "NO", f"{dt:.2f}"])
            prev = (ew, ez)
        print(f"X = {xr:g} x_s: closed form omega = {w_ref:.10f} rad/s, zeta = {z_ref:.8e}\n")
        print(table(["N", "omega [rad/s]", "e_omega", "p", "zeta", "e_zeta", "p", "conv",
                     "wall [s]"], rows))
        print()
    print(f"### Odd harmonic sets at N = {JENKINS_SET_N}: change against "
          f"{JENKINS_SETS[-1]}\n")
    for xr in JENKINS_X:
        X = xr * XS
        w_cf, z_cf = jenkins_closed_form(X)
        res = []
        for hs in JENKINS_SETS:
            t0 = time.perf_counter()
            b = epmc(s, amplitudes=[X], harmonics=hs, n_time=JENKINS_SET_N)
            dt = time.perf_counter() - t0
            x3 = f"{b.harmonic_content(3)[0]:.3e}" if 3 in hs else "-"
            res.append((hs, b.omega[0], b.zeta[0], x3, bool(b.converged[0]), dt))
        w_ref, z_ref = res[-1][1], res[-1][2]
        rows = [[_set_name(hs), f"{w:.10f}", rel(w, w_ref), rel(w, w_cf), f"{z:.8e}",
                 rel(z, z_ref), rel(z, z_cf), x3, "yes" if ok else "NO", f"{dt:.2f}"]
                for hs, w, z, x3, ok, dt in res]
        print(f"X = {xr:g} x_s (first-harmonic amplitude)\n")
        print(table(["harmonics", "omega [rad/s]", "d_omega (vs richest)", "vs closed form",
                     "zeta", "d_zeta (vs richest)", "vs closed form", "|X3|/|X1|", "conv",
                     "wall [s]"], rows))
        print()


def _order(e: float, e0: float) -> str:
    """log2(|e0| / |e|): the observed order of an error e0 at N / 2 and e at N."""
    return f"{math.log2(abs(e0) / abs(e)):.2f}" if e and e0 else "-"


def _set_name(hs: list[int]) -> str:
    return str(hs) if len(hs) <= 4 else f"[{hs[0]}, {hs[1]}, .., {hs[-1]}]"

# -------------------------------------------------------------- 2. the beam


@dataclass(frozen=True)
class Level:
    name: str  #: "stick", "peak", "largest"
    index: int  #: among the automatic levels
    a: float  #: modal amplitude (kg^0.5 m)


@dataclass(frozen=True)
class Solve:
    omega: float
    zeta: float
    converged: str  #: "yes", "ladder" (converged by continuation, run_config) or "NO"
    wall_s: float


@dataclass(frozen=True)
class Config:
    """A harmonic set and N; ``spec`` "H" (0..H), "oddH" (0, 1, 3, .., H), either
    with "@N" (default N: harmonics.py)."""

    spec: str

    @property
    def harmonics(self) -> Harmonics:
        h, _, n = self.spec.partition("@")
        orders = [0, *range(1, int(h[3:]) + 1, 2)] if h.startswith("odd") else int(h)
        return Harmonics.of(orders, int(n) if n else None)

    @property
    def set_name(self) -> str:
        o = self.harmonics.orders
        if o == tuple(range(o[-1] + 1)):
            return f"0..{o[-1]}"
        return ",".join(map(str, o)) if len(o) <= 4 else f"0,1,3,..,{o[-1]}"

    @property
    def cost(self) -> float:
        """n_coeff^2 N^2, the model of :func:`_estimate`."""
        h = self.harmonics
        return float(h.n_coeff * h.n_time) ** 2


def pick_levels(fe, mode: int, levels: int, harmonics: int, names: list[str]):
    """The automatic levels, the scanning backbone, and the picked levels."""
    a = default_amplitudes(fe, mode, levels)
    t0 = time.perf_counter()
    scan = epmc(fe.system, mode=mode, amplitudes=a, harmonics=harmonics)
    t_scan = time.perf_counter() - t0
    i_stick = int(np.argmin(np.abs(np.log(a / (10.0 * a[0])))))
    i_peak = int(np.argmax(np.where(scan.converged, scan.zeta, -np.inf)))
    idx = {"stick": i_stick, "peak": i_peak, "largest": a.size - 1}
    return a, scan, t_scan, [Level(n, idx[n], float(a[idx[n]])) for n in names]


def run_config(fe, mode: int, levels: list[Level], a_auto: np.ndarray, c: Config,
               ladder: int) -> list[Solve]:
    """Each level from the linear mode; one whose Newton solve fails is solved again by
    continuation over the ``ladder`` automatic levels below it (the wall time counts
    both)."""
    out = []
    for lv in levels:
        t0 = time.perf_counter()
        b = epmc(fe.system, mode=mode, amplitudes=[lv.a], harmonics=c.harmonics)
        how = "yes" if b.converged[0] else "NO"
        if not b.converged[0] and ladder and lv.index:
            b = epmc(fe.system, mode=mode, harmonics=c.harmonics,
                     amplitudes=a_auto[max(0, lv.index - ladder): lv.index + 1])
            how = "ladder" if b.converged[-1] else "NO"
        out.append(Solve(float(b.omega[-1]), float(b.zeta[-1]), how,
                         time.perf_counter() - t0))
    return out


def sweep(fe, mode: int, levels: list[Level], a_auto: np.ndarray, configs: list[Config],
          ref: Config, args, done: dict) -> dict[Config, list[Solve] | str]:
    """Solve every configuration (``done`` caches across sweeps, by harmonic set and N);
    a string in place of the solves says why it was skipped."""
    out: dict[Config, list[Solve] | str] = {}
    order = [ref] + [c for c in configs if c != ref]  # the reference first: it is needed
    for c in order:
        key = c.harmonics
        if key not in done:
            est = _estimate(c, done)
            if est is not None and est > args.budget and c != ref:
                done[key] = f"skipped: estimated {est:.0f} s > budget {args.budget:.0f} s"
            else:
                done[key] = (run_config(fe, mode, levels, a_auto, c, args.ladder), c)
        v = done[key]
        out[c] = v if isinstance(v, str) else v[0]
    return out


def _estimate(c: Config, done: dict) -> float | None:
    """Cost of ``c``, scaled from the finished configuration of the largest n_coeff^2 N^2
    (measured: the time grows about as N^2 and more slowly than n_coeff^2)."""
    runs = [v for v in done.values() if not isinstance(v, str)]
    if not runs:
        return None
    solves, c0 = max(runs, key=lambda v: v[1].cost)
    return sum(s.wall_s for s in solves) * c.cost / c0.cost


def sweep_table(levels: list[Level], configs: list[Config], ref: Config,
                res: dict[Config, list[Solve] | str]) -> str:
    r = res[ref]
    assert not isinstance(r, str)
    rows = []
    for k, lv in enumerate(levels):
        for c in configs:
            v = res[c]
            head = [f"{lv.name} ({lv.index})", f"{lv.a:.3e}", c.set_name,
                    str(c.harmonics.n_time)]
            if isinstance(v, str):
                rows.append(head + [v, "", "", "", "", ""])
                continue
            s, s0 = v[k], r[k]
            f, f0 = s.omega / (2 * np.pi), s0.omega / (2 * np.pi)
            rows.append(head + [f"{f:.6f}", rel(f, f0), f"{s.zeta:.5e}",
                                rel(s.zeta, s0.zeta, ZETA_FLOOR),
                                s.converged, f"{s.wall_s:.1f}"])
    return table(["level (index)", "a [kg^0.5 m]", "harmonics", "N", "f [Hz]", "df/f",
                  "zeta", "dzeta/zeta", "conv", "wall [s]"], rows)


def beam_study(args) -> None:
    cfg = case_config(args.case, [f"contact.clamping_pressure_mpa={args.clamping_mpa}"])
    model = build_model(cfg)
    t0 = time.perf_counter()
    fe = fe_system(cfg, model, references=False)
    print(f"## {args.case}, clamping {args.clamping_mpa:g} MPa: {fe.n} coordinates "
          f"({fe.n_modes} open modes below {fe.cutoff_hz:g} Hz, {fe.n_pairs} pairs), "
          f"reduction {time.perf_counter() - t0:.1f} s\n")
    labels = stuck_mode_labels(fe, model)
    f_all = fe.system.stuck_modes().omega[: len(labels)] / (2 * np.pi)
    modes = ", ".join(f"{lb} {f:.1f}" for lb, f in zip(labels, f_all, strict=True))
    print(f"Stuck modes [Hz]: {modes}\n")
    h_cfg = [Config(str(h)) for h in args.harmonics]
    h_ref = h_cfg[-1]
    n_cfg = [Config(f"{args.n_harmonics}@{n}") for n in args.n_time]
    n_ref = n_cfg[-1]
    for label in args.modes:
        mode = mode_index(fe, model, label)
        names = ["stick", "peak", "largest"] if label == "B1" else args.other_levels
        checks = [Config(c) for c in (args.checks if label == "B1" else args.other_checks)]
        a, scan, t_scan, levels = pick_levels(fe, mode, args.levels, args.scan_harmonics, names)
        f_stuck = f_all[mode]
        lv_f = next((lv for lv in levels if lv.name == "peak"), levels[0])
        f_pk = scan.omega[lv_f.index] / (2 * np.pi)
        print(f"### {label} (stuck mode {mode + 1}, {f_stuck:.4f} Hz)\n")
        near = [f"{h} ({h * f_pk:.0f} Hz): {lb} {d:+.1%}" for h in range(2, 20)
                for lb, d in [_near(h * f_pk, labels, f_all)] if abs(d) < NEAR]
        print(f"Harmonics h of the {lv_f.name} frequency {f_pk:.2f} Hz within {NEAR:.0%} of a "
              f"stuck mode (h <= 19): " + ("; ".join(near) or "none")
              + f"; h >= {math.floor(fe.cutoff_hz / f_pk) + 1} lie above the cut-off "
              f"{fe.cutoff_hz:g} Hz (no kept mode there)\n")
        print(f"Automatic levels: {a.size}, {a[0]:.3e} .. {a[-1]:.3e} kg^0.5 m; scanning "
              f"backbone at harmonics 0..{args.scan_harmonics} (default N): "
              f"{int(scan.converged.sum())}/{a.size} converged, {t_scan:.1f} s.  Picked:\n")
        rows = [[lv.name, str(lv.index), f"{lv.a:.3e}",
                 f"{SLIP_LOW * lv.a / a[0]:.3g}",
                 f"{scan.omega[lv.index] / (2 * np.pi):.6f}", f"{scan.zeta[lv.index]:.5e}"]
                for lv in levels]
        print(table(["level", "index", "a [kg^0.5 m]", "max pair slip / gamma_crit (linear)",
                     "f [Hz] (scan)", "zeta (scan)"], rows))
        print()
        done: dict = {}
        t0 = time.perf_counter()
        res = sweep(fe, mode, levels, a, h_cfg + checks, h_ref, args, done)
        print(f"#### {label}: harmonics 0..H at the default N, relative to {h_ref.set_name} "
              f"(N = {h_ref.harmonics.n_time})"
              + (f"; the rows after {h_ref.set_name} are checks" if checks else "") + "\n")
        print(sweep_table(levels, h_cfg + checks, h_ref, res))
        print()
        res = sweep(fe, mode, levels, a, n_cfg, n_ref, args, done)
        print(f"#### {label}: AFT samples N at harmonics {n_ref.set_name}, relative to "
              f"N = {n_ref.harmonics.n_time}\n")
        print(sweep_table(levels, n_cfg, n_ref, res))
        print(f"\n{label}: {time.perf_counter() - t0:.0f} s for the sweeps\n")


def _near(f: float, labels: list[str], f_all: np.ndarray) -> tuple[str, float]:
    """The stuck mode nearest frequency f and its relative distance."""
    k = int(np.argmin(np.abs(f_all / f - 1.0)))
    return labels[k], float(f_all[k] / f - 1.0)


#: a harmonic this close to a stuck mode is reported as near-resonant
NEAR = 0.05


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--part", choices=("all", "jenkins", "beam"), default="all")
    ap.add_argument("--case", default="transverse-20")
    ap.add_argument("--clamping-mpa", type=float, default=0.01)
    ap.add_argument("--modes", nargs="+", default=["B1", "T1"])
    ap.add_argument("--other-levels", nargs="+", default=["peak"],
                    choices=("stick", "peak", "largest"),
                    help="levels of the modes other than B1 (B1: all three)")
    ap.add_argument("--levels", type=int, default=30, help="automatic amplitude levels")
    ap.add_argument("--scan-harmonics", type=int, default=3,
                    help="harmonics 0..H of the backbone that finds the damping peak")
    ap.add_argument("--harmonics", type=int, nargs="+", default=[1, 2, 3, 5, 7],
                    help="H of the harmonic sweep (0..H, default N); the last is the reference")
    ap.add_argument("--checks", nargs="*", default=["7@256", "9", "11", "odd15", "odd19"],
                    help="check rows after the reference: H (0..H), oddH (0, 1, 3, .., H), "
                         "either with @N")
    ap.add_argument("--other-checks", nargs="*", default=["7@256", "11"],
                    help="check rows of the modes other than B1 (T1: 0..9 needs the ladder, "
                         "~4 min; its odd sets lie above the cut-off)")
    ap.add_argument("--n-time", type=int, nargs="+", default=[32, 64, 128, 256],
                    help="N of the sample sweep; the last is the reference")
    ap.add_argument("--n-harmonics", type=int, default=3, help="H of the N sweep")
    ap.add_argument("--budget", type=float, default=180.0,
                    help="skip a configuration (all its levels) estimated above this (s)")
    ap.add_argument("--ladder", type=int, default=4,
                    help="a failed solve is retried by continuation over this many levels below")
    args = ap.parse_args()
    print(f"# Nonlinear-mode convergence in H and N ({platform.node()}, "
          f"{platform.processor() or platform.machine()}, BLAS 1 thread)\n")
    t0 = time.perf_counter()
    with threadpool_limits(1, user_api="blas"):
        if args.part in ("all", "jenkins"):
            jenkins_study()
        if args.part in ("all", "beam"):
            beam_study(args)
    print(f"total wall time {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
