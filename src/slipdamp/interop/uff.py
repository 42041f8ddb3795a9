"""Universal File Format 58 export of a run's FRF and time series (pyuff).

DIR/export/<name>.uff holds, in this order:

* dataset 151 (header) and 164 (units: SI, metre-newton-kelvin, factors 1);
* when the run has been analysed (DIR/analysis.h5), dataset 58, function
  type 4 (FRF): the H1 estimate of the analysis stage, complex, abscissa
  frequency (Hz, specific data type 18), ordinate displacement (type 8,
  length exponent 1) over force (type 13, force exponent 1), i.e. m/N;
* dataset 58, function type 1 (time response): the excitation force (type 13,
  N) and the load-point displacement (type 8, m) and velocity (type 11, m/s)
  against time (type 17, s), at the record's sample rate.  Every run has
  these: a run without an analysis exports them alone, and says so.

Node numbers are 1-based mesh node numbers (the load node, the same one for
response and reference: a point FRF). Direction codes follow UFF: 1/2/3 =
+X/+Y/+Z, negative for the opposite sense. The response is the z
displacement (+3). The reference is the load direction's dominant axis, with
its sign.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..io import atomic_path
from ..model import build_model
from ..record import analysis_file, results
from ..record.results import Record

FRF, TIME = 4, 1
DISPLACEMENT, VELOCITY, FORCE, TIME_TYPE, FREQUENCY = 8, 11, 13, 17, 18


def direction_code(vector) -> int:
    """UFF direction code of the dominant axis of ``vector`` (+-1, +-2, +-3)."""
    v = np.asarray(vector, float)
    i = int(np.argmax(np.abs(v)))
    return int(np.sign(v[i]) * (i + 1))


@dataclass(frozen=True)
class UffExport:
    """What :func:`export_uff` wrote."""

    path: Path
    written: tuple[str, ...]  #: the datasets in the file, in order
    left_out: tuple[str, ...]  #: what the run has not got, with the reason


def _time_series(rec: Record, node: int, ref_dir: int, run_name: str) -> list[dict]:
    """Datasets 58 of the excitation force and the load point's displacement and velocity."""
    import pyuff

    common = dict(rsp_node=node, ref_node=node, rsp_ent_name="slipdamp", ref_ent_name="slipdamp")
    series = (
        ("excitation force", rec.force, FORCE, "N", dict(ordinate_force_unit_exp=1)),
        ("load-point displacement", rec.displacement, DISPLACEMENT, "m",
         dict(ordinate_len_unit_exp=1)),
        ("load-point velocity", rec.velocity, VELOCITY, "m/s",
         dict(ordinate_len_unit_exp=1)),
    )
    return [
        pyuff.prepare_58(
            func_type=TIME,
            id1=label,
            id2=run_name,
            rsp_dir=3 if kind != FORCE else ref_dir,
            ref_dir=ref_dir,
            data=np.asarray(data, float),
            x=rec.time,
            abscissa_spec_data_type=TIME_TYPE,
            abscissa_axis_units_lab="s",
            ordinate_spec_data_type=kind,
            ordinate_axis_units_lab=unit,
            orddenom_spec_data_type=0,
            z_axis_spec_data_type=0,
            **exps,
            **common,
        )
        for label, data, kind, unit, exps in series
    ]


def _frf(freq: np.ndarray, H: np.ndarray, node: int, ref_dir: int, run_name: str) -> dict:
    """Dataset 58 of the point FRF H1 (m/N)."""
    import pyuff

    ok = np.isfinite(H)
    return pyuff.prepare_58(
        func_type=FRF,
        id1="point FRF H1 (displacement / force)",
        id2=run_name,
        rsp_dir=3,
        ref_dir=ref_dir,
        data=H[ok].astype(complex),
        x=freq[ok],
        abscissa_spec_data_type=FREQUENCY,
        abscissa_axis_units_lab="Hz",
        ordinate_spec_data_type=DISPLACEMENT,
        ordinate_len_unit_exp=1,
        ordinate_axis_units_lab="m",
        orddenom_spec_data_type=FORCE,
        orddenom_force_unit_exp=1,
        orddenom_axis_units_lab="N",
        rsp_node=node,
        ref_node=node,
        rsp_ent_name="slipdamp",
        ref_ent_name="slipdamp",
    )


def uff_datasets(run_dir: Path) -> tuple[list[dict], tuple[str, ...], tuple[str, ...]]:
    """The pyuff dataset dicts of a run directory, their names and what is left out.

    The time series come from results.h5, which every run has; the FRF from
    analysis.h5, which only an analysed run has.
    """
    import pyuff

    run_dir = Path(run_dir)
    rec = results.load(run_dir, min_samples=2)
    if rec.load_node is None:  # a record written before the load point was stored
        model = build_model(rec.cfg)
        rec = replace(rec, load_node=int(model.load_node), load_direction=model.load_direction)
    node = rec.load_node + 1
    ref_dir = direction_code(rec.load_direction)
    sets = [
        pyuff.prepare_151(
            model_name=run_dir.name[:80],
            description="slipdamp run export",
            program="slipdamp",
            db_app="slipdamp",
        ),
        pyuff.prepare_164(
            units_code=1,
            units_description="SI: meter (newton)",
            temp_mode=2,
            length=1.0,
            force=1.0,
            temp=1.0,
            temp_offset=273.15,
        ),
    ]
    names = ["151 header", "164 units"]
    left_out: list[str] = []
    if (run_dir / "analysis.h5").is_file():
        a = analysis_file.read(run_dir / "analysis.h5", ["frf/frequency", "frf/H"])
        if np.isfinite(a["frf/H"]).any():
            sets.append(_frf(a["frf/frequency"], a["frf/H"], node, ref_dir, run_dir.name))
            names.append("58 point FRF H1")
        else:  # a free decay has no force to divide by
            left_out.append("the FRF (the run's analysis has none: a free decay is not forced)")
    else:
        left_out.append("the FRF (no analysis.h5: run `slipdamp analyze` to add it)")
    sets += _time_series(rec, node, ref_dir, run_dir.name)
    names += ["58 force time series", "58 displacement time series", "58 velocity time series"]
    return sets, tuple(names), tuple(left_out)


def export_uff(run_dir: str | Path, path: str | Path | None = None) -> UffExport:
    """Write the UFF file of a run (atomically); say what it holds and what it left out."""
    import pyuff

    run_dir = Path(run_dir)
    path = Path(path) if path is not None else run_dir / "export" / f"{run_dir.name}.uff"
    sets, names, left_out = uff_datasets(run_dir)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp:
        tmp.unlink()  # pyuff appends to an existing file
        pyuff.UFF(str(tmp)).write_sets(sets, mode="add")
    return UffExport(path, names, left_out)
