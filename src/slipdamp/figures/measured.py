"""Backbones at a sensor, measured or computed: frequency and damping ratio against the
first-harmonic displacement amplitude (mm), on a logarithmic amplitude axis.

Any number of backbones on one figure (``slipdamp identify`` draws one,
``slipdamp compare`` many); standard deviations, where a backbone has them,
as error bars of one standard deviation.  Plain data in, PNG out.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from .style import SMALL, WIDTH_IN, save_figure, style

MARKERS = ("o", "s", "^", "v", "D", "<", ">", "P", "X")


def plot_backbones(curves: list[tuple[str, object]], path, title: str = "") -> list[Path]:
    """Write the two-panel figure of ``curves`` to ``path`` (PNG); returns the paths.

    Parameters
    ----------
    curves : list of (label, Backbone)
        Each backbone's ``amplitude_mm`` (mm), ``frequency_hz`` (Hz), ``damping_ratio``
        (-) and optional ``frequency_sd_hz``, ``damping_ratio_sd``.
    path : str or Path
        The PNG file.
    title : str
        The figure's title.
    """
    with style():
        fig = Figure(figsize=(WIDTH_IN, 3.6), layout="constrained")
        ax_f, ax_z = fig.subplots(1, 2, sharex=True)
        for i, (label, b) in enumerate(curves):
            a = np.asarray(b.amplitude_mm, float)
            color, marker = f"C{i % 10}", MARKERS[i % len(MARKERS)]
            for ax, v, sd, scale in ((ax_f, b.frequency_hz, b.frequency_sd_hz, 1.0),
                                     (ax_z, b.damping_ratio, b.damping_ratio_sd, 100.0)):
                v = scale * np.asarray(v, float)
                ax.plot(a, v, "-", color=color, lw=1.0, marker=marker, ms=3, label=label)
                if sd is not None:
                    ax.errorbar(a, v, yerr=scale * np.asarray(sd, float), fmt="none",
                                ecolor=color, elinewidth=0.6, alpha=0.6)
        ax_f.set_ylabel("frequency (Hz)")
        ax_z.set_ylabel("damping ratio ζ (%)")
        for ax in (ax_f, ax_z):
            ax.set_xscale("log")
            ax.set_xlabel("displacement amplitude, first harmonic (mm)")
            ax.grid(True, which="major", lw=0.4, alpha=0.5)
        ax_z.legend(fontsize=SMALL, loc="best")
        if title:
            fig.suptitle(title)
        return save_figure(fig, path, formats=("png",))
