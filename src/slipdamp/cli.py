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
import re
import sys
import time
from collections import Counter
from pathlib import Path

from ._version import __version__
from .config import CASES, Config, case_config, config_hash, load_config, mode_label, to_toml
from .errors import InputError, RecordWriteError, RunError, closest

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


#: the named cases, for the help texts
CASE_NAMES = ", ".join(CASES)


def _add_config(p: argparse.ArgumentParser) -> None:
    p.add_argument("config", nargs="?", metavar="CONFIG", help="TOML configuration file")
    p.add_argument("--case", choices=list(CASES), metavar="NAME",
                   help=f"use a named case instead of CONFIG: {CASE_NAMES}")
    _add_set(p)


def _add_set(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a key (dotted, TOML literal value, list items by index: "
        "debond.0.x_mm=[100,200]), repeatable; keys in docs/config.md",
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
    progress = ProgressLine(sys.stderr, out=sys.stdout)
    try:
        result = run_hbm(setup, progress=progress)
    finally:  # an interrupt leaves no partial progress line on the terminal
        progress.close()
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


def cmd_run(args) -> int:
    from .jobs.console import run_text
    from .jobs.run import check_out_dir, run

    cfg = _config(args)
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise InputError(str(out), "exists and is not a directory")
    check_out_dir(out, args.resume, args.overwrite)
    outcome = run(cfg, out, resume=args.resume, overwrite=args.overwrite, progress=not args.quiet,
                  figures=not args.no_figures)
    print(run_text(outcome.summary))
    if outcome.analysis_error:
        print(f"warning: analysis skipped: {outcome.analysis_error}", file=sys.stderr)
    written = ", ".join(f"{out}/{name}" for name in outcome.written)
    print(f"wrote {written}")
    return 0


def cmd_analyze(args) -> int:
    from .analysis import AnalysisOptions
    from .jobs.analyze import analyze
    from .jobs.console import analysis_text

    run_dir = Path(args.dir)
    if not run_dir.is_dir():
        raise InputError(str(run_dir), "not a directory")
    opts = AnalysisOptions(estimator=args.estimator, window=args.window, pair=args.pair)
    a = analyze(run_dir, args.pristine, opts, figures=not args.no_figures)
    print(analysis_text(a))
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
        self.exit(2, f"error: {self.prog}: {_suggest_choice(message)} (see --help)\n")


_INVALID_CHOICE = re.compile(r"invalid choice: '(?P<word>[^']*)' \(choose from (?P<known>.*)\)$")


def _suggest_choice(message: str) -> str:
    """argparse's ``invalid choice: 'x' (choose from ...)`` with a "did you mean"."""
    m = _INVALID_CHOICE.search(message)
    if m is None:
        return message
    near = closest(m["word"], re.findall(r"'([^']*)'", m["known"]))
    return message + ("" if near is None else f"; did you mean {near!r}?")


def _add_workers(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--workers", type=int, default=None, help="local worker processes (default: cores)"
    )
    p.add_argument("--scheduler", metavar="ADDRESS", help="Dask scheduler, e.g. tcp://host:8786")
    p.add_argument("--quiet", action="store_true", help="no live overview")


def _parse_init(sub) -> None:
    p = sub.add_parser("init", help="print the TOML of a named case")
    p.add_argument("--case", dest="case_name", required=True, choices=list(CASES), metavar="NAME",
                   help=f"the named case: {CASE_NAMES}")
    _add_set(p)
    p.set_defaults(func=cmd_init)


def _parse_validate(sub) -> None:
    p = sub.add_parser("validate", help="check a configuration and report the model size")
    _add_config(p)
    p.set_defaults(func=cmd_validate)


def _parse_modes(sub) -> None:
    p = sub.add_parser("modes", help="modal analysis: DIR/modes.json and mode-shape figures")
    _add_config(p)
    p.add_argument("--out", required=True, metavar="DIR",
                   help="output directory (created): modes.json, mode_shapes.png")
    p.add_argument("--no-figure", action="store_true", help="skip the mode-shape figures")
    p.set_defaults(func=cmd_modes)


def _parse_nlmodes(sub) -> None:
    p = sub.add_parser(
        "nlmodes",
        help="backbone of a nonlinear mode (frequency, damping vs amplitude): "
        "DIR/backbone.json and DIR/backbone.png",
    )
    _add_config(p)
    p.add_argument("--mode", required=True, metavar="LABEL",
                   help="label of a stuck-interface mode, as `slipdamp modes` prints it: B1, T1, "
                   "... (any case: b1 is B1)")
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
                   help="epmc: fix the harmonics at 0..H everywhere (default: chosen per "
                   f"backbone, from 0..{NLMODES_HARMONICS} raised at the damping peak until "
                   "it settles to 0.5 %%; docs/nonlinear.md)")
    p.add_argument("--cutoff-hz", type=float, default=NLMODES_CUTOFF_HZ, metavar="F",
                   help=f"open-interface modes kept up to F (default {NLMODES_CUTOFF_HZ:g} Hz)")
    p.add_argument("--out", required=True, metavar="DIR",
                   help="output directory (created): backbone.json, backbone.png")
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
    p.add_argument("--out", required=True, metavar="DIR",
                   help="output directory (created): frf.json, frf.png")
    p.add_argument("--no-figure", action="store_true", help="skip DIR/frf.png")
    p.set_defaults(func=cmd_hbm)


def _parse_show(sub) -> None:
    p = sub.add_parser("show", help="draw the model schematic (PNG, SVG or PDF)")
    _add_config(p)
    p.add_argument("--out", required=True, metavar="FILE",
                   help="the figure to write; its suffix (.png, .svg or .pdf) sets the format")
    p.set_defaults(func=cmd_show)


def _parse_export_inp(sub) -> None:
    p = sub.add_parser(
        "export-inp",
        help="write a CalculiX input deck (default: the *FREQUENCY step, debonded surfaces free)",
    )
    _add_config(p)
    p.add_argument("--out", required=True, metavar="FILE.inp",
                   help="the input deck to write (CalculiX/ABAQUS, suffix .inp)")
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
    p.add_argument("--out", required=True, metavar="DIR",
                   help="run directory (created): config.toml, results.h5, fields.h5, "
                   "summary.json and the analysis")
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
    p.add_argument("--estimator", choices=("H1", "H2"), default="H1", type=str.upper,
                   help="FRF estimator: H1 = S_fx / S_ff (default), H2 = S_xx / S_xf")
    p.add_argument("--window", default="hann", help="FRF window (scipy name, or exponential:R)")
    p.add_argument(
        "--pair", type=int, default=None,
        help="pair of the loop figures (default: most dissipative)",
    )
    p.add_argument("--no-figures", action="store_true", help="skip DIR/figures/")
    p.set_defaults(func=cmd_analyze)


def _parse_export(sub) -> None:
    p = sub.add_parser(
        "export",
        help="export a run: uff (UFF 58 time series, and the FRF of an analysed run), "
        "vtk (ParaView time series, modes)",
    )
    p.add_argument("format", choices=("uff", "vtk"),
                   help="uff: UFF 58 time series (and FRF); vtk: ParaView time series and modes")
    p.add_argument("dir", metavar="DIR", help="run directory (holds results.h5)")
    p.add_argument(
        "--out", default=None, metavar="PATH",
        help="uff: file, default DIR/export/<DIR>.uff; vtk: directory, default DIR/export/vtk",
    )
    p.set_defaults(func=cmd_export)


def _float_list(text: str, flag: str, n: int | None = None) -> tuple[float, ...]:
    """Comma-separated numbers of a flag (n of them when n is given); InputError naming it."""
    try:
        vals = tuple(float(v) for v in text.split(","))
    except ValueError:
        raise InputError(flag, f"expected comma-separated numbers, got {text!r}") from None
    if n is not None and len(vals) != n:
        raise InputError(flag, f"expected {n} comma-separated numbers, got {text!r}")
    return vals


def _band(text: str | None) -> tuple[float, float] | None:
    if text is None:
        return None
    try:
        lo, hi = (float(v) for v in text.split(":"))
    except ValueError:
        raise InputError("--band", f"expected LO:HI in Hz, got {text!r}") from None
    if not 0 < lo < hi:
        raise InputError("--band", f"needs 0 < LO < HI, got {text!r}")
    return lo, hi


def cmd_identify(args) -> int:
    """``slipdamp identify ring-down|stepped-sine``: a measured backbone to DIR."""
    from .jobs.identify import (
        format_backbone,
        ring_down_backbone,
        stepped_sine_backbone,
        write_backbone,
    )

    mode = None if args.mode is None else mode_label(args.mode)
    sensor = None if args.sensor_mm is None else _float_list(args.sensor_mm, "--sensor-mm", 3)
    direction = None if args.direction is None else _float_list(args.direction, "--direction", 3)
    try:
        if args.method == "ring-down":
            if len(args.files) != 1:
                raise InputError("FILE", "ring-down reads one file")
            b = ring_down_backbone(args.files[0], channel=args.channel, band_hz=_band(args.band),
                                   mode=mode, sensor_mm=sensor, direction=direction)
        else:
            force = None if args.force_n is None else list(_float_list(args.force_n,
                                                                       "--force-n"))
            b = stepped_sine_backbone(args.files, force, mode=mode, sensor_mm=sensor,
                                      direction=direction)
    except InputError as exc:  # the library names its arguments; the CLI names its flags
        flag = {"band_hz": "--band", "series": args.files[0], "time": args.files[0],
                "frfs": "FILE", "frf": args.files[0]}.get(exc.where)
        if flag is None:
            raise
        raise InputError(flag, exc.reason) from None
    print(format_backbone(b))
    for p in write_backbone(b, _out_dir(args.out)):
        print(f"wrote {p}")
    return 0


def cmd_compare(args) -> int:
    """``slipdamp compare``: backbones overlaid, their differences to the first."""
    from .jobs.identify import compare_backbones, load_backbone

    for f in args.files:  # every input read before anything is written
        load_backbone(f)
    result, written = compare_backbones(args.files, _out_dir(args.out))
    for d in result["differences"]:
        if d.get("overlap") is False:
            print(f"{d['label']}: no amplitude in common with {result['reference']}")
        else:
            print(f"{d['label']} vs {result['reference']}: frequency within "
                  f"{100 * d['max_abs_frequency_difference']:.3g} %, damping ratio within "
                  f"{100 * d['max_abs_damping_difference']:.3g} % at "
                  f"{len(d['amplitude_mm'])} common amplitudes")
    for p in written:
        print(f"wrote {p}")
    return 0


def _parse_identify(sub) -> None:
    p = sub.add_parser(
        "identify",
        help="backbone (frequency, damping ratio against amplitude) of a measurement: "
        "ring-down (a free decay) or stepped-sine (FRFs at several force levels)",
    )
    p.add_argument("method", choices=("ring-down", "stepped-sine"),
                   help="ring-down: one free decay; stepped-sine: FRFs at several force levels")
    p.add_argument("files", nargs="+", metavar="FILE",
                   help="UFF 58 (.uff, .unv), CSV (.csv) or a slipdamp run directory")
    p.add_argument("--channel", metavar="N|NAME",
                   help="ring-down: the channel (number from 1, or name; default: the first "
                   "response channel)")
    p.add_argument("--band", metavar="LO:HI",
                   help="ring-down: band-pass in Hz (default: around the spectrum's dominant "
                   "peak)")
    p.add_argument("--force-n", metavar="F1,F2,...",
                   help="stepped-sine: the force amplitude (N) of each file's level")
    p.add_argument("--mode", metavar="LABEL",
                   help="label of the mode, written to the backbone (any case: b1 is B1)")
    p.add_argument("--sensor-mm", metavar="X,Y,Z",
                   help="sensor point (mm), when the file does not give it")
    p.add_argument("--direction", metavar="X,Y,Z",
                   help="measuring direction, when the file does not give it")
    p.add_argument("--out", required=True, metavar="DIR",
                   help="output directory: backbone.json, backbone.csv, backbone.png")
    p.set_defaults(func=cmd_identify)


def _parse_compare(sub) -> None:
    p = sub.add_parser("compare", help="overlay backbones (measured or computed) and write "
                       "their differences to the first")
    p.add_argument("files", nargs="+", metavar="BACKBONE.json",
                   help="backbone.json files of identify or nlmodes; the first is the reference")
    p.add_argument("--out", required=True, metavar="DIR",
                   help="output directory: compare.json, compare.png")
    p.set_defaults(func=cmd_compare)


def _parse_study(sub) -> None:
    p = sub.add_parser("study", help="parametric study: run, compare, overlay the cases")
    p.add_argument("file", nargs="?", metavar="STUDY.toml", help="study file")
    p.add_argument("--builtin", choices=BUILTIN_STUDIES, metavar="NAME",
                   help=f"a built-in study instead of STUDY.toml: {', '.join(BUILTIN_STUDIES)}")
    p.add_argument("--quick", action="store_true", help="coarse mesh, short sweep (built-ins)")
    p.add_argument("--out", required=True, metavar="DIR",
                   help="study directory (created): cases/, study.json, comparison.json, "
                   "tables.md, figures/")
    p.add_argument("--no-figures", action="store_true",
                   help="no figures of the cases nor overlays of the study")
    _add_workers(p)
    p.set_defaults(func=cmd_study)


def _parse_reproduce(sub) -> None:
    p = sub.add_parser("reproduce", help="the main job: reproduce the paper's results")
    p.add_argument("--out", default="results", metavar="DIR",
                   help="output directory (created; default results): report.html and "
                   "everything it is built from")
    p.add_argument("--quick", action="store_true", help="coarse meshes, 0.1-s sweeps (minutes)")
    p.add_argument(
        "--solver", default="reduced", choices=SOLVER_KINDS,
        help="reduced (default, docs/reduced.md) or explicit (reference runs)",
    )
    p.add_argument("--no-robustness", action="store_true",
                   help="skip the findings' verdicts across the contact band (the cases "
                        "run again at the band's ends)")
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
    _parse_identify,
    _parse_compare,
    _parse_study,
    _parse_reproduce,
)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``slipdamp`` and its subcommands (:data:`SUBCOMMANDS`)."""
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
    """Run one command line; returns the exit status (0 success, 2 invalid input, 1 a
    job that failed while running)."""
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
