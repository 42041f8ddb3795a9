"""What ``slipdamp run`` and ``slipdamp analyze`` print: their summaries, rounded.

The files keep full precision (DIR/summary.json, DIR/analysis.json); the
command line shows each figure with its unit and the digits that mean
something: four significant digits for energies, powers and times, two
decimals of Hz for frequencies, three significant digits for the loss factors
eta_n, each named by its harmonic n (eta_1 .. eta_6).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from ..analysis.run_analysis import AnalysisSummary

#: width of the names column
NAME_WIDTH = 24


def sig(x: float | None, digits: int = 4) -> str:
    """``x`` to ``digits`` significant digits (``-`` for None).

    >>> sig(32.30281514900116), sig(5.005466277920796e-07), sig(None)
    ('32.3', '5.005e-07', '-')
    """
    return "-" if x is None else f"{x:.{digits}g}"


def hz(x: float | None) -> str:
    """A frequency in Hz to two decimals (``-`` for None).

    >>> hz(485.8297566479725)
    '485.83 Hz'
    """
    return "-" if x is None else f"{x:.2f} Hz"


def eta_text(eta_n: Sequence[float]) -> str:
    """The loss factors by harmonic: ``eta_1 0.0941, eta_2 0.000301, ...``.

    eta_n = S_hyst,n / SE_RMS^(1) (docs/analysis.md), a ratio of energies:
    dimensionless.

    >>> eta_text([2.82, 0.0216])
    'eta_1 2.82, eta_2 0.0216'
    """
    return ", ".join(f"eta_{n} {v:.3g}" for n, v in enumerate(eta_n, start=1))


def peaks_text(peaks_hz: Mapping[str, float]) -> str:
    """FRF peaks by mode label: ``B1 485.83 Hz, T1 2919.05 Hz`` (unlabelled ones left out)."""
    return ", ".join(f"{k} {hz(v)}" for k, v in peaks_hz.items() if k and v is not None) or "-"


def _lines(rows: list[tuple[str, str]]) -> str:
    return "\n".join(f"{name:>{NAME_WIDTH}}: {value}" for name, value in rows)


def _percent(x: float | None) -> str:
    return "-" if x is None else f"{100 * x:.1f} %"


def run_text(summary: Mapping) -> str:
    """The lines ``slipdamp run`` prints for DIR/summary.json ``summary``.

    Parameters
    ----------
    summary : mapping
        DIR/summary.json (jobs/summary.py): SI values, keys with their unit.

    Returns
    -------
    str
        One line per figure, ``name: value unit``.
    """
    s = summary
    rows = [
        ("model", f"{s['n_dofs']} dofs, {s['n_contact_pairs']} contact pairs"),
        ("time step", f"{sig(1e6 * s['dt_s'])} us, {s['n_steps']} steps, "
                      f"{sig(s['t_end_s'])} s simulated"),
        ("integration wall time", f"{sig(s['integration_wall_time_s'], 3)} s"
         + ("" if s.get("us_per_step") is None else f" ({sig(s['us_per_step'], 3)} us per step)")),
        ("friction energy FDE", f"{sig(s['fde_j'])} J"),
        ("mean power AFDP", "-" if s.get("afdp_w") is None else f"{sig(s['afdp_w'])} W"),
        ("energy balance error", f"{sig(100 * s['energy_balance_error'], 2)} %"),
    ]
    if s.get("fraction_open") is not None:
        rows.append(("contact pair-steps", f"{_percent(s['fraction_open'])} open, "
                     f"{_percent(s['fraction_stick'])} stick, "
                     f"{_percent(s['fraction_slip'])} slip"))
    if s.get("eta_n") is not None:
        rows.append(("f1", hz(s.get("f1_hz"))))
        labels = s.get("frf_peak_labels")
        if labels and s.get("frf_peaks_hz"):
            rows.append(("FRF peaks", peaks_text(dict(zip(labels, s["frf_peaks_hz"],
                                                          strict=False)))))
        rows.append(("loss factors eta_n", eta_text(s["eta_n"])))
    return _lines(rows)


def analysis_text(a: AnalysisSummary) -> str:
    """The lines ``slipdamp analyze`` prints for an analysis ``a``.

    Parameters
    ----------
    a : AnalysisSummary
        The analysis (DIR/analysis.json).

    Returns
    -------
    str
        f1 and its source, the FRF peaks (Hz), AFDP (W), SE_RMS^(1) (J), the
        loss factors eta_n by n and, with a pristine run, NSE.
    """
    source = {"frf": "the B1 peak of the FRF", "modes": "the stuck B1 mode"}.get(
        a.f1_source, a.f1_source)
    rows = [
        ("f1", f"{hz(a.f1_hz)} ({source})"),
        ("FRF peaks", peaks_text(a.frf_peaks_hz)),
        ("mean power AFDP", f"{sig(a.afdp_w)} W"),
        ("strain energy SE_RMS^(1)", f"{sig(a.se_rms_1)} J"),
        ("loss factors eta_n", eta_text(a.eta_n)),
    ]
    if a.nse is not None:
        rows.append(("NSE", sig(a.nse)))
    return _lines(rows)
