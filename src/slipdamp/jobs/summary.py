"""DIR/summary.json, the figures of a run: the one writer of the file.

The summary has two parts (docs/results-format.md):

* the run's own figures (:func:`run_figures`): what ran, the model size, the
  step, the record, FDE, AFDP, the energy balance, the contact states, wall
  times; the run job computes them when it ends;
* the analysis fields (:data:`ANALYSIS_KEYS`): f1, the FRF peaks, eta_n,
  SE_RMS^(1), AFDP and NSE from the analysis stage, null until it has run, or
  ``analysis_error`` saying why it could not.

:func:`write_summary` joins them and writes the file atomically; both the
run job and the analyze job go through it.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._version import __version__
from ..analysis.run_analysis import AnalysisSummary
from ..config import Config, config_hash
from ..contact.normal import KIND_NAMES, tangent_at_pressure
from ..contact.parameters import ContactParameters
from ..contact.states import OPEN, SLIP, STICK
from ..io import write_json
from ..model import Model
from ..modes import LABELLED_MODES, solve_modes
from ..provenance import provenance
from ..record import results, schema
from ..solver import Solver

#: the summary keys the analysis stage fills (null until it runs)
ANALYSIS_KEYS = ("f1_hz", "frf_peaks_hz", "eta_n", "se_rms_1")


#: floor of the balance's scale as a share of the energy stored at t = 0 (Balance)
STATIC_SHARE = 0.01


@dataclass
class Balance:
    """Running energy-balance figures of a record (J).

    The balance error is max |W_ext - (KE + SE + penalty - E_0 + FDE + E_visc +
    stick loss)| / max(|W_ext|, |KE + SE + penalty - E_0|) over the record
    (docs/contact.md): a forced run's scale is the work put in, a free decay's
    the energy it starts with.  E_visc (``energy/viscous``) is every viscous
    dissipation: the material damping (``energy/material``, a part of it) and the
    explicit solver's numerical damping (the rest); the material part is therefore
    not added again.  The scale is at least :data:`STATIC_SHARE` of the energy
    stored at t = 0 (a clamped interface's static state), whose first step settles
    by about 3e-5 of it and would otherwise fail a weakly loaded run at its start.
    """

    e0: float = math.nan
    max_w: float = 0.0
    max_moved: float = 0.0  #: max |KE + SE + penalty - E_0|
    max_res: float = 0.0

    def update(self, energy: np.ndarray) -> None:
        """Take in the energy rows (samples, schema.ENERGY) of a chunk."""
        if energy.shape[0] == 0:  # a resume from the checkpoint of t = 0
            return
        e = energy.T
        stored = e[schema.KINETIC] + e[schema.STRAIN] + e[schema.PENALTY]
        if math.isnan(self.e0):
            self.e0 = float(stored[0])
        w = e[schema.EXTERNAL_WORK]
        res = w - (
            stored - self.e0 + e[schema.FRICTION] + e[schema.VISCOUS] + e[schema.STICK_LOSS]
        )
        self.max_w = max(self.max_w, float(np.abs(w).max()))
        self.max_moved = max(self.max_moved, float(np.abs(stored - self.e0).max()))
        self.max_res = max(self.max_res, float(np.abs(res).max()))

    @property
    def error(self) -> float:
        scale = max(self.max_w, self.max_moved, STATIC_SHARE * abs(self.e0))
        return self.max_res / scale if scale > 0 else 0.0


def _stuck_b1(res_path: Path, model: Model) -> float | None:
    """The stuck limit's B1 (Hz) as the run recorded it with its projection modes (the
    same LABELLED_MODES solve), solved again for a record without them."""
    modes = results.projection_modes(res_path)
    if modes is None:
        return solve_modes(model, LABELLED_MODES, "stuck").by_label().get("B1")
    return dict((lab, hz) for lab, lim, hz in modes if lim == "stuck").get("B1")


def _normal_stiffness(cp: ContactParameters, res_path: Path, n_pairs: int) -> dict:
    """The normal law and the stiffness it gives the pairs (docs/results-format.md):
    the largest tangent dp/dh any pair can take (eps_N of the linear law, k_max of the
    others), and the range over the pairs of the tangent at their pressure at t = 0."""
    law = cp.normal_law
    if not n_pairs:
        return {"normal_law": KIND_NAMES[law.kind], "penalty_normal_pa_per_m": None,
                "normal_tangent_initial_pa_per_m": None}
    p0 = results.read_sample(res_path, "contact/pressure", 0)
    k0 = tangent_at_pressure(law, cp.eps_n, p0)
    return {
        "normal_law": KIND_NAMES[law.kind],
        "penalty_normal_pa_per_m": float(cp.max_normal_stiffness.max()),
        "normal_tangent_initial_pa_per_m": [float(k0.min()), float(k0.max())],
    }


def run_figures(
    cfg: Config, model: Model, solver: Solver, problem, res_path: Path, wall_s: float,
    integration_s: float, resumed: bool,
) -> dict:
    """The run's part of the summary, computed from its record (analysis fields null)."""
    E = results.energy_matrix(res_path)
    details = results.solver_details(res_path)
    capped = details.pop("capped_pair_steps", None)
    if cfg.solver.kind == "reduced":  # differs from steps_per_sample after a refinement
        details["configured_steps_per_sample"] = cfg.solver.reduced_steps_per_sample
    balance = Balance()
    balance.update(E)
    counts = results.read(res_path, ["contact/state_counts"])["contact/state_counts"].sum(axis=0)
    n_ps = max(1, int(counts.sum()))
    grid = problem.grid
    t_end = (E.shape[0] - 1) / grid.sample_rate
    fde = float(E[-1, schema.FRICTION])
    n_pairs = problem.n_pairs
    f1 = _stuck_b1(res_path, model)
    n_steps = E.shape[0] * grid.steps_per_sample
    return {
        "solver": cfg.solver.kind,
        "solver_details": details,
        "version": __version__,
        "config_hash": config_hash(cfg),
        "provenance": provenance(),
        "n_dofs": model.n_dofs,
        "n_contact_pairs": model.pairs.n_pairs,
        "dt_s": grid.dt,
        "dt_stable_s": solver.stable_step(problem),
        "dt_courant_s": problem.dt_courant,
        "steps_per_sample": grid.steps_per_sample,
        "sample_rate_hz": grid.sample_rate,
        "antialias_hz": grid.antialias_hz,
        "n_steps": n_steps,
        "t_end_s": t_end,
        "fde_j": fde,
        "afdp_w": fde / t_end if t_end > 0 else None,
        "energy_balance_error": balance.error,
        "stick_loss_j": float(E[-1, schema.STICK_LOSS]),
        # material damping's dissipation (part of the viscous; solver/damping.py)
        "material_damping_j": float(E[-1, schema.MATERIAL]),
        "viscous_j": float(E[-1, schema.VISCOUS]),
        "max_external_work_j": balance.max_w,
        "elastic_slip_m": problem.contact.gamma_crit,
        **_normal_stiffness(problem.contact, res_path, n_pairs),
        "fraction_open": counts[OPEN] / n_ps if n_pairs else None,
        "fraction_stick": counts[STICK] / n_ps if n_pairs else None,
        "fraction_slip": counts[SLIP] / n_ps if n_pairs else None,
        # pair-steps whose stick stiffness mu p_N / gamma hit its cap eps_T_max
        "fraction_capped": capped / n_ps if (n_pairs and capped is not None) else None,
        "f1_hz": f1,
        "frf_peaks_hz": None,
        "eta_n": None,
        "se_rms_1": None,
        "wall_time_s": wall_s,
        "integration_wall_time_s": integration_s,
        "us_per_step": 1e6 * integration_s / n_steps if integration_s > 0 else None,
        "resumed": resumed,
    }


def analysis_fields(a: AnalysisSummary) -> dict:
    """The summary's analysis fields from an analysis."""
    out = {
        "f1_hz": a.f1_hz,
        "frf_peaks_hz": list(a.frf_peaks_hz.values()),
        "frf_peak_labels": list(a.frf_peaks_hz),
        "eta_n": a.eta_n,
        "se_rms_1": a.se_rms_1,
        "afdp_w": a.afdp_w,
    }
    if a.nse is not None:
        out["nse"] = a.nse
    return out


def write_summary(
    run_dir: Path,
    run: dict,
    analysis: AnalysisSummary | None = None,
    analysis_error: str | None = None,
) -> dict:
    """Write DIR/summary.json: the run's figures ``run``, with the analysis fields of
    ``analysis`` or the reason ``analysis_error`` it could not run.  Returns the summary."""
    summary = {k: v for k, v in run.items() if k not in ("frf_peak_labels", "nse",
                                                          "analysis_error")}
    if analysis is not None:
        summary.update(analysis_fields(analysis))
    if analysis_error is not None:
        summary["analysis_error"] = analysis_error
    write_json(Path(run_dir) / "summary.json", summary)
    return summary


def read_summary(run_dir: Path) -> dict | None:
    """DIR/summary.json, or None if the directory holds none."""
    path = Path(run_dir) / "summary.json"
    return json.loads(path.read_text()) if path.is_file() else None
