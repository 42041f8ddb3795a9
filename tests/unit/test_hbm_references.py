"""The linear references of ``slipdamp hbm`` and its figure."""

from __future__ import annotations

import numpy as np

from slipdamp.figures.forced_response import plot_forced_response, stability_segments
from slipdamp.jobs.hbm import FirstOrderModes


def test_first_order_receptance_is_the_direct_solve():
    """|[(K - w^2 M + i w C)^-1]_dd| of a 4-DOF system with non-proportional damping,
    from the first-order modes, against a direct solve at each frequency (measured
    agreement 1e-13)."""
    rng = np.random.default_rng(3)
    A = rng.normal(size=(4, 4))
    M = A @ A.T + 4 * np.eye(4)
    B = rng.normal(size=(4, 4))
    K = 50 * (B @ B.T + np.eye(4))
    C = np.diag([0.3, 0.0, 0.1, 0.05])  # not a combination of M and K
    w = np.linspace(0.5, 12.0, 301)
    for dof in (0, 2):
        modes = FirstOrderModes.of(M, K, C, dof)
        e = np.eye(4)[dof]
        direct = [abs(np.linalg.solve(K - x * x * M + 1j * x * C, e)[dof]) for x in w]
        np.testing.assert_allclose(modes.receptance(w), direct, rtol=1e-9)
    # the damped natural frequencies: |Im| of the eigenvalues, in +- pairs
    wd = np.sort(modes.damped_frequencies)
    np.testing.assert_allclose(wd[0::2], wd[1::2], rtol=1e-12)
    # undamped: the natural frequencies of (K, M)
    und = FirstOrderModes.of(M, K, None, 0)
    w2 = np.sort(np.linalg.eigvals(np.linalg.solve(M, K)).real)
    np.testing.assert_allclose(np.sort(und.damped_frequencies)[0::2], np.sqrt(w2), rtol=1e-10)


def test_stability_segments_join_up():
    segs = stability_segments([True, True, False, False, True])
    assert segs == [(0, 3, True), (2, 5, False), (4, 5, True)]


def test_figure_with_references_peaks_folds_and_unstable_parts(tmp_path):
    f = np.linspace(50.0, 58.0, 81)
    r = 10.0 / np.abs(1 - (f / 54) ** 2 + 0.01j)
    stable = np.ones(f.size, dtype=bool)
    stable[38:44] = False
    paths = plot_forced_response(
        [0.1, 1.0], [f, f], [r, 0.9 * r], [stable, np.ones(f.size, bool)],
        [np.array([38, 44]), np.zeros(0, int)], tmp_path / "frf.png",
        peaks=[[(54.0, float(r.max()), False)], [(54.0, 0.9 * float(r.max()), True)]],
        references={"stuck interface (linear)": (f, r), "open interface (linear)": (f, 2 * r)},
        sweep=(f, 1.1 * r), band_hz=(50.0, 58.0), title="t",
    )
    assert [p.name for p in paths] == ["frf.png"] and paths[0].stat().st_size > 10_000
    # and without peaks, references or a band
    plot_forced_response([1.0], [f], [r], [stable], [np.zeros(0, int)], tmp_path / "b.png")
    assert (tmp_path / "b.png").stat().st_size > 0
