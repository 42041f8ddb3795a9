"""The friction work of a sweep in tracked orders n f_exc(t), beside the paper's fixed bands."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from .style import WIDTH_IN, energy_unit, save_figure, style


def plot_order_work(window_hz, window_work_j, fixed: dict[str, float],
                    tracked: dict[str, float], path) -> list[Path]:
    """Left: each tracked order's work per window against the excitation frequency.
    Right: the record's friction work split by the fixed bands n f1 -/+ h f1 and by the
    tracked orders (keys are the parts: bands or orders 1-6, residual, above cut-off); both
    in the energy unit that keeps their largest value >= 1 (style.energy_unit)."""
    w = np.asarray(window_work_j, float)
    top = float(np.max(np.abs(w))) if w.size else 0.0
    unit, scale = energy_unit(top)
    top2 = max([abs(v) for v in (*fixed.values(), *tracked.values())], default=0.0)
    unit2, scale2 = energy_unit(top2)
    with style():
        fig = Figure(figsize=(WIDTH_IN, 3.6), layout="constrained")
        ax, ax2 = fig.subplots(1, 2, width_ratios=[3, 2])
        for n in range(w.shape[1]):
            ax.plot(window_hz, w[:, n] / scale, ".-", ms=3, label=f"order {n + 1}")
        ax.set_xscale("log")
        ax.set_xlabel("excitation frequency f_exc (Hz)")
        ax.set_ylabel(f"friction work per window ({unit})")
        ax.set_title("Tracked orders n f_exc(t)")
        ax.legend(fontsize=7, ncol=2)
        parts = list(fixed)
        x = np.arange(len(parts))
        ax2.bar(x - 0.2, [fixed[k] / scale2 for k in parts], 0.4, label="fixed bands n f₁")
        ax2.bar(x + 0.2, [tracked.get(k, 0.0) / scale2 for k in parts], 0.4,
                label="tracked orders n f_exc")
        ax2.set_xticks(x, parts, rotation=45, ha="right")
        ax2.set_ylabel(f"friction work ({unit2})")
        ax2.set_title("Where the work lies")
        ax2.legend(fontsize=7)
        return save_figure(fig, path)
