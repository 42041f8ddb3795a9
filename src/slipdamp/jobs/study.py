"""The ``slipdamp study`` job: run the cases of a study on local worker processes or a
Dask cluster (resumable), then compare them, draw the overlays and write the tables.

Layout of a study directory DIR::

    DIR/study.json            cases (label, config hash, status, wall time, error)
    DIR/cases/<hash>/         one run directory per distinct config (slipdamp run)
    DIR/figures/, DIR/comparison.json, DIR/tables.md   written at the end (finish_study)

A case whose directory holds a complete, analysed run is not run again; a
case interrupted part-way resumes from its checkpoint. A case that fails is
reported with its error, the others go on, and the study reports failure.
Each worker runs one case at a time single-threaded (``NUMBA_NUM_THREADS=1``):
on a 2-core machine two single-threaded cases beat one two-threaded case
and do not stall each other's OpenMP barriers (docs/performance.md).
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import multiprocessing
import os
import queue
import signal
import sys
import threading
import time
import tomllib
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass, replace
from functools import partial
from pathlib import Path

from ..config import config_hash, to_toml, validate
from ..errors import InputError, RunError
from ..figures.study import study_figures
from ..io import write_json, write_text
from ..record import results
from ..report.tables import tables_markdown
from ..studies.compare import Comparison, compare, load_results
from ..studies.spec import CaseSpec, Study
from .run import run


def case_dir(root: Path, chash: str) -> Path:
    return Path(root) / "cases" / chash


def is_complete(d: Path) -> bool:
    """A run directory with a complete record, its summary and its analysis."""
    s = d / "summary.json"
    if not (s.is_file() and results.is_complete(d / "results.h5")):
        return False
    try:
        summary = json.loads(s.read_text())
    except (OSError, ValueError):
        return False
    return (d / "analysis.json").is_file() or bool(summary.get("analysis_error"))


#: environment of a worker process: every threaded library single-threaded
SINGLE_THREAD_ENV = {
    "NUMBA_NUM_THREADS": "1",
    "OMP_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
}


#: in a local pool's worker: the queue on which a case announces that it starts
_STARTED = None


def _init_worker(started=None) -> None:
    # the thread limits are in the environment the pool was spawned with (numba
    # reads it on import, before an initializer runs); here the parent watch and
    # the queue of started cases
    global _STARTED
    _STARTED = started
    _watch_parent()


def _single_threaded() -> None:
    """One compiled thread for this case (numba's setting is per calling thread)."""
    import numba

    numba.set_num_threads(1)


_WATCHING = False
_ORPHANED = False
#: seconds an orphaned worker allows its case to write the checkpoint before it exits
ORPHAN_GRACE_S = 20.0


def _watch_parent(interval_s: float = 2.0) -> None:
    """If the process that started this worker dies (SIGKILL, a crash), stop the case.

    An orphaned worker would otherwise go on computing, and could write into a
    case that a resumed study runs again. On reparenting it sends itself
    SIGTERM: the run writes its checkpoint and stops, the worker exits, and
    the next invocation resumes the case. An idle worker exits after
    ``ORPHAN_GRACE_S`` (it would otherwise wait forever on the task queue,
    whose write end its sibling workers hold).
    """
    global _WATCHING
    if _WATCHING:
        return
    _WATCHING = True
    parent = os.getppid()

    def watch():
        global _ORPHANED
        while os.getppid() == parent:
            time.sleep(interval_s)
        _ORPHANED = True
        os.kill(os.getpid(), signal.SIGTERM)  # a running case checkpoints and stops
        time.sleep(ORPHAN_GRACE_S)  # time for the checkpoint, then leave for good
        os._exit(3)

    threading.Thread(target=watch, name="slipdamp-parent-watch", daemon=True).start()


def run_case(config_toml: str, directory: str, figures: bool = True) -> dict:
    """Worker entry point: run (or resume, or skip) one case; return its summary
    (``figures``: draw the case's analysis figures).

    Plain arguments and result, so it pickles for process pools and Dask.
    """
    _single_threaded()
    _watch_parent()
    if _STARTED is not None:  # the case now occupies this worker (not just queued for one)
        _STARTED.put(directory)
    d = Path(directory)
    if is_complete(d):
        return json.loads((d / "summary.json").read_text())
    cfg = validate(tomllib.loads(config_toml))
    resume = (d / "checkpoint.npz").is_file() and (d / "results.h5").is_file()
    overwrite = not resume and d.is_dir() and any(d.iterdir())
    try:
        with open(os.devnull, "w") as null, contextlib.redirect_stdout(null):
            return run(cfg, d, resume=resume, overwrite=overwrite, progress=False,
                       figures=figures).summary
    finally:
        if _ORPHANED:  # nobody is left to take the result: do not wait for the next case
            os._exit(3)


@dataclass
class CaseStatus:
    label: str
    hash: str
    status: str  # pending | running | done | failed | skipped | interrupted
    wall_time_s: float | None = None
    error: str | None = None


@contextlib.contextmanager
def study_lock(root: Path):
    """Exclusive lock on DIR/.study.lock: two studies in one directory do not mix."""
    root.mkdir(parents=True, exist_ok=True)
    fh = open(root / ".study.lock", "w")
    try:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise InputError(
                str(root), "another slipdamp study is running in this directory"
            ) from None
        fh.write(f"{os.getpid()}\n")
        fh.flush()
        yield
    finally:
        fh.close()


def _write_status(root: Path, study: Study, statuses: dict[str, CaseStatus], croot=None) -> None:
    write_json(
        root / "study.json",
        {
            "cases_root": os.path.relpath(croot if croot is not None else root, root),
            "name": study.name,
            "title": study.title,
            "parameter": study.parameter,
            "cases": [vars(s) for s in statuses.values()],
        },
    )


class _Overview:
    """One live status line: cases done, runs running, ETA from the mean run time.

    Cases count study labels; runs count distinct configs (labels that share a
    config hash share one run), so at most ``workers`` runs are running: a run
    counts once a worker has started it, not while it waits in the pool's queue.
    On a Dask cluster (``cluster``) the scheduler decides what runs when: the
    line counts the runs submitted to it.
    """

    def __init__(self, n: int, workers: int, enabled: bool, cluster: bool = False):
        self.n, self.workers, self.enabled, self.cluster = n, workers, enabled, cluster
        self.t0 = time.perf_counter()
        self.times: list[float] = []

    def show(self, statuses: dict[str, CaseStatus]) -> None:
        if not self.enabled:
            return
        c = {k: 0 for k in ("done", "skipped", "running", "failed", "pending", "interrupted")}
        for s in statuses.values():
            c[s.status] += 1
        runs = {k: len({s.hash for s in statuses.values() if s.status == k})
                for k in ("running", "pending")}
        left = runs["running"] + runs["pending"]
        eta = ""
        if self.times and left:
            mean = sum(self.times) / len(self.times)
            eta = f", ETA {mean * left / max(1, self.workers) / 60:.1f} min"
        el = (time.perf_counter() - self.t0) / 60
        active = (f"{runs['running']} runs on the cluster" if self.cluster
                  else f"{runs['running']} of {self.workers} workers running")
        print(
            f"study: {c['done'] + c['skipped']}/{self.n} cases done ({c['skipped']} reused), "
            f"{active}, {runs['pending']} queued, {c['failed']} failed, "
            f"{el:.1f} min elapsed{eta}",
            file=sys.stderr,
            flush=True,
        )


def run_study(
    study: Study,
    root: str | Path,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool = True,
    cases_root: str | Path | None = None,
    figures: bool = True,
) -> dict[str, CaseStatus]:
    """Run every case of ``study`` into ``root``; return label -> status.

    Case directories live in ``cases_root``/cases/<hash> (default: ``root``), so
    several studies can share one pool of cases.  ``figures``: draw each case's
    analysis figures (a case run without them keeps none when reused).
    """
    root = Path(root)
    croot = Path(cases_root) if cases_root is not None else root
    if root.exists() and not root.is_dir():
        raise InputError(str(root), "exists and is not a directory")
    specs: dict[str, CaseSpec] = {c.label: c for c in study.all_cases()}
    cfgs = {label: c.config() for label, c in specs.items()}
    hashes = {label: config_hash(cfg) for label, cfg in cfgs.items()}
    with study_lock(root):
        write_text(root / "study.toml", _study_toml(study, hashes))
        statuses = {lab: CaseStatus(lab, h, "pending") for lab, h in hashes.items()}
        todo: dict[str, str] = {}  # hash -> config TOML, each distinct config once
        for lab, h in hashes.items():
            if is_complete(case_dir(croot, h)):
                statuses[lab].status = "skipped"
            else:
                todo.setdefault(h, to_toml(cfgs[lab]))
        n_workers = workers or os.cpu_count() or 1
        pool_size = max(1, min(n_workers, len(todo)))
        overview = _Overview(len(statuses), pool_size, progress, cluster=bool(scheduler))
        _write_status(root, study, statuses, croot)
        overview.show(statuses)
        if todo:
            task = partial(run_case, figures=figures)
            _execute(root, croot, study, todo, statuses, n_workers, scheduler, overview, task)
        for s in statuses.values():
            d = case_dir(croot, s.hash)
            if s.status in ("done", "skipped") and (d / "summary.json").is_file():
                s.wall_time_s = json.loads((d / "summary.json").read_text()).get("wall_time_s")
        _write_status(root, study, statuses, croot)
    return statuses


def _study_toml(study: Study, hashes: dict[str, str]) -> str:
    lines = [f"# slipdamp study {study.name}: {study.title}"]
    for c in study.all_cases():
        lines += [
            "",
            "[[cases]]",
            f"label = {json.dumps(c.label)}",
            f"hash = {json.dumps(hashes[c.label])}",
            f"case = {json.dumps(c.base or '')}",
            f"set = {json.dumps(list(c.overrides))}",
        ]
    return "\n".join(lines) + "\n"


def _execute(root, croot, study, todo, statuses, n_workers, scheduler, overview, task) -> None:
    by_hash: dict[str, list[str]] = {}
    for lab, s in statuses.items():
        by_hash.setdefault(s.hash, []).append(lab)

    def started(h):
        for lab in by_hash[h]:
            statuses[lab].status = "running"

    def finished(h, summary, error, t):
        for lab in by_hash[h]:
            st = statuses[lab]
            if error is None:
                st.status, st.wall_time_s = "done", summary.get("wall_time_s") or t
            else:
                st.status, st.error = "failed", error
        overview.times.append(t if error is not None else (summary.get("wall_time_s") or t))
        _write_status(root, study, statuses, croot)
        overview.show(statuses)

    if scheduler:
        _execute_dask(croot, todo, scheduler, started, finished, task)
        return
    ctx = multiprocessing.get_context("spawn")
    # spawned workers inherit the environment, read when they import numba and
    # numpy: one compiled thread and one BLAS thread per case
    saved = {k: os.environ.get(k) for k in SINGLE_THREAD_ENV}
    os.environ.update(SINGLE_THREAD_ENV)
    try:
        _run_pool(ctx, root, croot, study, todo, statuses, n_workers, started, finished, overview,
                  task)
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def _raise_interrupt(signum, frame):
    raise KeyboardInterrupt


def _run_pool(ctx, root, croot, study, todo, statuses, n_workers, started, finished, overview,
              task):
    """Local pool. SIGINT/SIGTERM stop it: each worker gets SIGTERM, on which its run
    writes a checkpoint and stops, so the same command resumes every case."""
    started_q = ctx.Queue()
    pool = ProcessPoolExecutor(
        max_workers=max(1, min(n_workers, len(todo))), mp_context=ctx, initializer=_init_worker,
        initargs=(started_q,),
    )
    in_main = threading.current_thread() is threading.main_thread()
    old = signal.signal(signal.SIGTERM, _raise_interrupt) if in_main else None
    try:
        _drive_pool(pool, root, croot, study, todo, statuses, started, finished, overview, task,
                    started_q)
    except KeyboardInterrupt:
        for proc in list(getattr(pool, "_processes", {}).values()):
            with contextlib.suppress(OSError):
                proc.terminate()  # SIGTERM: the run checkpoints and stops
        pool.shutdown(wait=True, cancel_futures=True)
        for st in statuses.values():
            if st.status in ("running", "pending"):
                st.status = "done" if is_complete(case_dir(croot, st.hash)) else "interrupted"
        _write_status(root, study, statuses, croot)
        raise RunError(
            f"study interrupted; finished cases are kept in {croot / 'cases'}, "
            "run the same command to resume"
        ) from None
    finally:
        if in_main:
            signal.signal(signal.SIGTERM, old)
    pool.shutdown(wait=True)


#: seconds between two looks at the pool (started cases), and between two overview lines
#: when nothing changed
POLL_S = 0.5
QUIET_S = 15.0


def _drive_pool(pool, root, croot, study, todo, statuses, started, finished, overview, task,
                started_q):
    """Submit every run and follow it.  A run is started when its worker says so on
    ``started_q`` (a future's ``running()`` is already true while it waits in the
    pool's call queue, which holds one more than the workers)."""
    t_start: dict = {}
    futs = {}
    by_dir = {}
    for h, toml in todo.items():
        d = str(case_dir(croot, h))
        futs[pool.submit(task, toml, d)] = h
        by_dir[d] = h
    pending = set(futs)
    last_show = time.perf_counter()
    while pending:
        done, pending = wait(pending, timeout=POLL_S, return_when=FIRST_COMPLETED)
        changed = False
        while True:  # the runs that started since the last look
            try:
                h = by_dir[started_q.get_nowait()]
            except queue.Empty:
                break
            if h not in t_start:
                t_start[h] = time.perf_counter()
                started(h)
                changed = True
        if changed and not done:
            overview.show(statuses)
            last_show = time.perf_counter()
        for f in done:
            h = futs[f]
            dt = time.perf_counter() - t_start.setdefault(h, time.perf_counter())
            try:
                finished(h, f.result(), None, dt)
            except Exception as exc:  # a failed case is reported, the others go on
                finished(h, None, f"{type(exc).__name__}: {exc}", dt)
            last_show = time.perf_counter()
        if time.perf_counter() - last_show > QUIET_S:
            overview.show(statuses)
            last_show = time.perf_counter()


def _execute_dask(root, todo, address, started, finished, task) -> None:
    try:
        from dask.distributed import Client, as_completed
    except ImportError:  # pragma: no cover - dask is a dependency
        raise InputError("--scheduler", "dask.distributed is not installed") from None
    try:
        client = Client(address, timeout=10)
    except OSError as exc:
        raise InputError("--scheduler", f"cannot connect to {address} ({exc})") from None
    with client:
        futs = {}
        t0 = time.perf_counter()
        for h, toml in todo.items():
            f = client.submit(
                task, toml, str(case_dir(root, h)), key=f"slipdamp-case-{h}", pure=False
            )
            futs[f] = h
            started(h)
        for f in as_completed(list(futs)):
            h = futs[f]
            try:
                finished(h, f.result(), None, time.perf_counter() - t0)
            except Exception as exc:
                finished(h, None, f"{type(exc).__name__}: {exc}", time.perf_counter() - t0)


def finish_study(out: Path, figures: bool = True) -> Comparison | None:
    """Compare the finished cases of the study in ``out``: comparison.json, tables.md,
    figures/.  None if no case has finished."""
    sj = json.loads((out / "study.json").read_text())
    done = load_results(out, sj)
    if not done:
        return None
    comparison = compare(out, sj)
    if figures:
        names = [p.name for p in study_figures(comparison, done, out / "figures")]
        comparison = replace(comparison, figures=names)
    write_json(out / "comparison.json", comparison.to_json())
    write_text(out / "tables.md", tables_markdown(comparison))
    return comparison


def study_job(
    study: Study,
    out: str | Path,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool = True,
    figures: bool = True,
    cases_root: str | Path | None = None,
) -> tuple[dict[str, CaseStatus], Comparison | None]:
    """Run a study into ``out``; compare and draw what finished. Returns (statuses, comparison).

    ``figures``: the cases' analysis figures and the study's overlays."""
    out = Path(out)
    statuses = run_study(
        study, out, workers=workers, scheduler=scheduler, progress=progress, cases_root=cases_root,
        figures=figures,
    )
    return statuses, finish_study(out, figures)
