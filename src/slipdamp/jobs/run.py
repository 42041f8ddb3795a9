"""The ``slipdamp run`` job: a transient run into DIR, resumable, with its summary.

DIR/results.h5   the record, streamed chunk by chunk (record/results.py)
DIR/checkpoint.npz  the solver state every ``solver.checkpoint_interval_s`` of
                 wall time and on SIGINT/SIGTERM; removed when the run completes
DIR/fields.h5    displacement and velocity of every node each FIELD_INTERVAL_S
DIR/config.toml  the validated configuration
DIR/summary.json written last, atomically (jobs/summary.py)
DIR/analysis.json, analysis.h5, figures/  the analysis stage, after the run (jobs/analyze.py)

A directory holding a complete run is refused unless ``overwrite``; one
holding an incomplete run needs ``resume`` (or ``overwrite``).
"""

from __future__ import annotations

import contextlib
import json
import shutil
import signal
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tqdm import tqdm

from .._version import __version__
from ..config import Config, config_hash, to_toml
from ..errors import InputError, RunError, SlipdampError
from ..excitation import instantaneous_frequency
from ..io import write_text
from ..model import Model, build_model
from ..modes.projection import ModalBasis, initial_displacement, modal_basis
from ..record import checkpoint, fields, results
from ..solver import ModalInput, Solver, get_solver
from .analyze import analyze_run
from .summary import Balance, run_figures, write_summary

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
    if results.is_complete(res) and not resume:
        raise InputError(str(out), "holds a complete run; use --overwrite to replace it")
    if not resume:
        raise InputError(str(out), "holds an incomplete run; use --resume or --overwrite")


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


def _progress(n_samples: int, sample_rate: float, enabled: bool):
    """The progress bar of a record of ``n_samples``: counted in sample intervals
    (integers, sample 0 being t = 0, so the last sample is ``n_samples - 1``
    intervals in) and shown in simulated seconds (``unit_scale``)."""
    return tqdm(
        total=n_samples - 1,
        unit="s sim",
        unit_scale=1.0 / sample_rate,
        disable=not enabled,
        mininterval=1.0,
        dynamic_ncols=True,
        bar_format="{l_bar}{bar}| {n:.3f}/{total:.3f} s [{elapsed}<{remaining}{postfix}]",
    )


def _reached(sample: int) -> int:
    """Sample intervals simulated once samples 0 .. ``sample`` - 1 are recorded."""
    return max(0, sample - 1)


@dataclass(frozen=True)
class RunOutcome:
    """What a run wrote into its directory."""

    summary: dict  #: DIR/summary.json as written
    written: tuple[str, ...]  #: the files and folders of DIR it wrote (figures/ with a /)
    analysis_error: str | None  #: why the analysis stage could not run, if it did not


#: the files of a run, before the analysis stage
RUN_FILES = ("config.toml", "results.h5", "fields.h5", "summary.json")
#: what the analysis stage adds
ANALYSIS_FILES = ("analysis.json", "analysis.h5", "figures/")


def run(
    cfg: Config,
    out: str | Path,
    resume: bool = False,
    overwrite: bool = False,
    progress: bool = True,
    model: Model | None = None,
    analyze: bool = True,
    figures: bool = True,
) -> RunOutcome:
    """Run (or resume) the transient simulation of ``cfg`` into ``out``.

    Parameters
    ----------
    cfg : Config
        The run's configuration (``solver.kind`` chooses the solver).
    out : str or Path
        The run directory (module docstring for what it holds).
    resume : bool
        Continue from DIR/checkpoint.npz (or finish a complete run's summary).
    overwrite : bool
        Replace a run already in ``out``.
    progress : bool
        Show a progress bar on stderr.
    model : Model, optional
        The model of ``cfg`` when already built.
    analyze : bool
        Follow with the analysis stage (:func:`slipdamp.jobs.analyze.analyze_run`),
        which fills the summary's analysis fields.  If it cannot run (a record too
        short for the band around f1, say) the reason is kept as
        ``analysis_error`` and the finished run stands.
    figures : bool
        Draw the analysis stage's figures (DIR/figures/).

    Returns
    -------
    RunOutcome
        The summary as written, the files written and the analysis error if any.

    Raises
    ------
    InputError
        ``out`` unusable, or holding a run that ``resume``/``overwrite`` do not allow.
    RunError
        The run failed (instability, energy balance, I/O, a signal); the last
        checkpoint is kept and ``resume`` continues from it.
    """
    out = Path(out)
    check_out_dir(out, resume, overwrite)
    t_start = time.perf_counter()
    model = build_model(cfg) if model is None else model
    basis = modal_basis(model)
    modal = modal_input(cfg, model, basis)  # InputError for an excitation.mode it has not
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(str(out), f"cannot be created as a directory ({exc.strerror})") from None
    step_cfg = cfg
    res_path = out / "results.h5"
    if resume and res_path.exists() and cfg.solver.kind == "reduced":
        step_cfg = _with_steps(cfg, _recorded_steps(res_path, cfg))
    while True:
        try:
            run_part = _run_once(cfg, step_cfg, out, resume, model, basis, modal, progress,
                                 t_start)
            break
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
    # the run's own summary first: a kill during the analysis loses nothing computed
    summary = write_summary(out, run_part)
    if not analyze:
        return RunOutcome(summary, RUN_FILES, None)
    try:
        summary = write_summary(out, run_part, analyze_run(out, figures=figures))
    except SlipdampError as exc:
        return RunOutcome(write_summary(out, run_part, analysis_error=str(exc)), RUN_FILES,
                          str(exc))
    analysis_files = ANALYSIS_FILES if figures else ANALYSIS_FILES[:-1]
    return RunOutcome(summary, RUN_FILES + analysis_files, None)


def modal_input(cfg: Config, model: Model, basis: ModalBasis) -> ModalInput:
    """The modal coordinates a run records (every mode of ``basis``) and, for a free
    decay, its initial displacement (the stuck-limit shape ``excitation.mode``)."""
    e = cfg.excitation
    u0 = None
    if e.kind == "free_decay":
        u0 = initial_displacement(model, basis, e.mode, 1e-3 * e.initial_amplitude_mm)
    return ModalInput(rows=basis.rows, initial_displacement=u0)


def _with_steps(cfg: Config, k: int) -> Config:
    return cfg.model_copy(
        update={"solver": cfg.solver.model_copy(update={"reduced_steps_per_sample": int(k)})}
    )


def _recorded_steps(res_path: Path, cfg: Config) -> int:
    steps = results.attrs(res_path).get("steps_per_sample", cfg.solver.reduced_steps_per_sample)
    return int(steps)


def _start(cfg: Config, model: Model, basis: ModalBasis, solver: Solver, problem, out: Path,
           chash: str):
    """A fresh start: clear earlier outputs, write the config, the empty record, the
    state at t = 0 (its field snapshot and checkpoint)."""
    ck_path = out / "checkpoint.npz"
    for p in (ck_path, out / "summary.json", out / "analysis.json", out / "analysis.h5"):
        p.unlink(missing_ok=True)
    shutil.rmtree(out / "figures", ignore_errors=True)
    write_text(out / "config.toml", to_toml(cfg, f"slipdamp {__version__} run {chash}"))
    grid = problem.grid
    attrs = {
        "config_hash": chash,
        "config_toml": to_toml(cfg),
        "version": __version__,
        "dt_s": grid.dt,
        "sample_rate_hz": grid.sample_rate,
        "steps_per_sample": grid.steps_per_sample,
        # the load point, so that exports need not rebuild the model (interop/uff.py)
        "load_node": int(model.load_node),
        "load_direction": np.asarray(model.load_direction, dtype=float),
    }
    pairs = model.pairs
    load_dofs = 3 * model.load_node + np.arange(3)
    results.create(
        out / "results.h5",
        attrs,
        grid.n_samples,
        {
            "lower": problem.iface.lower,
            "upper": problem.iface.upper,
            "area": problem.iface.area,
            "position": model.mesh.nodes[pairs.lower],
        },
        {
            "label": np.array(basis.labels, dtype="S8"),
            "limit": np.array(basis.limits, dtype="S8"),
            "frequency": basis.frequencies_hz,
            "load_participation": model.load_direction @ basis.shapes[load_dofs],
            "output_participation": basis.shapes[model.output_dof],
            # what the solver damps each mode by (material damping; solver/damping.py)
            "damping": problem.modal_damping_per_s,
        },
    )
    state = solver.initial_state(model, problem)
    fields.create(out / "fields.h5", model.mesh.n_nodes)
    fields.append(out / "fields.h5", 0.0, *solver.fields(problem, state))
    checkpoint.save(ck_path, state, chash)
    return state


def _resume(model: Model, solver: Solver, problem, out: Path, chash: str, balance: Balance):
    """Continue from the checkpoint: the record and the fields cut back to its sample."""
    ck_path = out / "checkpoint.npz"
    if not ck_path.exists():
        raise RunError(f"{ck_path}: no checkpoint to resume from; run again with --overwrite")
    state = checkpoint.load(ck_path, chash, solver.state_type)
    res_path = out / "results.h5"
    results.truncate(res_path, state.sample)
    balance.update(results.energy_matrix(res_path))
    if (out / "fields.h5").exists():
        fields.truncate(out / "fields.h5", state.sample / problem.grid.sample_rate)
    else:  # a run begun before field snapshots existed: keep them from here on
        fields.create(out / "fields.h5", model.mesh.n_nodes)
    return state


def _run_once(cfg, step_cfg, out, resume, model, basis, modal, progress, t_start) -> dict:
    """One attempt of :func:`run`; ``step_cfg`` is ``cfg`` with the step actually used.
    Returns the run's part of the summary."""
    chash = config_hash(cfg)
    solver = get_solver(cfg.solver.kind)
    problem = solver.prepare(step_cfg, model, modal)
    res_path, ck_path = out / "results.h5", out / "checkpoint.npz"
    if resume and results.is_complete(res_path):
        return run_figures(cfg, model, solver, problem, res_path, 0.0, 0.0, True)
    balance = Balance()
    if resume:
        state = _resume(model, solver, problem, out, chash, balance)
    else:
        state = _start(cfg, model, basis, solver, problem, out, chash)
    writer = results.Writer(res_path, state.sample)
    integ = 0.0
    try:
        integ = _integrate(solver, cfg, problem, state, writer, balance, out, chash, progress)
    finally:
        writer.close()
    results.mark_complete(
        res_path,
        {
            "energy_balance_error": balance.error,
            "solver_details": json.dumps(solver.details(problem, state)),
        },
    )
    ck_path.unlink(missing_ok=True)
    wall = time.perf_counter() - t_start
    return run_figures(cfg, model, solver, problem, res_path, wall, integ, resume)


def _integrate(solver, cfg, problem, state, writer, balance, out, chash, progress) -> float:
    """The chunk loop; returns the wall time spent in the kernel.

    Chunks end on the field snapshot times (every FIELD_INTERVAL_S).
    """
    grid = problem.grid
    ck_path, fields_path = out / "checkpoint.npz", out / "fields.h5"
    every = max(1, round(FIELD_INTERVAL_S * grid.sample_rate))
    chunk = FIRST_CHUNK
    integ = 0.0
    last_ck = time.perf_counter()
    bar = _progress(grid.n_samples, grid.sample_rate, progress)
    bar.update(_reached(state.sample))
    with _Signals() as sigs, bar:
        while state.sample < grid.n_samples:
            t0 = time.perf_counter()
            s0 = state.sample
            rec = solver.advance(problem, state, min(chunk, every - state.sample % every))
            dt_wall = time.perf_counter() - t0
            integ += dt_wall
            writer.append(rec)
            if state.sample % every == 0 and state.sample < grid.n_samples:
                fields.append(fields_path, state.sample / grid.sample_rate,
                              *solver.fields(problem, state))
            balance.update(rec.buffers.energy)
            done = state.sample - s0
            chunk = max(1, int(done * CHUNK_WALL_S / max(dt_wall, 1e-3)))
            t_sim = (state.sample - 1) / grid.sample_rate
            bar.update(_reached(state.sample) - bar.n)
            f_now = float(instantaneous_frequency(t_sim, problem.exc))
            bar.set_postfix_str(
                (f"f={f_now:.0f} Hz, " if np.isfinite(f_now) else "")
                + f"{done * grid.steps_per_sample / max(dt_wall, 1e-9):.3g} steps/s, "
                f"balance {100 * balance.error:.3f}%",
                refresh=False,
            )
            if state.sample > 0.01 * grid.n_samples and balance.error > cfg.solver.max_energy_error:
                checkpoint.save(ck_path, state, chash)
                raise EnergyBalanceError(
                    f"energy balance error {balance.error:.3g} exceeds solver.max_energy_error "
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
