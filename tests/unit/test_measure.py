"""Measurements in: readers, and backbones identified from signals with a known backbone.

The free decays are built here from a prescribed backbone omega(a), zeta(a): the
amplitude and phase obey da/dt = -zeta(a) omega(a) a and dtheta/dt = omega(a)
(integrated to 1e-11), x = a cos(theta), plus a second mode, a third harmonic and
sensor noise.  The stepped-sine FRFs come from the single-nonlinear-mode model the
method assumes, X = A F / (omega(|X|)^2 - Omega^2 + 2 i zeta(|X|) omega(|X|) Omega),
solved for |X| at every line.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from slipdamp.errors import InputError
from slipdamp.measure import (
    FRF,
    Backbone,
    TimeSeries,
    identify_ring_down,
    identify_stepped_sine,
    phase_resonance,
    read_csv,
    read_measurement,
    read_uff,
    sdof_fit,
    select_channel,
)

F0_HZ = 40.0
FS = 2000.0


def omega_of(a_mm):
    """A softening mode: 2 % lower at large amplitude (rad/s; a in mm)."""
    return 2 * np.pi * F0_HZ * (1 - 0.02 * a_mm / (a_mm + 1.0))


def zeta_of(a_mm):
    """Micro-slip damping: 0.2 % at rest, a peak of 0.5 % near 2 mm."""
    return 0.002 + 0.003 * a_mm / (a_mm**2 / 4 + 1.0)


def decay(a0_mm=10.0, duration=30.0, snr_db=40.0, seed=1, extras=True):
    """Displacement (m), velocity (m/s) and acceleration (m/s^2) of the prescribed decay,
    each with its own white sensor noise snr_db below the channel's initial rms."""
    t = np.arange(int(duration * FS)) / FS

    def rhs(_, y):
        return [-zeta_of(y[0]) * omega_of(y[0]) * y[0], omega_of(y[0])]

    a, th = solve_ivp(rhs, (0, duration), [a0_mm, 0.0], t_eval=t, rtol=1e-11, atol=1e-13,
                      method="DOP853").y
    w = omega_of(a)
    adot = -zeta_of(a) * w * a
    a, adot = 1e-3 * a, 1e-3 * adot
    x = a * np.cos(th)
    v = adot * np.cos(th) - a * w * np.sin(th)
    acc = -2 * adot * w * np.sin(th) - a * w**2 * np.cos(th)  # adot^2-order terms dropped
    if extras:  # a second mode at 150 Hz (20 % of the first's amplitude) and a third harmonic
        w2 = 2 * np.pi * 150.0
        e2 = 2e-3 * np.exp(-0.004 * w2 * t)
        x = x + 0.02 * a * np.cos(3 * th) + e2 * np.cos(w2 * t)
        v = v - 0.06 * a * w * np.sin(3 * th) - e2 * w2 * np.sin(w2 * t)
        acc = acc - 0.18 * a * w**2 * np.cos(3 * th) - e2 * w2**2 * np.cos(w2 * t)
    rng = np.random.default_rng(seed)
    out = {}
    for name, y in (("displacement", x), ("velocity", v), ("acceleration", acc)):
        rms = np.sqrt(np.mean(y[: int(FS / F0_HZ) * 10] ** 2))
        out[name] = y + rng.normal(0.0, rms * 10 ** (-snr_db / 20), y.size)
    return t, out


def _middle(b: Backbone, fraction=0.8):
    """The points over the middle ``fraction`` of the backbone's log-amplitude range."""
    la = np.log(b.amplitude_mm)
    lo, hi = la.min(), la.max()
    cut = 0.5 * (1 - fraction) * (hi - lo)
    return (la >= lo + cut) & (la <= hi - cut)


@pytest.fixture(scope="module")
def signals():
    return decay()


@pytest.mark.parametrize("quantity", ["displacement", "velocity", "acceleration"])
def test_ring_down_recovers_the_prescribed_backbone(signals, quantity):
    """0.1 % in frequency and 5 % in damping over the middle 80 % of the amplitudes it
    reports, from every kind of channel.  Each channel's noise lies 40 dB below its own
    start, so the acceleration's (where the 150-Hz mode weighs 14 times more) is the
    noisiest: the span reported is a factor 2.5 at least (6.6 mm down to 2.6 mm or less).
    """
    t, channels = signals
    b = identify_ring_down(TimeSeries(t, channels[quantity], quantity, name=quantity))
    assert b.amplitude_mm.max() / b.amplitude_mm.min() > 2.5
    mid = _middle(b)
    a = b.amplitude_mm[mid]
    f_err = b.frequency_hz[mid] * 2 * np.pi / omega_of(a) - 1
    z_err = b.damping_ratio[mid] / zeta_of(a) - 1
    assert np.abs(f_err).max() < 1e-3, np.abs(f_err).max()
    assert np.abs(z_err).max() < 0.05, np.abs(z_err).max()
    # the 150-Hz mode is outside the band found around the dominant peak
    lo, hi = b.extra["band_hz"]
    assert lo < F0_HZ < hi < 150.0
    # the noisy tail is left out and said so, not reported
    assert any("noise" in n for n in b.notes)
    assert b.amplitude_mm.min() > 1e3 * 10 ** (-40 / 20) * 1e-3


def test_channels_give_the_same_backbone(signals):
    t, channels = signals
    bs = {q: identify_ring_down(TimeSeries(t, y, q)) for q, y in channels.items()}
    ref = bs["displacement"]
    grid = np.exp(np.linspace(*np.log(np.quantile(ref.amplitude_mm, [0.1, 0.9])), 12))
    for q in ("velocity", "acceleration"):
        b = bs[q]
        order = np.argsort(b.amplitude_mm)
        z = np.interp(grid, b.amplitude_mm[order], b.damping_ratio[order])
        r_order = np.argsort(ref.amplitude_mm)
        z_ref = np.interp(grid, ref.amplitude_mm[r_order], ref.damping_ratio[r_order])
        assert np.abs(z / z_ref - 1).max() < 0.05, q


def test_linear_oscillator_gives_a_constant_damping_ratio():
    """A viscous SDOF (zeta 0.5 %), noise 60 dB below the start: every point within 2 %."""
    t = np.arange(int(20 * FS)) / FS
    w = 2 * np.pi * F0_HZ
    zeta = 0.005
    x = np.exp(-zeta * w * t) * np.cos(w * np.sqrt(1 - zeta**2) * t)
    x += np.random.default_rng(3).normal(0, 1e-3 / np.sqrt(2), t.size)
    b = identify_ring_down(TimeSeries(t, x, "displacement"))
    assert b.amplitude_mm.size >= 5
    np.testing.assert_allclose(b.damping_ratio, zeta, rtol=0.02)
    np.testing.assert_allclose(b.frequency_hz, F0_HZ * np.sqrt(1 - zeta**2), rtol=1e-3)
    # the standard deviations are of the size of the scatter about the truth
    spread = np.std(b.damping_ratio / zeta - 1)
    assert 0.2 < np.median(b.damping_ratio_sd / zeta) / max(spread, 1e-6) < 20


@pytest.mark.parametrize("bad, where", [
    (lambda t, x: (t, np.where(np.arange(x.size) == 50, np.nan, x)), "series"),
    (lambda t, x: (t[::-1].copy(), x), "time"),
    (lambda t, x: (t + 1e-4 * np.sin(t), x), "time"),
    (lambda t, x: (t[:100], x[:100]), "series"),
    (lambda t, x: (t, np.cos(2 * np.pi * F0_HZ * t)), "series"),
    (lambda t, x: (t, np.exp(0.05 * t) * np.cos(2 * np.pi * F0_HZ * t)), "series"),
])
def test_bad_signals_are_refused_naming_the_argument(bad, where):
    t = np.arange(int(10 * FS)) / FS
    x = np.exp(-0.01 * 2 * np.pi * F0_HZ * t) * np.cos(2 * np.pi * F0_HZ * t)
    tt, xx = bad(t, x)
    with pytest.raises(InputError) as err:
        identify_ring_down(TimeSeries(tt, xx, "displacement", name="x"))
    assert err.value.where == where


def test_a_band_above_nyquist_and_a_force_channel_are_refused():
    t = np.arange(int(10 * FS)) / FS
    x = np.exp(-0.01 * 2 * np.pi * F0_HZ * t) * np.cos(2 * np.pi * F0_HZ * t)
    with pytest.raises(InputError) as err:
        identify_ring_down(TimeSeries(t, x, "displacement"), band_hz=(30.0, 1200.0))
    assert err.value.where == "band_hz" and "Nyquist" in err.value.reason
    with pytest.raises(InputError) as err:
        identify_ring_down(TimeSeries(t, x, "force"))
    assert err.value.where == "series"


# -- stepped sine ----------------------------------------------------------------------

A_MODAL = 2.0  # 1/kg, phi_sensor phi_force
FORCES = (0.002, 0.02, 0.1, 0.5, 2.0, 10.0)  # N: 0.016 to 16 mm


def snm_frf(force_n: float, f_hz: np.ndarray) -> np.ndarray:
    """Receptance X/F (m/N) of the single-nonlinear-mode model at each line."""
    def D(a_mm, W):
        w = omega_of(a_mm)
        return w**2 - W**2 + 2j * zeta_of(a_mm) * w * W

    out = np.empty(f_hz.size, complex)
    for i, W in enumerate(2 * np.pi * f_hz):
        a_mm = brentq(lambda a, W=W: a * abs(D(a, W)) - 1e3 * A_MODAL * force_n, 0.0, 1e4,
                      xtol=1e-14, rtol=1e-14)
        out[i] = A_MODAL / D(a_mm, W)
    return out


def test_stepped_sine_recovers_the_backbone_of_a_single_nonlinear_mode():
    """6 force levels: 0.05 % in frequency and 3 % in damping at every level."""
    f = np.linspace(37.0, 42.0, 251)
    frfs = [FRF(f, snm_frf(F, f), "displacement", name=f"{F} N", force_n=F) for F in FORCES]
    b = identify_stepped_sine(frfs, mode="B1")
    assert b.method == "stepped-sine" and b.amplitude_mm.size == len(FORCES)
    a = b.amplitude_mm
    np.testing.assert_allclose(b.frequency_hz * 2 * np.pi, omega_of(a), rtol=5e-4)
    np.testing.assert_allclose(b.damping_ratio, zeta_of(a), rtol=0.03)
    assert np.all(np.diff(a) > 0)  # rising force, rising amplitude
    eq = b.extra["equivalent_linear"]
    assert len(eq["damping_ratio"]) == len(FORCES)
    # at the lowest, nearly linear level the two methods agree
    assert eq["damping_ratio"][0] == pytest.approx(b.damping_ratio[0], rel=0.03)


def test_sdof_fit_and_phase_resonance_of_a_linear_receptance():
    f = np.linspace(30, 50, 401)
    W = 2 * np.pi * f
    w, z = 2 * np.pi * 40.0, 0.01
    H = 1.5 / (w**2 - W**2 + 2j * z * w * W)
    fit = sdof_fit(f, H)
    assert fit.omega == pytest.approx(w, rel=1e-9) and fit.zeta == pytest.approx(z, rel=1e-9)
    assert fit.modal_constant.real == pytest.approx(1.5, rel=1e-9)
    pr = phase_resonance(f, H)
    assert pr.omega == pytest.approx(w, rel=1e-5)
    assert pr.amplitude == pytest.approx(1.5 / (2 * z * w**2), rel=1e-3)
    with pytest.raises(InputError, match="no resonance"):
        phase_resonance(f[:50], H[:50])


# -- readers -----------------------------------------------------------------------------


def test_uff_time_series_and_frf_in_other_units_read_as_si(tmp_path):
    pyuff = pytest.importorskip("pyuff")
    t = np.arange(200) / 1000.0
    y = np.sin(2 * np.pi * 40 * t)
    f = np.linspace(10, 100, 91)
    H = 1.0 / (1e4 - (2 * np.pi * f) ** 2 + 50j * f)
    sets = [
        pyuff.prepare_164(units_code=2, units_description="mm (newton)", temp_mode=2,
                          length=1000.0, force=1.0, temp=1.0, temp_offset=273.15),
        pyuff.prepare_15(node_nums=[7], def_cs=[0], disp_cs=[0], color=[0],
                         x=[300.0], y=[15.0], z=[6.0]),
        # acceleration in g (label), displacement in mm (from dataset 164)
        pyuff.prepare_58(func_type=1, id1="acc", rsp_node=7, rsp_dir=3, ref_node=7, ref_dir=3,
                         data=y, x=t, abscissa_spec_data_type=17, abscissa_axis_units_lab="s",
                         ordinate_spec_data_type=12, ordinate_len_unit_exp=1,
                         ordinate_axis_units_lab="g", orddenom_spec_data_type=0,
                         z_axis_spec_data_type=0),
        pyuff.prepare_58(func_type=1, id1="disp", rsp_node=7, rsp_dir=-2, ref_node=7,
                         ref_dir=3, data=y, x=t, abscissa_spec_data_type=17,
                         ordinate_spec_data_type=8, ordinate_len_unit_exp=1,
                         orddenom_spec_data_type=0, z_axis_spec_data_type=0),
        pyuff.prepare_58(func_type=4, id1="frf", rsp_node=7, rsp_dir=3, ref_node=7, ref_dir=3,
                         data=H, x=f, abscissa_spec_data_type=18, ordinate_spec_data_type=8,
                         ordinate_len_unit_exp=1, orddenom_spec_data_type=13,
                         orddenom_force_unit_exp=1, z_axis_spec_data_type=0),
    ]
    path = tmp_path / "m.uff"
    pyuff.UFF(str(path)).write_sets(sets, mode="add")
    acc, disp, frf = read_uff(path)
    assert acc.quantity == "acceleration" and acc.unit == "m/s^2"
    np.testing.assert_allclose(acc.values, 9.80665 * y, rtol=1e-9, atol=1e-12)
    assert disp.quantity == "displacement"
    np.testing.assert_allclose(disp.values, 1e-3 * y, rtol=1e-9, atol=1e-15)
    assert disp.direction == (0.0, -1.0, 0.0) and disp.sensor_mm == (300.0, 15.0, 6.0)
    assert isinstance(frf, FRF) and frf.quantity == "displacement"
    np.testing.assert_allclose(frf.values, 1e-3 * H, rtol=1e-9)
    assert select_channel([acc, disp, frf], "DISP", TimeSeries) is disp
    assert select_channel([acc, disp, frf], "2", TimeSeries) is disp
    with pytest.raises(InputError, match="did you mean 'disp'"):
        select_channel([acc, disp, frf], "dips", TimeSeries)


def test_uff_of_another_kind_and_not_a_uff_file_are_refused(tmp_path):
    pyuff = pytest.importorskip("pyuff")
    path = tmp_path / "nodes.uff"
    pyuff.UFF(str(path)).write_sets([pyuff.prepare_15(node_nums=[1], def_cs=[0], disp_cs=[0],
                                                      color=[0], x=[0.0], y=[0.0], z=[0.0])],
                                    mode="add")
    with pytest.raises(InputError, match="holds no UFF 58") as err:
        read_uff(path)
    assert err.value.where == str(path)
    junk = tmp_path / "junk.uff"
    junk.write_text("hello\nworld\n")
    with pytest.raises(InputError, match="not a UFF file"):
        read_measurement(junk)
    other = tmp_path / "data.bin"
    other.write_bytes(b"\x00\x01binary")
    with pytest.raises(InputError, match="not a UFF"):
        read_measurement(other)


def test_csv_time_series_and_frf_levels(tmp_path):
    p = tmp_path / "decay.csv"
    p.write_text("time_s,tip_m,tip_v_m_s,base_a_m_s2,hammer_n\n0,1,2,3,4\n0.001,5,6,7,8\n")
    x, v, a, f = read_csv(p)
    assert [c.quantity for c in (x, v, a, f)] == ["displacement", "velocity", "acceleration",
                                                  "force"]
    np.testing.assert_array_equal(a.values, [3, 7])
    q = tmp_path / "frf.csv"
    q.write_text("frequency_hz,amplitude_m_n,phase_deg,force_n\n"
                 "10,1,-90,0.5\n11,2,-90,0.5\n10,3,0,1.0\n11,4,0,1.0\n")
    lo, hi = read_csv(q)
    assert lo.force_n == 0.5 and hi.force_n == 1.0
    np.testing.assert_allclose(lo.values, [-1j, -2j], atol=1e-15)
    np.testing.assert_allclose(hi.values, [3, 4])
    bad = tmp_path / "bad.csv"
    bad.write_text("time_s,tip\n0,1\n")
    with pytest.raises(InputError, match="must end in"):
        read_csv(bad)
    bad.write_text("seconds,tip_m\n0,1\n")
    with pytest.raises(InputError, match="must start with time_s"):
        read_csv(bad)


def test_backbone_json_round_trip_and_nlmodes_backbones():
    b = Backbone("ring-down", np.array([1.0, 0.5]), np.array([40.0, 40.1]),
                 np.array([0.01, 0.02]), frequency_sd_hz=np.array([0.1, 0.2]), mode="B1",
                 sensor_mm=(300.0, 30.0, 6.0), extra={"band_hz": [32.0, 50.0]})
    d = b.to_json()
    back = Backbone.from_json(d)
    np.testing.assert_array_equal(back.amplitude_mm, b.amplitude_mm)
    assert back.mode == "B1" and back.sensor_mm == (300.0, 30.0, 6.0)
    assert back.extra["band_hz"] == [32.0, 50.0]
    assert b.csv_text().splitlines()[0] == "amplitude_mm,frequency_hz,damping_ratio,frequency_sd_hz"
    computed = {"mode": "B1", "method": "epmc", "tip_amplitude_mm": [0.1, 1.0, 2.0],
                "frequency_hz": [54.0, 53.9, 53.8], "damping_ratio": [1e-4, 1e-3, 2e-3],
                "converged": [True, False, True]}
    c = Backbone.from_json(computed)
    np.testing.assert_array_equal(c.amplitude_mm, [0.1, 2.0])  # the unconverged level left out
