"""The ``slipdamp nlmodes`` job: the backbone of one nonlinear mode of a debonded beam.

The model is reduced to a frequency-domain system (nonlinear/fe.py), the mode
is found among its stuck linear modes by its label (B1, T1, ...), and its
frequency and damping ratio are traced against amplitude by the extended
periodic motion concept (nonlinear/epmc.py) or quasi-static modal analysis
(nonlinear/qsma.py).  EPMC's harmonics are chosen (nonlinear/truncation.py):
the backbone is traced at harmonics 0..DEFAULT_HARMONICS and the level of
largest damping raised by two harmonics at a time until its damping ratio
changes by less than truncation.TOLERANCE; ``--harmonics H`` fixes 0..H
everywhere instead.  Amplitudes are those of the
mass-normalised modal coordinate, a (kg^0.5 m); left out, they are
:data:`~slipdamp.nonlinear.fe.DEFAULT_LEVELS` log-spaced levels from the
stuck limit to gross slip or the first opening (fe.default_amplitudes).

DIR/backbone.json  written atomically: mode, method, amplitude, tip_amplitude_mm
                   (first harmonic of the load-point displacement along the
                   load direction; for QSMA its static value), frequency_hz,
                   damping_ratio, dissipation_j, converged, stuck_frequency_hz
                   (the linear mode with the interface stuck at its static
                   state), open_frequency_hz and bonded_frequency_hz
                   (slipdamp's open and bonded limits of the same label, null
                   the label is not among them), harmonics (every harmonic
                   used), harmonics_choice ("adaptive" or "fixed"),
                   harmonic_sets (each level's set),
                   damping_ratio_truncation_error (estimated relative error
                   of each level's damping ratio, null where not estimated),
                   peak (index, damping_ratio, harmonics and
                   truncation_error of the largest damping), cutoff_hz and
                   the model's sizes
DIR/backbone.png   the two-panel figure (figures/backbone.py)

:func:`prepare_nlmodes` checks every input (InputError naming the option or
key) before anything is computed that a wrong input would waste, and before
anything is written.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from threadpoolctl import threadpool_limits

from ..config import Config, config_hash, mode_label
from ..errors import InputError, RunError, did_you_mean
from ..figures.backbone import plot_backbone
from ..io import write_json
from ..model import Model, build_model
from ..nonlinear.epmc import Backbone, epmc
from ..nonlinear.fe import (
    DEFAULT_CUTOFF_HZ,
    DEFAULT_LEVELS,
    FESystem,
    default_amplitudes,
    fe_system,
    mode_index,
    stuck_mode_labels,
)
from ..nonlinear.qsma import qsma
from ..nonlinear.truncation import TOLERANCE, adaptive_epmc

METHODS = ("epmc", "qsma")
#: harmonics 0..DEFAULT_HARMONICS of an EPMC backbone's scan, raised where the
#: damping peaks unless --harmonics fixes them (module docstring)
DEFAULT_HARMONICS = 3


def positive_numbers(option: str, text: str) -> np.ndarray:
    """``"A1,A2,..."`` -> positive finite numbers (InputError naming ``option`` otherwise)."""
    try:
        v = np.array([float(s.strip()) for s in text.split(",")])
    except ValueError:
        raise InputError(option, f"{text!r} is not a comma-separated list of numbers") from None
    if not np.all(np.isfinite(v)) or np.any(v <= 0):
        raise InputError(option, f"{text!r}: must be positive and finite")
    return v


def parse_amplitudes(text: str) -> np.ndarray:
    """``"A1,A2,..."`` -> positive, strictly ascending amplitudes (InputError otherwise)."""
    a = positive_numbers("--amplitudes", text)
    if np.any(np.diff(a) <= 0):
        raise InputError("--amplitudes", f"{text!r}: amplitudes must be strictly ascending")
    return a


@dataclass(frozen=True)
class NLModesSetup:
    """A checked ``nlmodes`` job, ready to run."""

    cfg: Config
    name: str  #: case or file name, for titles
    model: Model
    fe: FESystem
    label: str  #: the mode's label
    mode: int  #: its index among the stuck modes
    method: str
    harmonics: int | None  #: H of EPMC (0..H; the scan's when adaptive); None for QSMA
    adaptive: bool  #: EPMC with the harmonics chosen (truncation.py)
    amplitudes: np.ndarray  #: modal amplitudes (kg^0.5 m)
    stuck_hz: float
    open_hz: float | None
    bonded_hz: float | None

    def describe(self) -> str:
        """What will be computed, for the command line."""
        fe = self.fe
        a = self.amplitudes
        method = "EPMC" if self.method == "epmc" else "QSMA"
        harm = f", harmonics 0..{self.harmonics}" if self.harmonics is not None else ""
        if self.adaptive:
            harm += (f", raised at the damping peak until zeta changes by less than "
                     f"{100 * TOLERANCE:g} %")
        lims = f"stuck {self.stuck_hz:.3f} Hz"
        if self.open_hz is not None:
            lims += f", open {self.open_hz:.3f} Hz"
        if self.bonded_hz is not None:
            lims += f", bonded {self.bonded_hz:.3f} Hz"
        return (
            f"{self.name}: {fe.n_pairs} contact pairs, {fe.n_modes} open modes below "
            f"{fe.cutoff_hz:g} Hz, {fe.n} coordinates\n"
            f"mode {self.label} (stuck mode {self.mode + 1}): {lims}\n"
            f"{method}{harm}: {a.size} amplitudes {a[0]:.3g} .. {a[-1]:.3g} kg^0.5 m"
        )


def check_config(cfg: Config, model: Model, command: str = "nlmodes") -> None:
    """InputError unless ``model`` has contact pairs and ``cfg`` a constant mu (the
    frequency-domain solvers' conditions; ``command`` names the job in the message)."""
    if not model.pairs.n_pairs:
        raise InputError("debond", "the model has no contact pairs (a pristine beam): "
                                   f"{command} needs a [[debond]]")
    c = cfg.contact
    if c.decay_s_per_m > 0 and c.mu_s != c.mu_d:
        raise InputError("contact.decay_s_per_m", "a velocity-dependent friction coefficient "
                                                  "is not supported in the frequency domain")


def prepare_nlmodes(
    cfg: Config,
    mode: str,
    method: str = "epmc",
    amplitudes: np.ndarray | None = None,
    harmonics: int | None = None,
    cutoff_hz: float = DEFAULT_CUTOFF_HZ,
    levels: int | None = None,
    name: str = "",
    model: Model | None = None,
    fe: FESystem | None = None,
) -> NLModesSetup:
    """Check the inputs, reduce the model and find the mode (InputError on bad input).

    Parameters
    ----------
    cfg : Config
    mode : str
        Label of the mode among the stuck modes below the cut-off (B1, T1, ..., any
        case: b1 is B1).
    method : {"epmc", "qsma"}
    amplitudes : array, optional
        Modal amplitudes (kg^0.5 m), positive and ascending; default
        ``levels`` automatic ones (module docstring).
    harmonics : int, optional
        EPMC's highest harmonic H (0..H) at every level; default: chosen
        (module docstring, starting from :data:`DEFAULT_HARMONICS`).
    cutoff_hz : float
        Open modes kept (nonlinear/fe.py).
    levels : int, optional
        Number of automatic amplitudes (default fe.DEFAULT_LEVELS).
    name : str
        The case or file name, for the title.
    model : Model, optional
        The model of ``cfg`` when already built.
    fe : FESystem, optional
        Its reduction (at ``cutoff_hz``) when already made.
    """
    if method not in METHODS:
        raise InputError("--method", f"unknown method {method!r}; known: {', '.join(METHODS)}")
    if method == "qsma" and harmonics is not None:
        raise InputError("--harmonics", "applies to --method epmc only")
    adaptive = method == "epmc" and harmonics is None
    if method == "epmc":
        harmonics = DEFAULT_HARMONICS if harmonics is None else harmonics
        if harmonics < 1:
            raise InputError("--harmonics", f"must be >= 1, got {harmonics}")
    if amplitudes is not None and levels is not None:
        raise InputError("--levels", "applies to automatic amplitudes only (without --amplitudes)")
    levels = DEFAULT_LEVELS if levels is None else levels
    if levels < 2:
        raise InputError("--levels", f"must be >= 2, got {levels}")
    if not (math.isfinite(cutoff_hz) and cutoff_hz > 0):
        raise InputError("--cutoff-hz", f"must be positive, got {cutoff_hz}")
    model = build_model(cfg) if model is None else model
    check_config(cfg, model)
    try:
        fe = fe_system(cfg, model, cutoff_hz=cutoff_hz) if fe is None else fe
    except np.linalg.LinAlgError as exc:
        raise RunError(f"nlmodes: the reduction failed: {exc}") from None
    except InputError:  # solver.modal_damping_ratio against the kept modes
        raise
    except ValueError as exc:  # no mode below the cut-off
        raise InputError("--cutoff-hz", str(exc)) from None
    mode = mode_label(mode)
    try:
        labels = stuck_mode_labels(fe, model)
    except RuntimeError as exc:  # the static equilibrium
        raise RunError(f"nlmodes: {exc}") from None
    if mode not in labels:
        raise InputError("--mode", f"no stuck mode labelled {mode!r} below the cut-off "
                                   f"{fe.cutoff_hz:g} Hz{did_you_mean(mode, labels)}; "
                                   f"there are {', '.join(labels)}")
    i = mode_index(fe, model, mode)
    if amplitudes is None:
        try:
            amplitudes = default_amplitudes(fe, i, levels)
        except ValueError as exc:
            raise InputError("--mode", f"{mode}: {exc}; give --amplitudes") from None
    stuck_hz = float(fe.system.stuck_modes().omega[i]) / (2 * np.pi)
    return NLModesSetup(
        cfg=cfg, name=name, model=model, fe=fe, label=mode, mode=i, method=method,
        harmonics=harmonics if method == "epmc" else None, adaptive=adaptive,
        amplitudes=np.asarray(amplitudes, dtype=float), stuck_hz=stuck_hz,
        open_hz=fe.open_limit_hz.get(mode), bonded_hz=fe.bonded_limit_hz.get(mode),
    )


@dataclass(frozen=True)
class NLModesResult:
    """A computed backbone and what backbone.json holds."""

    setup: NLModesSetup
    backbone: Backbone
    tip_amplitude_m: np.ndarray  #: (n_a,) load-point amplitude along the load direction
    wall_time_s: float

    def to_dict(self) -> dict:
        s, b, fe = self.setup, self.backbone, self.setup.fe
        return {
            "config_hash": config_hash(s.cfg),
            "case": s.name,
            "mode": s.label,
            "mode_index": s.mode,
            "method": s.method,
            "harmonics": list(b.harmonics.orders) if b.harmonics is not None else None,
            "harmonics_choice": (None if s.method != "epmc"
                                 else "adaptive" if s.adaptive else "fixed"),
            "harmonics_tolerance": TOLERANCE if s.adaptive else None,
            "harmonic_sets": (None if b.level_harmonics is None
                              else [list(h) for h in b.level_harmonics]),
            "damping_ratio_truncation_error": b.zeta_error,
            "peak": _peak(b),
            "cutoff_hz": fe.cutoff_hz,
            "n_open_modes": fe.n_modes,
            "n_contact_pairs": fe.n_pairs,
            "n_coordinates": fe.n,
            "gamma_crit_m": fe.contact.gamma_crit,
            "amplitude_unit": "kg^0.5 m (mass-normalised modal coordinate)",
            "amplitude": b.amplitude,
            "tip_amplitude_mm": 1e3 * self.tip_amplitude_m,
            "frequency_hz": b.omega / (2 * np.pi),
            "damping_ratio": b.zeta,
            "dissipation_j": b.dissipation,
            "converged": b.converged,
            "stuck_frequency_hz": b.stuck_omega / (2 * np.pi),
            "open_frequency_hz": s.open_hz,
            "bonded_frequency_hz": s.bonded_hz,
            "wall_time_s": self.wall_time_s,
        }


def _peak(b: Backbone) -> dict | None:
    """The level of largest damping among the converged ones, its set and error estimate."""
    if not b.converged.any():
        return None
    i = int(np.argmax(np.where(b.converged, b.zeta, -np.inf)))
    return {
        "index": i,
        "amplitude": b.amplitude[i],
        "damping_ratio": b.zeta[i],
        "frequency_hz": b.omega[i] / (2 * np.pi),
        "harmonics": None if b.level_harmonics is None else list(b.level_harmonics[i]),
        "truncation_error": None if b.zeta_error is None else b.zeta_error[i],
    }


def _tip_amplitude(b: Backbone, load_index: int) -> np.ndarray:
    if b.X is not None and b.harmonics is not None:
        c1, s1 = b.harmonics.index(1)
        return np.hypot(b.X[:, c1, load_index], b.X[:, s1, load_index])
    return np.abs(b.shapes[:, load_index])


def run_nlmodes(setup: NLModesSetup) -> NLModesResult:
    """Trace the backbone (RunError if the solver fails outright).

    BLAS runs single-threaded: the dense factorisations have a few thousand
    unknowns at most, and on a busy machine a second BLAS thread slowed them
    eightfold (docs/performance.md, "Threads and a busy machine").
    """
    t0 = time.perf_counter()
    s = setup
    try:
        with threadpool_limits(1, user_api="blas"):
            if s.adaptive:
                b = adaptive_epmc(s.fe.system, mode=s.mode, amplitudes=s.amplitudes,
                                  h_start=s.harmonics)
            elif s.method == "epmc":
                b = epmc(s.fe.system, mode=s.mode, amplitudes=s.amplitudes,
                         harmonics=s.harmonics)
            else:
                b = qsma(s.fe.system, mode=s.mode, amplitudes=s.amplitudes)
    except RuntimeError as exc:
        raise RunError(f"nlmodes: {s.method}: {exc}") from None
    return NLModesResult(s, b, _tip_amplitude(b, s.fe.load_index), time.perf_counter() - t0)


def format_backbone(result: NLModesResult) -> str:
    """The backbone as a table, for the command line."""
    d = result.to_dict()
    head = (f"{'a [kg^0.5 m]':>13} {'tip [mm]':>10} {'f [Hz]':>10} {'zeta':>10} {'conv':>5}"
            f" {'H':>3}")
    lines = [head, "-" * len(head)]
    sets = d["harmonic_sets"] or [None] * len(d["amplitude"])
    for a, tip, f, z, ok, hs in zip(d["amplitude"], d["tip_amplitude_mm"], d["frequency_hz"],
                                    d["damping_ratio"], d["converged"], sets, strict=True):
        lines.append(f"{a:>13.4g} {tip:>10.4g} {f:>10.3f} {z:>10.3e} {'yes' if ok else 'NO':>5}"
                     f" {hs[-1] if hs else '-':>3}")
    pk = d["peak"]
    if pk is not None and pk["harmonics"] is not None:
        e = pk["truncation_error"]
        odd = "" if pk["harmonics"] == list(range(pk["harmonics"][-1] + 1)) else " (odd above 3)"
        lines.append(f"peak zeta {pk['damping_ratio']:.4e} at harmonics up to "
                     f"{pk['harmonics'][-1]}{odd}"
                     + (f", estimated truncation error {100 * e:.2g} %" if e is not None
                        and np.isfinite(e) else ""))
    n_bad = int(np.sum(~np.asarray(d["converged"])))
    lines.append(f"{result.setup.method}: {result.wall_time_s:.1f} s"
                 + (f", {n_bad} levels not converged" if n_bad else ""))
    return "\n".join(lines)


def write_nlmodes(result: NLModesResult, out_dir: Path, figure: bool = True) -> list[Path]:
    """Write DIR/backbone.json and DIR/backbone.png; return the paths written."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    d = result.to_dict()
    written = [write_json(out_dir / "backbone.json", d)]
    if figure:
        s = result.setup
        title = (f"{s.name}: " if s.name else "") + f"nonlinear mode {s.label} ({s.method.upper()})"
        limits = {"stuck": d["stuck_frequency_hz"], "open": s.open_hz, "bonded": s.bonded_hz}
        written += plot_backbone(d["amplitude"], d["frequency_hz"], d["damping_ratio"],
                                 d["converged"], limits, out_dir / "backbone.png", title=title,
                                 tip_amplitude_mm=d["tip_amplitude_mm"])
    return written
