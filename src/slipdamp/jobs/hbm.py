"""The ``slipdamp hbm`` job: the forced response of a debonded beam by harmonic balance.

The model is reduced to a frequency-domain system (nonlinear/fe.py) and driven
by the force F cos(2 pi f t) at the load point along the load direction (in
the system's hybrid coordinates the unit vector of the load-point coordinate,
FESystem.load_index).  For each force amplitude F the periodic response over
harmonics 0..H (0 carries the static clamping offset) is followed from the
first frequency of the band to the second by arc-length continuation, which
passes folds, and every point's stability is Hill's (nonlinear/hbm.py).  The
steps follow the load-point amplitude (``max_step``, ``points_per_peak``,
nonlinear/continuation.py), and each of its peaks and phase resonances is
located along the branch.

The linear references are the receptances |x_load / F| of the same reduced
system with the interface stuck (the tangent K_T of the static equilibrium
with every closed pair stuck) and open (K_r alone: the pairs carry no force),
both with its damping C, from the eigen-decomposition of the first-order
form (:class:`FirstOrderModes`).

DIR/frf.json  written atomically: force_n (the forces), frequency_hz,
              tip_amplitude_mm (first harmonic of the load-point displacement
              along the load direction), receptance_mm_per_n (the same over F)
              and stable (one list per force, the points in the order of the
              branch), folds_hz (per force, the points next to a fold), peaks
              (per force, the located local maxima: frequency_hz,
              tip_amplitude_mm, receptance_mm_per_n, stable), phase_resonances
              (per force: frequency_hz, tip_amplitude_mm where the load point
              lags the force by 90 degrees), linear_references (frequency_hz,
              stuck_mm_per_n, open_mm_per_n), complete (per force: the branch
              reached the end of the band), error (per force: null, or why its
              continuation failed; its lists are then empty), stuck_modes_hz
              (the stuck linear modes in the band, label -> Hz), harmonics,
              max_step, points_per_peak, cutoff_hz, case, config_hash,
              wall_time_s and the model's sizes
DIR/frf.png   the figure (figures/forced_response.py): receptance against
              frequency with the linear references; with ``--run`` the sweep
              FRF |H(f)| of that run's analysis.h5 overlaid

:func:`prepare_hbm` checks every input (InputError naming the option or key)
before anything is computed that a wrong input would waste, and before
anything is written.
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from threadpoolctl import threadpool_limits

from ..config import Config, config_hash
from ..errors import InputError, RunError
from ..figures.forced_response import plot_forced_response
from ..io import write_json
from ..model import Model, build_model
from ..nonlinear.continuation import DEFAULT_MAX_STEP, DEFAULT_POINTS_PER_PEAK
from ..nonlinear.fe import DEFAULT_CUTOFF_HZ, FESystem, fe_system, stuck_mode_labels
from ..nonlinear.hbm import Branch, hbm_frf
from ..record import analysis_file
from .nlmodes import check_config, positive_numbers

#: harmonics 0..DEFAULT_HARMONICS of the forced response
DEFAULT_HARMONICS = 3
#: the analysis file of a run directory read by ``--run``, and its datasets
SWEEP_FILE = "analysis.h5"
SWEEP_DATASETS = ("frf/frequency", "frf/H")
#: frequencies of the linear references over the band (their damped natural
#: frequencies in the band added)
REFERENCE_SAMPLES = 2000


def parse_band(text: str) -> tuple[float, float]:
    """``"A,B"`` -> (A, B) Hz, two different positive numbers (InputError otherwise).

    B < A follows the branch downwards in frequency.
    """
    v = positive_numbers("--frequency-hz", text)
    if v.size != 2:
        raise InputError("--frequency-hz", f"{text!r}: give two frequencies A,B (Hz)")
    if v[0] == v[1]:
        raise InputError("--frequency-hz", f"{text!r}: the two frequencies must differ")
    return float(v[0]), float(v[1])


def parse_forces(text: str) -> np.ndarray:
    """``"F1,F2,..."`` -> positive force amplitudes (N) (InputError otherwise)."""
    return positive_numbers("--amplitude-n", text)


@dataclass(frozen=True)
class Sweep:
    """The FRF of a swept-sine run (its analysis.h5), overlaid on the figure."""

    run_dir: Path
    frequency_hz: np.ndarray  #: (n_f,)
    H: np.ndarray  #: (n_f,) complex, load-point displacement over load (m/N)


def read_sweep(run_dir: str | Path, band_hz: tuple[float, float]) -> Sweep:
    """The FRF of ``run_dir``/analysis.h5 (InputError naming ``--run`` and the file)."""
    d = Path(run_dir)
    if not d.is_dir():
        raise InputError("--run", f"{d}: not a directory")
    path = d / SWEEP_FILE
    if not path.is_file():
        raise InputError("--run", f"{path}: no such file (a run directory analysed by "
                                  f"`slipdamp run` or `slipdamp analyze`)")
    try:
        data = analysis_file.read(path, list(SWEEP_DATASETS))
    except (OSError, KeyError) as exc:
        raise InputError("--run", f"{path}: cannot read {' and '.join(SWEEP_DATASETS)}: "
                                  f"{exc}") from None
    f = np.asarray(data["frf/frequency"], dtype=float)
    H = np.asarray(data["frf/H"], dtype=complex)
    lo, hi = min(band_hz), max(band_hz)
    if f.shape != H.shape or not np.any((f >= lo) & (f <= hi)):
        span = f"{f.min():g}..{f.max():g} Hz" if f.size else "no frequency"
        raise InputError("--run", f"{path}: its FRF ({span}) has no point in the band "
                                  f"{lo:g}..{hi:g} Hz")
    return Sweep(d, f, H)


@dataclass(frozen=True)
class HBMSetup:
    """A checked ``hbm`` job, ready to run."""

    cfg: Config
    name: str  #: case or file name, for titles
    model: Model
    fe: FESystem
    band_hz: tuple[float, float]  #: from, to
    forces_n: np.ndarray  #: force amplitudes (N)
    harmonics: int  #: H (harmonics 0..H)
    stuck_modes_hz: dict[str, float]  #: the stuck linear modes in the band, label -> Hz
    sweep: Sweep | None
    max_step: float = DEFAULT_MAX_STEP  #: largest continuation step (scaled units)
    points_per_peak: float = DEFAULT_POINTS_PER_PEAK  #: across a peak's half-power band

    def describe(self) -> str:
        """What will be computed, for the command line."""
        fe = self.fe
        f0, f1 = self.band_hz
        modes = ", ".join(f"{k} {v:.3f} Hz" for k, v in self.stuck_modes_hz.items())
        forces = ", ".join(f"{F:g}" for F in self.forces_n)
        lines = [
            f"{self.name}: {fe.n_pairs} contact pairs, {fe.n_modes} open modes below "
            f"{fe.cutoff_hz:g} Hz, {fe.n} coordinates",
            f"stuck modes in {min(f0, f1):g}..{max(f0, f1):g} Hz: {modes or 'none'}",
            f"harmonic balance, harmonics 0..{self.harmonics}, {f0:g} -> {f1:g} Hz, "
            f"force {forces} N at the load point, steps up to {self.max_step:g}, "
            f"{self.points_per_peak:g} points per peak",
        ]
        if self.sweep is not None:
            lines.append(f"sweep FRF of {self.sweep.run_dir / SWEEP_FILE}")
        return "\n".join(lines)


def prepare_hbm(
    cfg: Config,
    band_hz: tuple[float, float],
    forces_n,
    harmonics: int | None = None,
    cutoff_hz: float = DEFAULT_CUTOFF_HZ,
    run_dir: str | Path | None = None,
    name: str = "",
    model: Model | None = None,
    max_step: float = DEFAULT_MAX_STEP,
    points_per_peak: float = DEFAULT_POINTS_PER_PEAK,
) -> HBMSetup:
    """Check the inputs and reduce the model (InputError on bad input).

    Parameters
    ----------
    cfg : Config
    band_hz : (float, float)
        The first and last frequency (Hz), positive and different.
    forces_n : sequence of float
        Force amplitudes F (N), positive: one curve each.
    harmonics : int, optional
        The highest harmonic H (0..H); default :data:`DEFAULT_HARMONICS`.
    cutoff_hz : float
        Open modes kept (nonlinear/fe.py).
    run_dir : path, optional
        A run directory whose analysis.h5 FRF is overlaid on the figure.
    name : str
        The case or file name, for the title.
    model : Model, optional
        The model of ``cfg`` when already built.
    max_step : float
        Largest continuation step in the scaled unknowns (band and largest
        linear response of unit length), > 0 (nonlinear/continuation.py).
    points_per_peak : float
        Points across the half-power band of a resonance peak, >= 2: the
        polyline through the points within 1 / (2 N^2) of the curve.
    """
    f0, f1 = (float(f) for f in band_hz)
    if not (math.isfinite(f0) and math.isfinite(f1) and f0 > 0 and f1 > 0 and f0 != f1):
        raise InputError("--frequency-hz", f"must be two different positive frequencies, "
                                           f"got {f0:g},{f1:g}")
    forces = np.atleast_1d(np.asarray(forces_n, dtype=float))
    if forces.ndim != 1 or not forces.size or not np.all(np.isfinite(forces) & (forces > 0)):
        raise InputError("--amplitude-n", f"must be positive forces (N), got {forces_n!r}")
    harmonics = DEFAULT_HARMONICS if harmonics is None else harmonics
    if harmonics < 1:
        raise InputError("--harmonics", f"must be >= 1, got {harmonics}")
    if not (math.isfinite(cutoff_hz) and cutoff_hz > 0):
        raise InputError("--cutoff-hz", f"must be positive, got {cutoff_hz}")
    if not (math.isfinite(max_step) and max_step > 0):
        raise InputError("--max-step", f"must be positive, got {max_step:g}")
    if not (math.isfinite(points_per_peak) and points_per_peak >= 2):
        raise InputError("--points-per-peak", f"must be at least 2, got {points_per_peak:g}")
    sweep = None if run_dir is None else read_sweep(run_dir, (f0, f1))
    model = build_model(cfg) if model is None else model
    check_config(cfg, model, "hbm")
    try:
        fe = fe_system(cfg, model, cutoff_hz=cutoff_hz, references=False)
    except np.linalg.LinAlgError as exc:
        raise RunError(f"hbm: the reduction failed: {exc}") from None
    except InputError:  # solver.modal_damping_ratio against the kept modes
        raise
    except ValueError as exc:  # no mode below the cut-off
        raise InputError("--cutoff-hz", str(exc)) from None
    try:
        stuck = fe.system.stuck_modes().omega / (2 * np.pi)
        labels = stuck_mode_labels(fe, model)
    except RuntimeError as exc:  # the static equilibrium
        raise RunError(f"hbm: {exc}") from None
    lo, hi = min(f0, f1), max(f0, f1)
    # the labels name the stuck modes below the cut-off, the first len(labels)
    in_band = {lab: float(f) for lab, f in zip(labels, stuck[: len(labels)], strict=True)
               if lo <= f <= hi}
    return HBMSetup(
        cfg=cfg, name=name, model=model, fe=fe, band_hz=(f0, f1), forces_n=forces,
        harmonics=int(harmonics), stuck_modes_hz=in_band, sweep=sweep,
        max_step=float(max_step), points_per_peak=float(points_per_peak),
    )


@dataclass(frozen=True)
class HBMCurve:
    """The branch of one force amplitude, or why the continuation failed."""

    force_n: float
    branch: Branch | None  #: None when the continuation failed
    load_index: int
    band_hz: tuple[float, float]
    wall_time_s: float
    error: str | None = None  #: the failure, with the points done and the last frequency

    @property
    def frequency_hz(self) -> np.ndarray:
        return np.zeros(0) if self.branch is None else self.branch.omega / (2 * np.pi)

    @property
    def tip_amplitude_m(self) -> np.ndarray:
        """First-harmonic amplitude of the load-point displacement along the load."""
        return np.zeros(0) if self.branch is None else self.branch.amplitude(self.load_index, 1)

    @property
    def receptance_mm_per_n(self) -> np.ndarray:
        """|x_load| / F along the branch (mm/N)."""
        return 1e3 * self.tip_amplitude_m / self.force_n

    @property
    def stable(self) -> np.ndarray:
        return np.zeros(0, dtype=bool) if self.branch is None else self.branch.stable

    @property
    def peaks(self) -> list[dict]:
        """The located peaks: frequency_hz, tip_amplitude_mm, receptance_mm_per_n, stable."""
        if self.branch is None:
            return []
        return [{"frequency_hz": p.omega / (2 * np.pi), "tip_amplitude_mm": 1e3 * p.amplitude,
                 "receptance_mm_per_n": 1e3 * p.amplitude / self.force_n, "stable": p.stable}
                for p in self.branch.peaks]

    @property
    def phase_resonances(self) -> list[dict]:
        """Where the load point lags the force by 90 degrees: frequency_hz, tip_amplitude_mm."""
        if self.branch is None:
            return []
        return [{"frequency_hz": p.omega / (2 * np.pi), "tip_amplitude_mm": 1e3 * p.amplitude}
                for p in self.branch.phase_resonances]

    @property
    def folds(self) -> np.ndarray:
        """Indices of the points next to a fold."""
        return np.zeros(0, dtype=int) if self.branch is None else self.branch.folds

    @property
    def folds_hz(self) -> np.ndarray:
        return self.frequency_hz[self.folds]

    @property
    def complete(self) -> bool:
        """The branch reached the end of the band (not stopped by the point limit).

        Within 1e-9 of the band's width: the last point is solved at 2 pi f1 rad/s
        and reads back as f1 to round-off (329.99999999999994 for 330 Hz).
        """
        f0, f1 = self.band_hz
        f = self.frequency_hz
        return bool(f.size and (f[-1] - f1) * (f1 - f0) >= -1e-9 * (f1 - f0) ** 2)

    def summary(self) -> str:
        """One line: points, peak, folds, stability, time (or the failure)."""
        if self.branch is None:
            return f"F = {self.force_n:g} N: FAILED: {self.error} ({self.wall_time_s:.1f} s)"
        f, a = self.frequency_hz, 1e3 * self.tip_amplitude_m
        peaks = self.peaks
        if peaks:
            top = max(peaks, key=lambda p: p["tip_amplitude_mm"])
            a_pk, f_pk = top["tip_amplitude_mm"], top["frequency_hz"]
        else:  # no interior maximum: the largest point
            i = int(np.argmax(a))
            a_pk, f_pk = a[i], f[i]
        n_bad = int(np.sum(~self.stable))
        return (
            f"F = {self.force_n:g} N: {f.size} points, peak {a_pk:.4g} mm at {f_pk:.3f} Hz, "
            f"{self.folds.size} folds, "
            + (f"{n_bad} unstable points" if n_bad else "all stable")
            + (", INCOMPLETE (point limit)" if not self.complete else "")
            + f" ({self.wall_time_s:.1f} s)"
        )


@dataclass(frozen=True)
class HBMResult:
    """The computed curves and what frf.json holds."""

    setup: HBMSetup
    curves: list[HBMCurve]
    wall_time_s: float
    references: LinearReferences | None = None

    @property
    def failed(self) -> list[HBMCurve]:
        """The curves whose continuation failed."""
        return [c for c in self.curves if c.error is not None]

    def to_dict(self) -> dict:
        s, fe = self.setup, self.setup.fe
        return {
            "config_hash": config_hash(s.cfg),
            "case": s.name,
            "harmonics": list(range(s.harmonics + 1)),
            "cutoff_hz": fe.cutoff_hz,
            "n_open_modes": fe.n_modes,
            "n_contact_pairs": fe.n_pairs,
            "n_coordinates": fe.n,
            "frequency_range_hz": list(s.band_hz),
            "stuck_modes_hz": s.stuck_modes_hz,
            "force_n": [c.force_n for c in self.curves],
            "frequency_hz": [c.frequency_hz for c in self.curves],
            "tip_amplitude_mm": [1e3 * c.tip_amplitude_m for c in self.curves],
            "receptance_mm_per_n": [c.receptance_mm_per_n for c in self.curves],
            "stable": [c.stable for c in self.curves],
            "folds_hz": [c.folds_hz for c in self.curves],
            "peaks": [c.peaks for c in self.curves],
            "phase_resonances": [c.phase_resonances for c in self.curves],
            "linear_references": None if self.references is None else {
                "frequency_hz": self.references.frequency_hz,
                "stuck_mm_per_n": self.references.stuck_mm_per_n,
                "open_mm_per_n": self.references.open_mm_per_n,
            },
            "max_step": s.max_step,
            "points_per_peak": s.points_per_peak,
            "complete": [c.complete for c in self.curves],
            "error": [c.error for c in self.curves],
            "sweep_run": None if s.sweep is None else str(s.sweep.run_dir),
            "wall_time_s": self.wall_time_s,
        }


@dataclass(frozen=True)
class LinearReferences:
    """The load-point receptances of the stuck and open interface over the band."""

    frequency_hz: np.ndarray  #: ascending
    stuck_mm_per_n: np.ndarray
    open_mm_per_n: np.ndarray


@dataclass(frozen=True)
class FirstOrderModes:
    """Eigenvalues and driving-point residues of M x'' + C x' + K x = e_dof f."""

    eigenvalues: np.ndarray  #: lambda_k (1/s), complex
    residues: np.ndarray  #: r_k (m/N/s), complex

    @classmethod
    def of(cls, M, K, C, dof: int) -> FirstOrderModes:
        """From A = [[0, I], [-M^-1 K, -M^-1 C]] = V diag(lambda) V^-1 (y = [x; x']):
        r_k = V[dof, k] (V^-1 [0; M^-1 e_dof])_k.

        Parameters
        ----------
        M, K : (n, n) arrays
            Mass (kg) and stiffness (N/m); ``dof`` one of the coordinates.
        C : (n, n) array or None
            Viscous damping (N s/m).
        dof : int
            The driven and observed coordinate.
        """
        n = M.shape[0]
        Minv = np.linalg.inv(M)
        A = np.zeros((2 * n, 2 * n))
        A[:n, n:] = np.eye(n)
        A[n:, :n] = -Minv @ K
        if C is not None:
            A[n:, n:] = -Minv @ C
        lam, V = np.linalg.eig(A)
        b = np.zeros(2 * n)
        b[n:] = Minv[:, dof]
        return cls(lam, V[dof] * np.linalg.solve(V, b))

    @property
    def damped_frequencies(self) -> np.ndarray:
        """|Im lambda_k| (rad/s)."""
        return np.abs(self.eigenvalues.imag)

    def receptance(self, omega) -> np.ndarray:
        """|H(omega)| = |sum_k r_k / (i omega - lambda_k)| (m/N), omega in rad/s: the
        driving-point entry of (K - omega^2 M + i omega C)^-1."""
        w = np.asarray(omega, dtype=float)
        lam, r = self.eigenvalues, self.residues
        return np.abs((r[None, :] / (1j * w[:, None] - lam[None, :])).sum(axis=1))


def linear_references(fe: FESystem, band_hz: tuple[float, float],
                      samples: int = REFERENCE_SAMPLES) -> LinearReferences:
    """The stuck (K_T at the static equilibrium, pairs stuck) and open (K_r alone)
    receptances of the load point over ``band_hz`` (module docstring): ``samples``
    frequencies with the damped natural frequencies in the band added."""
    s = fe.system
    _, _, KT = s.static_equilibrium()
    lo, hi = 2 * np.pi * min(band_hz), 2 * np.pi * max(band_hz)
    stuck = FirstOrderModes.of(s.M, KT, s.C, fe.load_index)
    open_ = FirstOrderModes.of(s.M, s.K, s.C, fe.load_index)
    wd = np.concatenate([stuck.damped_frequencies, open_.damped_frequencies])
    w = np.union1d(np.linspace(lo, hi, samples), wd[(wd > lo) & (wd < hi)])
    return LinearReferences(w / (2 * np.pi), 1e3 * stuck.receptance(w),
                            1e3 * open_.receptance(w))


class ProgressLine:
    """Progress of the continuation on ``stream`` (points done, current frequency), and
    each curve's summary on ``out`` (default ``stream``) when it ends.

    On a terminal the progress line is rewritten in place every ``interval_s`` and
    erased before anything else is printed (:meth:`close`), so no partial line is
    left behind; otherwise (a log) a new line is printed every ``log_interval_s``.
    The CLI puts the progress on stderr and the summaries on stdout.
    """

    def __init__(self, stream=None, interval_s: float = 0.5, log_interval_s: float = 30.0,
                 out=None):
        self.stream = sys.stdout if stream is None else stream
        self.out = self.stream if out is None else out
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.interval_s = interval_s if self.tty else log_interval_s
        self._last = time.perf_counter()
        self._open = False  #: a progress line is on the terminal, unterminated

    def point(self, force_n: float, n_points: int, frequency_hz: float) -> None:
        now = time.perf_counter()
        if now - self._last < self.interval_s:
            return
        self._last = now
        text = f"F = {force_n:g} N: {n_points} points, {frequency_hz:.3f} Hz"
        self.stream.write(f"\r\033[K{text}" if self.tty else f"{text}\n")
        self.stream.flush()
        self._open = self.tty

    def close(self) -> None:
        """Erase the progress line on a terminal (nothing to do in a log)."""
        if self._open:
            self.stream.write("\r\033[K")
            self.stream.flush()
            self._open = False

    def curve(self, curve: HBMCurve) -> None:
        self.close()
        self.out.write(curve.summary() + "\n")
        self.out.flush()
        self._last = time.perf_counter()


def run_hbm(setup: HBMSetup, progress: ProgressLine | None = None,
            max_points: int = 2000) -> HBMResult:
    """Follow the branch of every force.

    A force whose continuation fails (hbm_frf's RuntimeError: no solution at
    the first frequency, or the step shrank below its minimum) gives a curve
    with its error, and the others are still computed (the CLI then exits
    with status 1).  BLAS runs single-threaded, as for nlmodes
    (jobs/nlmodes.py run_nlmodes).
    """
    s = setup
    t0 = time.perf_counter()
    w_band = tuple(2 * np.pi * f for f in s.band_hz)
    curves = []
    for F in s.forces_n:
        force = np.zeros(s.fe.n)
        force[s.fe.load_index] = F
        last = [0, w_band[0]]  # points done, current frequency

        def cb(w, n_points, F=float(F), last=last):
            last[:] = [n_points, w]
            if progress is not None:
                progress.point(F, n_points, w / (2 * np.pi))

        t1 = time.perf_counter()
        try:
            with threadpool_limits(1, user_api="blas"):
                b = hbm_frf(s.fe.system, force, w_band, harmonics=s.harmonics,
                            max_points=max_points, progress=cb, max_step=s.max_step,
                            points_per_peak=s.points_per_peak, track=s.fe.load_index)
            error = None
        except (RuntimeError, np.linalg.LinAlgError) as exc:
            b = None
            error = f"{exc} (after {last[0]} points, at {last[1] / (2 * np.pi):.4f} Hz)"
        c = HBMCurve(float(F), b, s.fe.load_index, s.band_hz, time.perf_counter() - t1, error)
        curves.append(c)
        if progress is not None:
            progress.curve(c)
    with threadpool_limits(1, user_api="blas"):
        refs = linear_references(s.fe, s.band_hz)
    return HBMResult(s, curves, time.perf_counter() - t0, refs)


def write_hbm(result: HBMResult, out_dir: Path, figure: bool = True) -> list[Path]:
    """Write DIR/frf.json and DIR/frf.png (failed curves left out of the figure, their
    lists empty in the JSON); return the paths written."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    d = result.to_dict()
    written = [write_json(out_dir / "frf.json", d)]
    if figure:
        s = result.setup
        title = ((f"{s.name}: " if s.name else "")
                 + f"forced response at the load point (HBM, harmonics 0..{s.harmonics})")
        sweep = None if s.sweep is None else (s.sweep.frequency_hz, 1e3 * np.abs(s.sweep.H))
        refs = result.references
        references = None if refs is None else {
            "stuck interface (linear)": (refs.frequency_hz, refs.stuck_mm_per_n),
            "open interface (linear)": (refs.frequency_hz, refs.open_mm_per_n),
        }
        written += plot_forced_response(
            d["force_n"], d["frequency_hz"], d["receptance_mm_per_n"], d["stable"],
            [c.folds for c in result.curves], out_dir / "frf.png",
            peaks=[[(p["frequency_hz"], p["receptance_mm_per_n"], p["stable"]) for p in c.peaks]
                   for c in result.curves],
            references=references, sweep=sweep, band_hz=s.band_hz, title=title,
        )
    return written
