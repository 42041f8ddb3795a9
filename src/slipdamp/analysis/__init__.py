"""Hybrid time-frequency dissipation analysis (paper Section 2.2 and 4.1).

Pure functions on numpy arrays in SI units:

* :mod:`.spectra`: ``psd``, ``csd`` (Eqs 17-18);
* :mod:`.frf`: ``frf`` H1/H2 (Eqs 19-20), averaged downsampled datasets (Fig. 4);
* :mod:`.peaks`: resonance peaks labelled with the model's modes;
* :mod:`.dissipation`: ``afdp`` (Eq. 23), ``hysteresis_area``;
* :mod:`.harmonics`: ``harmonic_dissipation``, per-harmonic loops and areas S_n;
* :mod:`.energy`: ``se_rms_band`` (Eq. 25), ``eta_n`` (Eq. 24), ``nse`` (Eq. 26);
* :mod:`.run_analysis`: all of them applied to one run's record, with typed results.
"""

from .dissipation import afdp, hysteresis_area
from .energy import eta_n, nse, se_rms_band
from .frf import downsampled_datasets, frf
from .harmonics import HarmonicDissipation, harmonic_bands, harmonic_dissipation
from .peaks import frf_peaks, label_peaks, label_peaks_between
from .run_analysis import (
    AnalysisOptions,
    AnalysisResult,
    AnalysisSummary,
    LimitModes,
    analyze_record,
)
from .spectra import csd, psd, window_array

__all__ = [
    "AnalysisOptions",
    "AnalysisResult",
    "AnalysisSummary",
    "HarmonicDissipation",
    "LimitModes",
    "afdp",
    "analyze_record",
    "csd",
    "downsampled_datasets",
    "eta_n",
    "frf",
    "frf_peaks",
    "harmonic_bands",
    "harmonic_dissipation",
    "hysteresis_area",
    "label_peaks",
    "label_peaks_between",
    "nse",
    "psd",
    "se_rms_band",
    "window_array",
]
