"""The ``slipdamp run`` job: a transient run into DIR, resumable, with its summary.

DIR/results.h5   the record, streamed chunk by chunk (record/h5.py)
DIR/checkpoint.npz  the solver state every ``solver.checkpoint_interval_s`` of
                 wall time and on SIGINT/SIGTERM; removed when the run completes
DIR/fields.h5    displacement and velocity of every node each FIELD_INTERVAL_S
DIR/config.toml  the validated configuration
DIR/summary.json written last, atomically (DESIGN.md section 8 keys)
DIR/analysis.json, analysis.h5, figures/  the analysis stage, after the run

A directory holding a complete run is refused unless ``overwrite``; one
holding an incomplete run needs ``resume`` (or ``overwrite``).
"""

from __future__ import annotations

import contextlib
import json
import math
import shutil
import signal
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import __version__
from .config import Config, config_hash, to_toml
from .errors import InputError, RunError, SlipdampError
from .io import write_json, write_text
from .model import Model, build_model
from .provenance import provenance
from .record import checkpoint, fields, h5
from .solver import solver_module

#: a reduced run whose energy balance fails is started again with its step halved,
#: at most this many times (open/close events of a clapping debond can pump
#: energy at the default step: docs/reduced.md)
REDUCED_REFINEMENTS = 2
#: simulated samples of the first chunk; later chunks aim at CHUNK_WALL_S of wall time
FIRST_CHUNK = 20
CHUNK_WALL_S = 1.0
#: simulated time between two snapshots of the whole field in DIR/fields.h5 (s):
#: 201 snapshots of a 2-s sweep, 8.3 MB on the default mesh
FIELD_INTERVAL_S = 0.01


def check_out_dir(out: Path, resume: bool, overwrite: bool) -> None:
    """Refuse to clobber a run (InputError names the directory)."""
    res = out / "results.h5"
    if overwrite or not res.exists():
        if resume and not res.exists():
            raise InputError(str(out), "holds no run to resume")
        return
    if h5.is_complete(res) and not resume:
        raise InputError(str(out), "holds a complete run; use --overwrite to replace it")
    if not resume:
        raise InputError(str(out), "holds an incomplete run; use --resume or --overwrite")


@dataclass
class _Health:
    """Running energy-balance figures (J)."""

    e0: float = math.nan
    max_w: float = 0.0
    max_res: float = 0.0
    max_stored: float = 0.0

    def update(self, energy: np.ndarray) -> None:
        if energy.shape[0] == 0:  # a resume from the checkpoint of t = 0
            return
        KE, SE, PEN, FDE, W, V, _, STICK = energy.T
        if math.isnan(self.e0):
            self.e0 = float(KE[0] + SE[0] + PEN[0])
        res = W - (KE + SE + PEN - self.e0 + FDE + V + STICK)
        self.max_w = max(self.max_w, float(np.abs(W).max()))
        self.max_res = max(self.max_res, float(np.abs(res).max()))
        self.max_stored = max(self.max_stored, float((KE + SE + PEN).max()))

    @property
    def error(self) -> float:
        return self.max_res / self.max_w if self.max_w > 0 else 0.0


class EnergyBalanceError(RunError):
    """The run's energy balance error exceeded ``solver.max_energy_error``."""


class _Signals:
    """Turn SIGINT/SIGTERM into a flag checked between chunks."""

    def __init__(self):
        self.caught: int | None = None
        self._old: dict = {}

    def __enter__(self):
        for s in (signal.SIGINT, signal.SIGTERM):
            with contextlib.suppress(ValueError):  # not in the main thread
                self._old[s] = signal.signal(s, self._handle)
        return self

    def _handle(self, signum, frame):
        self.caught = signum

    def __exit__(self, *exc):
        for s, h in self._old.items():
            signal.signal(s, h)


def _progress(total: float, enabled: bool):
    from tqdm import tqdm

    return tqdm(
        total=total,
        unit="s sim",
        disable=not enabled,
        mininterval=1.0,
        dynamic_ncols=True,
        bar_format="{l_bar}{bar}| {n:.3f}/{total:.3f} s [{elapsed}<{remaining}{postfix}]",
    )


def run(
    cfg: Config,
    out: Path,
    resume: bool = False,
    overwrite: bool = False,
    progress: bool = True,
    model: Model | None = None,
    analyze: bool = True,
) -> dict:
    """Run (or resume) the transient simulation of ``cfg`` into ``out``; return the summary.

    With ``analyze`` the analysis stage (:func:`slipdamp.analysis.job.analyze`)
    follows and fills the summary's analysis fields; if it cannot run (a record
    too short for the band around f1, say) the reason is kept as
    ``analysis_error`` and the finished run stands.
    """
    check_out_dir(out, resume, overwrite)
    t_start = time.perf_counter()
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(str(out), f"cannot be created as a directory ({exc.strerror})") from None
    model = build_model(cfg) if model is None else model
    step_cfg = cfg
    res_path = out / "results.h5"
    if resume and res_path.exists() and cfg.solver.kind == "reduced":
        step_cfg = _with_steps(cfg, _recorded_steps(res_path, cfg))
    while True:
        try:
            return _run_once(cfg, step_cfg, out, resume, model, progress, analyze, t_start)
        except EnergyBalanceError:
            k = step_cfg.solver.reduced_steps_per_sample
            limit = cfg.solver.reduced_steps_per_sample * 2**REDUCED_REFINEMENTS
            if cfg.solver.kind != "reduced" or 2 * k > limit:
                raise
            # open/close events pumped energy at this step (docs/reduced.md): halve it, start over
            if progress:
                print(f"energy balance failed at {k} steps per sample; starting again at {2 * k}",
                      file=sys.stderr)
            step_cfg, resume = _with_steps(cfg, 2 * k), False


def _with_steps(cfg: Config, k: int) -> Config:
    return cfg.model_copy(
        update={"solver": cfg.solver.model_copy(update={"reduced_steps_per_sample": int(k)})}
    )


def _recorded_steps(res_path: Path, cfg: Config) -> int:
    return int(h5.attrs(res_path).get("steps_per_sample", cfg.solver.reduced_steps_per_sample))


def _run_once(cfg, step_cfg, out, resume, model, progress, analyze, t_start) -> dict:
    """One attempt of :func:`run`; ``step_cfg`` is ``cfg`` with the step actually used."""
    chash = config_hash(cfg)
    solver = solver_module(cfg.solver.kind)
    problem = solver.prepare(step_cfg, model)
    res_path, ck_path = out / "results.h5", out / "checkpoint.npz"

    if resume and h5.is_complete(res_path):
        summary = _finish(cfg, model, problem, out, wall=0.0, integ=0.0, resumed=True)
        return _analyze(out, summary) if analyze else summary
    if resume:
        state = checkpoint.load(ck_path, chash, solver.STATE) if ck_path.exists() else None
        if state is None:
            raise RunError(f"{ck_path}: no checkpoint to resume from; run again with --overwrite")
    else:
        for p in (ck_path, out / "summary.json", out / "analysis.json", out / "analysis.h5"):
            p.unlink(missing_ok=True)
        shutil.rmtree(out / "figures", ignore_errors=True)
        write_text(out / "config.toml", to_toml(cfg, f"slipdamp {__version__} run {chash}"))
        attrs = {
            "config_hash": chash,
            "config_toml": to_toml(cfg),
            "version": __version__,
            "dt_s": problem.dt,
            "sample_rate_hz": problem.sample_rate,
            "steps_per_sample": problem.steps_per_sample,
        }
        h5.create(res_path, problem, attrs, model.mesh.nodes[model.pairs.lower])
        state = solver.initial_state(model, problem)
        fields.create(out / "fields.h5", model.mesh.n_nodes)
        fields.append(out / "fields.h5", 0.0, *solver.field_snapshot(problem, state))
        checkpoint.save(ck_path, state, chash)

    health = _Health()
    if resume:
        h5.truncate(res_path, state.sample)
        health.update(_energy_matrix(res_path))
        if (out / "fields.h5").exists():
            fields.truncate(out / "fields.h5", state.sample / problem.sample_rate)
        else:  # a run begun before field snapshots existed: keep them from here on
            fields.create(out / "fields.h5", model.mesh.n_nodes)
    writer = h5.Writer(res_path, state.sample)
    integ = 0.0
    try:
        integ = _integrate(
            solver, cfg, problem, state, writer, health, ck_path, chash, progress, out / "fields.h5"
        )
    finally:
        writer.close()
    h5.mark_complete(
        res_path,
        {
            "energy_balance_error": health.error,
            "solver_details": json.dumps(solver.describe(problem, state)),
        },
    )
    ck_path.unlink(missing_ok=True)
    summary = _finish(cfg, model, problem, out, time.perf_counter() - t_start, integ, resume)
    return _analyze(out, summary) if analyze else summary


def _analyze(out: Path, summary: dict) -> dict:
    from .analysis.job import analyze

    try:
        analyze(out)
    except SlipdampError as exc:
        summary["analysis_error"] = str(exc)
        write_json(out / "summary.json", summary)
        return summary
    return json.loads((out / "summary.json").read_text())


def _energy_matrix(path: Path) -> np.ndarray:
    d = h5.read(path, [f"energy/{e}" for e in h5.ENERGY_NAMES])
    return np.column_stack([d[f"energy/{e}"] for e in h5.ENERGY_NAMES])


def _integrate(
    solver, cfg, problem, state, writer, health, ck_path, chash, progress, fields_path
) -> float:
    """The chunk loop; returns the wall time spent in the kernel.

    Chunks end on the field snapshot times (every FIELD_INTERVAL_S).
    """
    every = max(1, round(FIELD_INTERVAL_S * problem.sample_rate))
    dur = (problem.n_samples - 1) / problem.sample_rate
    chunk = FIRST_CHUNK
    integ = 0.0
    last_ck = time.perf_counter()
    bar = _progress(dur, progress)
    bar.update(state.sample / problem.sample_rate)
    with _Signals() as sigs, bar:
        while state.sample < problem.n_samples:
            t0 = time.perf_counter()
            s0 = state.sample
            rec = solver.advance(problem, state, min(chunk, every - state.sample % every))
            dt_wall = time.perf_counter() - t0
            integ += dt_wall
            writer.append(h5.split(problem, rec, s0))
            if state.sample % every == 0 and state.sample < problem.n_samples:
                fields.append(fields_path, state.sample / problem.sample_rate,
                              *solver.field_snapshot(problem, state))
            health.update(rec.energy)
            done = state.sample - s0
            chunk = max(1, int(done * CHUNK_WALL_S / max(dt_wall, 1e-3)))
            t_sim = (state.sample - 1) / problem.sample_rate
            bar.update(done / problem.sample_rate)
            bar.set_postfix_str(
                f"f={rec_frequency(problem, t_sim):.0f} Hz, "
                f"{done * problem.steps_per_sample / max(dt_wall, 1e-9):.3g} steps/s, "
                f"balance {100 * health.error:.3f}%",
                refresh=False,
            )
            if (
                state.sample > 0.01 * problem.n_samples
                and health.error > cfg.solver.max_energy_error
            ):
                checkpoint.save(ck_path, state, chash)
                raise EnergyBalanceError(
                    f"energy balance error {health.error:.3g} exceeds solver.max_energy_error "
                    f"{cfg.solver.max_energy_error} at t = {t_sim:.4g} s"
                )
            now = time.perf_counter()
            if sigs.caught is not None or now - last_ck > cfg.solver.checkpoint_interval_s:
                checkpoint.save(ck_path, state, chash)
                last_ck = now
                if sigs.caught is not None:
                    raise RunError(
                        f"interrupted by signal {sigs.caught} at t = {t_sim:.4g} s; "
                        "checkpoint written, continue with --resume"
                    )
    return integ


def rec_frequency(problem, t: float) -> float:
    from .excitation import instantaneous_frequency

    return float(instantaneous_frequency(t, problem.exc))


def summarize(cfg: Config, model: Model, problem, res_path: Path) -> dict:
    """The run's figures computed from its record (analysis fields stay null here)."""
    E = _energy_matrix(res_path)
    details = _solver_details(res_path)
    capped = details.pop("capped_pair_steps", None)
    if cfg.solver.kind == "reduced":  # differs from steps_per_sample after a refinement
        details["configured_steps_per_sample"] = cfg.solver.reduced_steps_per_sample
    health = _Health()
    health.update(E)
    counts = h5.read(res_path, ["contact/state_counts"])["contact/state_counts"].sum(axis=0)
    n_ps = max(1, int(counts.sum()))
    t_end = (E.shape[0] - 1) / problem.sample_rate
    fde = float(E[-1, 3])
    from .modes import solve_modes

    f1 = solve_modes(model, 6, "stuck").by_label().get("B1")
    return {
        "solver": cfg.solver.kind,
        "solver_details": details,
        "version": __version__,
        "config_hash": config_hash(cfg),
        "provenance": provenance(),
        "n_dofs": model.n_dofs,
        "n_contact_pairs": model.pairs.n_pairs,
        "dt_s": problem.dt,
        "dt_stable_s": problem.dt_stable,
        "dt_courant_s": problem.dt_courant,
        "steps_per_sample": problem.steps_per_sample,
        "sample_rate_hz": problem.sample_rate,
        "antialias_hz": problem.antialias_hz,
        "n_steps": (E.shape[0]) * problem.steps_per_sample,
        "t_end_s": t_end,
        "fde_j": fde,
        "afdp_w": fde / t_end if t_end > 0 else None,
        "energy_balance_error": health.error,
        "stick_loss_j": float(E[-1, 7]),
        "max_external_work_j": health.max_w,
        "elastic_slip_m": problem.contact.gamma_crit,
        "penalty_normal_pa_per_m": float(problem.contact.eps_n.max()) if problem.n_pairs else None,
        "fraction_open": counts[0] / n_ps if problem.n_pairs else None,
        "fraction_stick": counts[1] / n_ps if problem.n_pairs else None,
        "fraction_slip": counts[2] / n_ps if problem.n_pairs else None,
        # pair-steps whose stick stiffness mu p_N / gamma hit its cap eps_T_max
        "fraction_capped": capped / n_ps if (problem.n_pairs and capped is not None) else None,
        "f1_hz": f1,
        "frf_peaks_hz": None,
        "eta_n": None,
        "se_rms_1": None,
    }


def _solver_details(res_path: Path) -> dict:
    return json.loads(h5.attrs(res_path).get("solver_details", "{}"))


def _finish(cfg, model, problem, out: Path, wall: float, integ: float, resumed: bool) -> dict:
    summary = summarize(cfg, model, problem, out / "results.h5")
    summary["wall_time_s"] = wall
    summary["integration_wall_time_s"] = integ
    summary["us_per_step"] = 1e6 * integ / summary["n_steps"] if integ > 0 else None
    summary["resumed"] = resumed
    write_json(out / "summary.json", summary)
    return summary
