"""Command-line interface: a thin layer over the Python API.

Argument parsing and printing only: every command calls a job of
:mod:`slipdamp.jobs` (or a writer of :mod:`slipdamp.interop`).  Exit status
(docs/config.md): 0 success; 2 invalid input (one line on stderr,
``error: <key or file>: <reason>``, nothing written); 1 a job that failed
while running.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections import Counter
from pathlib import Path

from ._version import __version__
from .config import CASES, Config, case_config, config_hash, load_config, to_toml
from .errors import InputError, RecordWriteError, RunError

# Each command imports its job when it runs, so that ``slipdamp --help`` and the
# quick commands start in a fraction of a second (the solvers pull in numba,
# the figures matplotlib).

#: choices of ``export-inp`` (interop/inp.py STEPS, INTERFACES) and of the
#: built-in studies (studies/builtin.py BUILTIN), spelled here for the same reason;
#: tests/unit/test_cli.py checks them against their sources
INP_STEPS = ("frequency", "transient")
INP_INTERFACES = ("open", "bonded", "contact")
BUILTIN_STUDIES = ("cof", "pattern", "position", "size", "elastic-slip", "damping", "amplitude")
SOLVER_KINDS = ("explicit", "reduced")
#: methods and defaults of ``nlmodes`` (jobs/nlmodes.py METHODS, DEFAULT_HARMONICS;
#: nonlinear/fe.py DEFAULT_CUTOFF_HZ, DEFAULT_LEVELS), checked by tests/system/test_nlmodes_cli.py
NLMODES_METHODS = ("epmc", "qsma")
NLMODES_HARMONICS = 3
NLMODES_CUTOFF_HZ = 5000.0
NLMODES_LEVELS = 30
#: defaults of ``hbm`` (jobs/hbm.py DEFAULT_HARMONICS; nonlinear/fe.py DEFAULT_CUTOFF_HZ),
#: checked by tests/system/test_hbm_cli.py
HBM_HARMONICS = 3
HBM_CUTOFF_HZ = 5000.0
#: defaults of ``hbm --max-step`` and ``--points-per-peak`` (nonlinear/continuation.py
#: DEFAULT_MAX_STEP, DEFAULT_POINTS_PER_PEAK), checked by tests/system/test_hbm_cli.py
HBM_MAX_STEP = 0.1
HBM_POINTS_PER_PEAK = 12


def _add_config(p: argparse.ArgumentParser) -> None:
    p.add_argument("config", nargs="?", metavar="CONFIG", help="TOML configuration file")
    p.add_argument("--case", choices=list(CASES), help="use a named case instead of CONFIG")
    p.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a key (dotted, TOML literal value), repeatable",
    )


def _config(args) -> Config:
    if args.config is not None and args.case is not None:
        raise InputError("--case", "give CONFIG or --case, not both")
    if args.config is None and args.case is None:
        raise InputError("CONFIG", "missing: give a configuration file or --case NAME")
    if args.case is not None:
        return case_config(args.case, args.overrides)
    return load_config(args.config, args.overrides)


def _out_dir(path: str) -> Path:
    """Create the output directory (only called once the input is known valid)."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise InputError(str(p), "exists and is not a directory")
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(str(p), f"cannot create output directory: {exc.strerror}") from None
    return p


def _out_file(path: str, suffixes: tuple[str, ...]) -> Path:
    p = Path(path)
    if p.suffix.lower() not in suffixes:
        raise InputError(str(p), f"expected a file name ending in {' or '.join(suffixes)}")
    if p.is_dir():
        raise InputError(str(p), "is a directory")
    if not p.parent.exists():
        raise InputError(str(p), f"directory {p.parent} does not exist")
    return p


# -- commands -------------------------------------------------------------------------


def cmd_init(args) -> int:
    cfg = case_config(args.case_name, args.overrides)
    header = (
        f"slipdamp {__version__}: case {args.case_name} (config hash {config_hash(cfg)})\n"
        "Units are in the key names; every key is documented in docs/config.md.\n"
        "Keys left out take their defaults (load point: free-end top corner)."
    )
    sys.stdout.write(to_toml(cfg, header))
    return 0


def cmd_validate(args) -> int:
    from .model import build_model

    cfg = _config(args)
    model = build_model(cfg)
    src = args.config or f"case {args.case}"
    print(
        f"ok: {src} (config hash {config_hash(cfg)}): {model.n_dofs} dofs, "
        f"{model.mesh.elements.shape[0]} elements, {model.pairs.n_pairs} contact pairs"
    )
    for i, r in enumerate(model.debonds):
        print(
            f"  debond[{i}] interface {r.interface}: requested {r.requested_area * 1e6:.1f} mm^2, "
            f"realised {r.realised_area * 1e6:.1f} mm^2 ({r.n_faces} faces, {r.n_pairs} pairs)"
        )
    return 0


def cmd_modes(args) -> int:
    from .jobs.modes import write_modes
    from .modes.report import format_table, modal_analysis

    cfg = _config(args)
    out = _out_dir(args.out)
    modal = modal_analysis(cfg)
    print(format_table(modal))
    print(f"modal analysis: {modal.wall_time_s:.2f} s")
    for p in write_modes(modal, out, figure=not args.no_figure):
        print(f"wrote {p}")
    return 0


def cmd_nlmodes(args) -> int:
    from .jobs.nlmodes import (
        format_backbone,
        parse_amplitudes,
        prepare_nlmodes,
        run_nlmodes,
        write_nlmodes,
    )

    amplitudes = None if args.amplitudes is None else parse_amplitudes(args.amplitudes)
    cfg = _config(args)
    setup = prepare_nlmodes(
        cfg,
        args.mode,
        method=args.method,
        amplitudes=amplitudes,
        harmonics=args.harmonics,
        cutoff_hz=args.cutoff_hz,
        levels=args.levels,
        name=args.case or Path(args.config).stem,
    )
    print(setup.describe())
    out = _out_dir(args.out)
    result = run_nlmodes(setup)
    print(format_backbone(result))
    for p in write_nlmodes(result, out, figure=not args.no_figure):
        print(f"wrote {p}")
    return 0


def cmd_hbm(args) -> int:
    from .jobs.hbm import ProgressLine, parse_band, parse_forces, prepare_hbm, run_hbm, write_hbm

    band = parse_band(args.frequency_hz)
    forces = parse_forces(args.amplitude_n)
    cfg = _config(args)
    setup = prepare_hbm(
        cfg,
        band,
        forces,
        harmonics=args.harmonics,
        cutoff_hz=args.cutoff_hz,
        run_dir=args.run,
        name=args.case or Path(args.config).stem,
        max_step=args.max_step,
        points_per_peak=args.points_per_peak,
    )
    print(setup.describe())
    out = _out_dir(args.out)
    result = run_hbm(setup, progress=ProgressLine(sys.stdout))
    for p in write_hbm(result, out, figure=not args.no_figure):
        print(f"wrote {p}")
    for c in result.failed:
        print(f"error: hbm: F = {c.force_n:g} N: {c.error}", file=sys.stderr)
    return 1 if result.failed else 0


def cmd_show(args) -> int:
    from .figures.schematic import plot_model

    cfg = _config(args)
    path = _out_file(args.out, (".png", ".svg", ".pdf"))
    plot_model(cfg, path=path, name=args.case or Path(args.config).stem)
    print(f"wrote {path}")
    return 0


def cmd_export_inp(args) -> int:
    from .interop.inp import write_inp
    from .model import build_model

    cfg = _config(args)
    path = _out_file(args.out, (".inp",))
    timing = args.duration_s is not None or args.dt_s is not None
    step = args.step or ("transient" if timing else "frequency")
    interface = args.interface or ("contact" if step == "transient" else "open")
    write_inp(
        cfg,
        build_model(cfg),
        path,
        step=step,
        interface=interface,
        duration_s=args.duration_s,
        dt_s=args.dt_s,
        title=f"slipdamp {config_hash(cfg)}",
    )
    print(f"wrote {path} ({step} step, interface {interface}, {path.stat().st_size / 1e6:.2f} MB)")
    return 0


#: summary keys ``slipdamp run`` prints
RUN_KEYS = (
    "n_dofs",
    "n_contact_pairs",
    "dt_s",
    "n_steps",
    "t_end_s",
    "integration_wall_time_s",
    "us_per_step",
    "fde_j",
    "afdp_w",
    "energy_balance_error",
    "fraction_open",
    "fraction_stick",
    "fraction_slip",
)


def cmd_run(args) -> int:
    from .jobs.run import check_out_dir, run

    cfg = _config(args)
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise InputError(str(out), "exists and is not a directory")
    check_out_dir(out, args.resume, args.overwrite)
    outcome = run(cfg, out, resume=args.resume, overwrite=args.overwrite, progress=not args.quiet,
                  figures=not args.no_figures)
    summary = outcome.summary
    for k in RUN_KEYS:
        print(f"{k:>24}: {summary[k]}")
    if outcome.analysis_error:
        print(f"warning: analysis skipped: {outcome.analysis_error}", file=sys.stderr)
    elif summary.get("eta_n") is not None:
        print(f"{'f1_hz':>24}: {summary['f1_hz']}")
        print(f"{'eta_n':>24}: " + " ".join(f"{v:.3g}" for v in summary["eta_n"]))
    written = ", ".join(f"{out}/{name}" for name in outcome.written)
    print(f"wrote {written}")
    return 0


def cmd_analyze(args) -> int:
    from .analysis import AnalysisOptions
    from .jobs.analyze import analyze

    run_dir = Path(args.dir)
    if not run_dir.is_dir():
        raise InputError(str(run_dir), "not a directory")
    opts = AnalysisOptions(estimator=args.estimator, window=args.window, pair=args.pair)
    a = analyze(run_dir, args.pristine, opts, figures=not args.no_figures)
    peaks = ", ".join(f"{k} {v:.2f} Hz" for k, v in a.frf_peaks_hz.items())
    print(f"{'f1_hz':>24}: {a.f1_hz:.3f} ({a.f1_source})")
    print(f"{'frf_peaks':>24}: {peaks}")
    print(f"{'afdp_w':>24}: {a.afdp_w:.4g}")
    print(f"{'se_rms_1':>24}: {a.se_rms_1:.4g}")
    print(f"{'eta_n':>24}: " + " ".join(f"{v:.3g}" for v in a.eta_n))
    if a.nse is not None:
        print(f"{'nse':>24}: {a.nse:.4f}")
    print(
        f"wrote {run_dir / 'analysis.json'}"
        + ("" if args.no_figures else f" and {run_dir / 'figures'}/")
    )
    return 0


def cmd_study(args) -> int:
    from .jobs.study import study_job
    from .studies import builtin_study, load_study, study_from_dict

    if (args.file is None) == (args.builtin is None):
        raise InputError("study", "give a STUDY.toml file or --builtin NAME (one of them)")
    _check_workers(args)
    if args.builtin is not None:
        study = study_from_dict(builtin_study(args.builtin, quick=args.quick), name=args.builtin)
    else:
        if args.quick:
            raise InputError("--quick", "applies to --builtin studies only")
        study = load_study(args.file)
    out = Path(args.out)
    statuses, comparison = study_job(
        study, out, workers=args.workers, scheduler=args.scheduler, progress=not args.quiet,
        figures=not args.no_figures,
    )
    failed = [s for s in statuses.values() if s.status == "failed"]
    for s in statuses.values():
        wall = "" if s.wall_time_s is None else f"{s.wall_time_s:8.1f} s"
        print(f"{s.status:>8}  {s.hash}  {wall:>10}  {s.label}")
    for s in failed:
        print(f"error: case {s.label!r} ({s.hash}) failed: {s.error}", file=sys.stderr)
    if comparison is not None:
        figs = "" if args.no_figures else f" and {out / 'figures'}/"
        print(f"wrote {out / 'comparison.json'}, {out / 'tables.md'}{figs}")
    return 1 if failed else 0


def cmd_export(args) -> int:
    run_dir = Path(args.dir)
    if not run_dir.is_dir():
        raise InputError(str(run_dir), "not a directory")
    if args.format == "uff":
        from .interop.uff import export_uff

        export = export_uff(run_dir, args.out)
        print(f"wrote {export.path}: {', '.join(export.written)}")
        for what in export.left_out:
            print(f"left out {what}")
        return 0
    from .interop.vtk import export_vtk

    paths = export_vtk(run_dir, args.out)
    print(f"wrote {len(paths)} files to {paths[0].parent} (open beam.pvd in ParaView)")
    return 0


def cmd_reproduce(args) -> int:
    from .jobs.reproduce import reproduce

    out = _out_dir(args.out)
    _check_workers(args)
    index = reproduce(
        out,
        quick=args.quick,
        solver=args.solver,
        workers=args.workers,
        scheduler=args.scheduler,
        progress=not args.quiet,
        robustness=not args.no_robustness,
    )
    agree = sum(r["agrees"] is True for r in index["findings"])
    differ = sum(r["agrees"] is False for r in index["findings"])
    print(f"paper vs slipdamp: {agree} findings agree, {differ} differ")
    verdicts = Counter(r["robustness"].split(":")[0] for r in index["findings"]
                       if r.get("robustness"))
    if verdicts:
        print("robustness across the contact band: "
              + ", ".join(f"{n} {v}" for v, n in verdicts.most_common()))
    print(f"wrote {out / index['report']} ({index['wall_time_s'] / 60:.1f} min)")
    for lab in index["failed"]:
        print(f"error: case {lab!r} failed: {index['cases'][lab]['error']}", file=sys.stderr)
    return 1 if index["failed"] else 0


def _check_workers(args) -> None:
    if args.workers is not None and args.workers < 1:
        raise InputError("--workers", f"must be >= 1, got {args.workers}")


# -- the parser -----------------------------------------------------------------------


class _Parser(argparse.ArgumentParser):
    """argparse with the one-line ``error:`` message of the exit-status contract."""

    def error(self, message: str):  # noqa: D401 - argparse API
        self.exit(2, f"error: {self.prog}: {message} (see --help)\n")


def _add_workers(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--workers", type=int, default=None, help="local worker processes (default: cores)"
    )
    p.add_argument("--scheduler", metavar="ADDRESS", help="Dask scheduler, e.g. tcp://host:8786")
    p.add_argument("--quiet", action="store_true", help="no live overview")


def _parse_init(sub) -> None:
    p = sub.add_parser("init", help="print the TOML of a named case")
    p.add_argument("--case", dest="case_name", required=True, choices=list(CASES))
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    p.set_defaults(func=cmd_init)


def _parse_validate(sub) -> None:
    p = sub.add_parser("validate", help="check a configuration and report the model size")
    _add_config(p)
    p.set_defaults(func=cmd_validate)


def _parse_modes(sub) -> None:
    p = sub.add_parser("modes", help="modal analysis: DIR/modes.json and mode-shape figures")
    _add_config(p)
    p.add_argument("--out", required=True, metavar="DIR")
    p.add_argument("--no-figure", action="store_true", help="skip the mode-shape figures")
    p.set_defaults(func=cmd_modes)


def _parse_nlmodes(sub) -> None:
    p = sub.add_parser(
        "nlmodes",
        help="backbone of a nonlinear mode (frequency, damping vs amplitude): "
        "DIR/backbone.json and DIR/backbone.png",
    )
    _add_config(p)
    p.add_argument("--mode", required=True, metavar="LABEL", help="mode label: B1, T1, ...")
    p.add_argument("--method", choices=NLMODES_METHODS, default="epmc",
                   help="extended periodic motion concept (default) or quasi-static modal analysis")
    p.add_argument(
        "--amplitudes", metavar="A1,A2,...",
        help="modal amplitudes (kg^0.5 m), ascending (default: log-spaced from the stuck "
        "limit to gross slip or opening)",
    )
    p.add_argument("--levels", type=int, default=None, metavar="N",
                   help=f"number of automatic amplitudes (default {NLMODES_LEVELS})")
    p.add_argument("--harmonics", type=int, default=None, metavar="H",
                   help=f"epmc: harmonics 0..H (default {NLMODES_HARMONICS})")
    p.add_argument("--cutoff-hz", type=float, default=NLMODES_CUTOFF_HZ, metavar="F",
                   help=f"open-interface modes kept up to F (default {NLMODES_CUTOFF_HZ:g} Hz)")
    p.add_argument("--out", required=True, metavar="DIR")
    p.add_argument("--no-figure", action="store_true", help="skip DIR/backbone.png")
    p.set_defaults(func=cmd_nlmodes)


def _parse_hbm(sub) -> None:
    p = sub.add_parser(
        "hbm",
        help="forced response by harmonic balance (amplitude vs frequency, stability): "
        "DIR/frf.json and DIR/frf.png",
    )
    _add_config(p)
    p.add_argument("--frequency-hz", required=True, metavar="A,B",
                   help="from A to B Hz (continuation follows folds; B < A sweeps down)")
    p.add_argument("--amplitude-n", required=True, metavar="F1,F2,...",
                   help="amplitudes (N) of the force F cos(2 pi f t) at the load point, "
                   "one curve each")
    p.add_argument("--harmonics", type=int, default=None, metavar="H",
                   help=f"harmonics 0..H (default {HBM_HARMONICS})")
    p.add_argument("--run", metavar="RUN_DIR",
                   help="overlay the sweep FRF |H| x F of this run (its analysis.h5)")
    p.add_argument("--cutoff-hz", type=float, default=HBM_CUTOFF_HZ, metavar="F",
                   help=f"open-interface modes kept up to F (default {HBM_CUTOFF_HZ:g} Hz)")
    p.add_argument("--max-step", type=float, default=HBM_MAX_STEP, metavar="S",
                   help="largest continuation step, in units of the band and of the largest "
                   f"stuck linear response (default {HBM_MAX_STEP:g})")
    p.add_argument("--points-per-peak", type=float, default=HBM_POINTS_PER_PEAK, metavar="N",
                   help="points across the half-power band of a resonance peak: the drawn "
                   "curve stays within 1/(2 N^2) of the computed one "
                   f"(default {HBM_POINTS_PER_PEAK:g})")
    p.add_argument("--out", required=True, metavar="DIR")
    p.add_argument("--no-figure", action="store_true", help="skip DIR/frf.png")
    p.set_defaults(func=cmd_hbm)


def _parse_show(sub) -> None:
    p = sub.add_parser("show", help="draw the model schematic (PNG, SVG or PDF)")
    _add_config(p)
    p.add_argument("--out", required=True, metavar="FILE")
    p.set_defaults(func=cmd_show)


def _parse_export_inp(sub) -> None:
    p = sub.add_parser(
        "export-inp",
        help="write a CalculiX input deck (default: the *FREQUENCY step, debonded surfaces free)",
    )
    _add_config(p)
    p.add_argument("--out", required=True, metavar="FILE.inp")
    p.add_argument("--step", choices=INP_STEPS, help="frequency (default) or transient")
    p.add_argument(
        "--interface",
        choices=INP_INTERFACES,
        help="debonded surfaces free, tied, or in frictional contact "
        "(default: contact with --step transient, else open)",
    )
    p.add_argument(
        "--duration-s", type=float, metavar="T",
        help="transient step length (default excitation.duration_s)",
    )
    p.add_argument(
        "--dt-s", type=float, metavar="DT",
        help="largest time increment (default 1 / (20 excitation.f_end_hz))",
    )
    p.set_defaults(func=cmd_export_inp)


def _parse_run(sub) -> None:
    p = sub.add_parser("run", help="transient run: DIR/results.h5 and DIR/summary.json")
    _add_config(p)
    p.add_argument("--out", required=True, metavar="DIR")
    p.add_argument("--resume", action="store_true", help="continue from DIR/checkpoint.npz")
    p.add_argument("--overwrite", action="store_true", help="replace a run already in DIR")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--no-figures", action="store_true",
                   help="the analysis without its figures (DIR/figures/)")
    p.set_defaults(func=cmd_run)


def _parse_analyze(sub) -> None:
    p = sub.add_parser("analyze", help="dissipation analysis of a run: analysis.json, figures")
    p.add_argument("dir", metavar="DIR", help="run directory (holds results.h5)")
    p.add_argument("--pristine", metavar="DIR", help="pristine run of the same sweep, for NSE")
    p.add_argument("--estimator", choices=("H1", "H2"), default="H1")
    p.add_argument("--window", default="hann", help="FRF window (scipy name, or exponential:R)")
    p.add_argument(
        "--pair", type=int, default=None,
        help="pair of the loop figures (default: most dissipative)",
    )
    p.add_argument("--no-figures", action="store_true")
    p.set_defaults(func=cmd_analyze)


def _parse_export(sub) -> None:
    p = sub.add_parser(
        "export",
        help="export a run: uff (UFF 58 time series, and the FRF of an analysed run), "
        "vtk (ParaView time series, modes)",
    )
    p.add_argument("format", choices=("uff", "vtk"))
    p.add_argument("dir", metavar="DIR", help="run directory (holds results.h5)")
    p.add_argument(
        "--out", default=None, metavar="PATH",
        help="uff: file, default DIR/export/<DIR>.uff; vtk: directory, default DIR/export/vtk",
    )
    p.set_defaults(func=cmd_export)


def _parse_study(sub) -> None:
    p = sub.add_parser("study", help="parametric study: run, compare, overlay the cases")
    p.add_argument("file", nargs="?", metavar="STUDY.toml", help="study file")
    p.add_argument("--builtin", choices=BUILTIN_STUDIES)
    p.add_argument("--quick", action="store_true", help="coarse mesh, short sweep (built-ins)")
    p.add_argument("--out", required=True, metavar="DIR")
    p.add_argument("--no-figures", action="store_true",
                   help="no figures of the cases nor overlays of the study")
    _add_workers(p)
    p.set_defaults(func=cmd_study)


def _parse_reproduce(sub) -> None:
    p = sub.add_parser("reproduce", help="the main job: reproduce the paper's results")
    p.add_argument("--out", default="results", metavar="DIR")
    p.add_argument("--quick", action="store_true", help="coarse meshes, 0.1-s sweeps (minutes)")
    p.add_argument(
        "--solver", default="reduced", choices=SOLVER_KINDS,
        help="reduced (default, docs/reduced.md) or explicit (reference runs)",
    )
    p.add_argument("--no-robustness", action="store_true",
                   help="skip the findings' verdicts across the contact band (about 4 min "
                        "with --quick)")
    _add_workers(p)
    p.set_defaults(func=cmd_reproduce)


#: the subcommands, in the order of ``slipdamp --help``
SUBCOMMANDS = (
    _parse_init,
    _parse_validate,
    _parse_modes,
    _parse_nlmodes,
    _parse_hbm,
    _parse_show,
    _parse_export_inp,
    _parse_run,
    _parse_analyze,
    _parse_export,
    _parse_study,
    _parse_reproduce,
)


def build_parser() -> argparse.ArgumentParser:
    ap = _Parser(
        prog="slipdamp",
        description="Friction-induced modal dissipation in debonded layered beams.",
    )
    ap.add_argument("--version", action="version", version=f"slipdamp {__version__}")
    sub = ap.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for add in SUBCOMMANDS:
        add(sub)
    return ap


# -- entry point ----------------------------------------------------------------------


def _exit_now(status: int) -> None:
    """End the process without the interpreter's clean-up: after a failed write
    HDF5 crashes while closing its files (a segmentation fault at exit).  Only
    for the command line (``argv`` None), never inside a caller's process."""
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(status)


def main(argv: list[str] | None = None) -> int:
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as exc:  # argparse: --help, --version, or its one-line usage error
        return exc.code if isinstance(exc.code, int) else 2
    t0 = time.perf_counter()
    try:
        status = args.func(args)
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except RunError as exc:
        print(f"error: {exc}", file=sys.stderr)
        if isinstance(exc, RecordWriteError) and argv is None:
            _exit_now(1)
        return 1
    except OSError as exc:  # a full disk, a vanished directory: the file and the reason
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"error: {where}{exc.strerror or exc}", file=sys.stderr)
        if argv is None:
            _exit_now(1)
        return 1
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return 130
    if args.command not in ("init",):
        print(f"done in {time.perf_counter() - t0:.1f} s", file=sys.stderr)
    return status


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
