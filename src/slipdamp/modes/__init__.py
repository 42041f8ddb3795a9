"""Modal analysis: eigen-solution in the stuck and open limits, automatic labels."""

from .eigen import (
    LABELLED_MODES,
    ModalResult,
    constraint_basis,
    frequency_shifts,
    limit_frequencies,
    solve_modes,
)
from .labels import label_modes, section_fractions

__all__ = [
    "LABELLED_MODES",
    "limit_frequencies",
    "ModalResult",
    "constraint_basis",
    "frequency_shifts",
    "label_modes",
    "section_fractions",
    "solve_modes",
]
