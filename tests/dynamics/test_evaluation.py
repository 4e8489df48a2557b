"""EN 14363 post-processing and wear number on synthetic histories with known answers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from railwear.dynamics import evaluation as ev
from railwear.errors import InputError

V = 51.0 / 3.6  # m/s, the study speed
DT = 1.0 / 1000.0  # 1 kHz output


def _history(length_m=200.0):
    t = np.arange(0.0, length_m / V, DT)
    return t, V * t


def test_lowpass_passes_constant_and_slow_sine_blocks_fast_sine():
    t, _ = _history()
    const = np.full(t.size, 7.43e3)
    # a constant passes unchanged (DC gain 1; zero-phase filter with odd padding): 1e-9 relative
    np.testing.assert_allclose(ev.lowpass(const, DT), const, rtol=1e-9)
    slow = np.sin(2 * math.pi * 2.0 * t)
    fast = np.sin(2 * math.pi * 80.0 * t)
    core = slice(500, -500)  # away from the ends (filter start-up)
    # |H|^2 at 2 Hz = 1/(1 + 0.1^8): amplitude and phase kept to 1e-4
    np.testing.assert_allclose(ev.lowpass(slow, DT)[core], slow[core], atol=1e-4)
    # |H|^2 at 80 Hz = 1/(1 + 4^8) = 1.5e-5
    assert np.max(np.abs(ev.lowpass(fast, DT)[core])) < 3e-5
    # at the cut-off the zero-phase pair gives exactly -6 dB (|H|^2 = 1/2): 1 % tolerance
    cut = np.sin(2 * math.pi * 20.0 * t)
    assert np.max(np.abs(ev.lowpass(cut, DT)[core])) == pytest.approx(0.5, rel=1e-2)


def test_lowpass_rejects_coarse_output():
    with pytest.raises(InputError, match=r"dt_s: 0.02 s \(sampling 50 Hz\) is too coarse for a 20 "
                                         r"Hz low-pass"):
        ev.lowpass(np.zeros(100), 0.02)


def test_sliding_mean_of_constant_step_and_ramp():
    x = np.linspace(0.0, 20.0, 2001)
    c, m = ev.sliding_mean(x, np.full(x.size, 3.0))
    assert c[0] == 1.0 and np.all(np.diff(c) == 0.5) and c[-1] == 19.0
    np.testing.assert_allclose(m, 3.0, rtol=1e-12)
    # a step at x = 10 m: the window centred at 10 m sees half of it; the mean rises linearly
    # over 2 m (exact for the piecewise-linear interpolant, up to the 0.01 m grid: 0.5 %)
    step = np.where(x >= 10.0, 1.0, 0.0)
    c, m = ev.sliding_mean(x, step)
    assert m[c == 10.0][0] == pytest.approx(0.5, abs=5e-3)
    assert m[c == 8.5][0] == 0.0 and m[c == 11.0][0] == 1.0
    # a ramp: the centred mean equals the value at the centre
    c, m = ev.sliding_mean(x, 2.0 * x)
    np.testing.assert_allclose(m, 2.0 * c, rtol=1e-12)
    # zone: windows fully inside
    c, _ = ev.sliding_mean(x, x, zone_m=(5.0, 9.0))
    assert c[0] == 6.0 and c[-1] == 8.0
    with pytest.raises(InputError, match=r"zone_m: 1 m of history in the zone is shorter than"):
        ev.sliding_mean(x, x, zone_m=(5.0, 6.0))


def test_sliding_mean_of_a_sinusoid_over_its_wavelength():
    # a 2 m wavelength averages to zero over every 2 m window (tolerance: trapezoid error of
    # 1000 points per wavelength, 1e-6 of the amplitude)
    x = np.linspace(0.0, 40.0, 20001)
    _, m = ev.sliding_mean(x, np.sin(math.pi * x))
    assert np.max(np.abs(m)) < 1e-5


def test_safety_summary_known_forces():
    t, x = _history()
    n = t.size
    # leading wheelset in a curve to the left: outer (right) wheel flange pushes the wheel
    # left: F_y,R = +20 kN, inner wheel F_y,L = -12.57 kN (creep); Q = 120 kN / 80 kN
    fy = np.empty((n, 2, 2))
    q = np.empty((n, 2, 2))
    fy[:, 0] = (-12.57e3, 20.0e3)
    q[:, 0] = (80e3, 120e3)
    fy[:, 1] = (1e3, -2e3)
    q[:, 1] = (97e3, 97e3)
    # plus a 60 Hz ripple that the 20 Hz filter removes
    fy[:, 0, 1] += 5e3 * np.sin(2 * math.pi * 60.0 * t)
    p0 = 194.84e3
    r = ev.safety_summary(t, x, fy, q, p0, zone_m=(20.0, 180.0))
    # Y/Q on the right wheel = 20/120; left wheel guiding force +12.57 kN / 80 kN = 0.157
    assert r.max_Y_over_Q_per_wheel[0, 1] == pytest.approx(20 / 120, rel=1e-3)
    assert r.max_Y_over_Q_per_wheel[0, 0] == pytest.approx(12.57 / 80, rel=1e-3)
    assert r.max_Y_over_Q == pytest.approx(20 / 120, rel=1e-3)
    # sum Y of wheelset 0 = 7.43 kN (the study's Table 3 figure, used as a test number)
    assert r.max_sum_Y_2m_per_wheelset_N[0] == pytest.approx(7.43e3, rel=1e-3)
    assert r.max_sum_Y_2m_per_wheelset_N[1] == pytest.approx(1e3, rel=1e-3)
    assert r.sum_Y_limit_N == pytest.approx(10e3 + p0 / 3)
    # wheel unloading (Q0 - Q)/Q0, Q0 = P0/2 = 97.42 kN: the inner wheel at 80 kN, 0.179
    q0 = p0 / 2
    assert r.delta_Q_over_Q_per_wheel[0, 0] == pytest.approx((q0 - 80e3) / q0, rel=1e-3)
    assert r.delta_Q_over_Q_per_wheel[0, 1] == pytest.approx((q0 - 120e3) / q0, rel=1e-3)
    assert r.max_delta_Q_over_Q == pytest.approx((q0 - 80e3) / q0, rel=1e-3)
    s = r.summary()
    assert set(s) == {"max_Y_over_Q", "max_sum_Y_2m_kN", "sum_Y_limit_kN",
                      "max_delta_Q_over_Q"}
    assert s["max_sum_Y_2m_kN"] == pytest.approx(7.43, rel=1e-3)
    assert s["sum_Y_limit_kN"] == pytest.approx(74.95, abs=0.01)


def test_short_peak_is_averaged_by_the_2m_window():
    # a 0.5 m long 40 kN lateral force peak (35 ms at 51 km/h, below 20 Hz content mostly kept)
    t, x = _history(100.0)
    fy = np.zeros((t.size, 2))
    fy[(x > 50.0) & (x < 50.5), 1] = 40e3
    q = np.full((t.size, 2), 100e3)
    r = ev.safety_summary(t, x, fy, q, 194.84e3)
    # 2 m mean of a 0.5 m x 40 kN block: 10 kN (filtering conserves the area: 2 % tolerance)
    assert r.max_sum_Y_2m_N == pytest.approx(10e3, rel=2e-2)


def test_wear_numbers_known_history():
    x = np.linspace(0.0, 1100.0, 110001)
    n = x.size
    # patch slots: 0 = left wheel tread, 1 = right tread, 2 = right flange slot
    tg = np.zeros((n, 3))
    ang = np.zeros((n, 3))
    tg[:, 0] = 29.60  # inner tread (left wheel on a left curve)
    tg[:, 1] = 70.27
    ang[:, 1] = 0.05
    # flange slot: contact only on the second half of the measured zone, 56.26 N there
    on = x >= 600.0
    tg[on, 2] = 56.26
    ang[:, 2] = 1.2
    side = np.array([0, 1, 1])
    w = ev.wear_numbers(x, tg, ang, side, zone_m=(100.0, 1100.0))
    # study Table 3 normal track: 29.60 / 70.27 / 28.13 / 128.00 N (used here as test numbers;
    # the flange half-zone gives 56.26 / 2 = 28.13). Trapezoid on a 0.01 m grid: the only error
    # is the one cell containing the switch, 0.01 m / 1000 m * 56 N ~ 6e-4 N.
    assert w["inner_tread"] == pytest.approx(29.60, abs=1e-9)
    assert w["outer_tread"] == pytest.approx(70.27, abs=1e-9)
    assert w["outer_flange"] == pytest.approx(28.13, abs=1e-3)
    assert w["inner_flange"] == 0.0
    assert w["total"] == pytest.approx(128.00, abs=1e-3)
    assert w["total"] == pytest.approx(sum(w[z] for z in ev.ZONES), rel=1e-12)
    summ = ev.wear_summary(w)
    assert list(summ["wear_number_N"]) == ["inner_tread", "outer_tread", "outer_flange", "total"]
    # mirrored curve (to the right): the same patches become inner/outer the other way round
    w_r = ev.wear_numbers(x, tg, ang, side, (100.0, 1100.0), outer_side="left")
    assert w_r["inner_flange"] == pytest.approx(28.13, abs=1e-3)
    assert w_r["outer_tread"] == pytest.approx(29.60, abs=1e-9)


def test_zone_average_interpolates_zone_ends():
    x = np.array([0.0, 10.0, 20.0])
    v = np.array([0.0, 10.0, 20.0])
    # mean of the linear function over [5, 15] is 10
    assert ev.zone_average(x, v, (5.0, 15.0)) == pytest.approx(10.0, rel=1e-12)


def test_classify_zones_rule_and_bad_inputs():
    # threshold: the S1002 slope at the tread/flange-root boundary S = -26 mm (the tread
    # polynomial's derivative there, [EN13715] coefficients: -0.241693; rounded to 1e-4 rad)
    from railwear.profiles.standard import s1002_height_mm

    h = 1e-4
    slope = (s1002_height_mm(-26.0 + 2 * h) - s1002_height_mm(-26.0)) / (2 * h)
    assert slope == pytest.approx(-0.241693, abs=1e-5)
    assert ev.DEFAULT_FLANGE_ANGLE_RAD == pytest.approx(np.arctan(-slope), abs=1e-4)
    ang = np.array([[0.0, 0.23, 0.24, -1.2]])
    side = np.array([1, 1, 1, 0])
    np.testing.assert_array_equal(ev.classify_zones(ang, side), [[1, 1, 2, 3]])
    with pytest.raises(InputError, match=r"patch_side: entries must be 0 \(left wheel\) or 1"):
        ev.classify_zones(ang, np.array([0, 1, 2, 1]))
    with pytest.raises(InputError, match=r"outer_side: 'up' is not one of"):
        ev.classify_zones(ang, side, outer_side="up")
    x = np.linspace(0, 10, 5)
    with pytest.raises(InputError, match=r"tgamma_N: T-gamma must be >= 0"):
        ev.wear_numbers(x, -np.ones((5, 1)), np.zeros((5, 1)), np.array([0]), (0.0, 10.0))
    with pytest.raises(InputError, match=r"zone_m: \(5, 20\) m must lie inside the history"):
        ev.wear_numbers(x, np.ones((5, 1)), np.zeros((5, 1)), np.array([0]), (5.0, 20.0))


def test_safety_bad_inputs():
    t, x = _history(10.0)
    with pytest.raises(InputError,
                       match=r"lateral_force_N: expected shape \(n_t, n_wheelsets, 2\)"):
        ev.safety_summary(t, x, np.zeros((t.size, 3)), np.ones((t.size, 2)), 1e5)
    t2 = t.copy()
    t2[5] += 1e-4
    with pytest.raises(InputError, match=r"t_s: samples must be equally spaced"):
        ev.safety_summary(t2, x, np.zeros((t.size, 2)), np.ones((t.size, 2)), 1e5)


def test_zone_rules_side_by_side():
    """The three tread/flange rules (railwear.contact.wear_zones) on the same patches: a
    flange-root contact on the rail's gauge corner is a flange contact by all three; a root
    contact on the rail's R80 shoulder (rail slope below 0.2311 rad) is a flange contact on the
    wheel and a tread contact on the rail; the wheel coordinate reads S, not the angle; every
    rule gives the same total."""
    from railwear.contact.wear_zones import WEAR_ZONE_RULES, WearZoneRule

    incl = 0.025
    # per patch: tread (0.03 rad, S 0), root on the shoulder (0.245 rad: rail slope 0.220),
    # root on the gauge corner (0.30 rad, S -29 mm), a tread patch at S = -27 mm with a small
    # angle (a worn wheel: the coordinate says flange, the angle says tread)
    ang = np.array([[0.03, 0.245, 0.30, 0.10]])
    s_w = np.array([[0.0, -0.0265, -0.029, -0.027]])
    side = np.array([1, 1, 1, 1])
    codes = {name: ev.classify_zones(ang, side, "right", WearZoneRule(name), wheel_s_m=s_w,
                                     rail_inclination_rad=incl)[0].tolist()
             for name in WEAR_ZONE_RULES}
    assert codes == {"contact_angle": [1, 2, 2, 1], "wheel_coordinate": [1, 2, 2, 2],
                     "rail_region": [1, 1, 2, 1]}
    # the boundary moves the split: at 0.40 rad the gauge-corner root is a tread contact
    assert ev.classify_zones(ang, side, "right", WearZoneRule("contact_angle", 0.40))[0].tolist(
        ) == [1, 1, 1, 1]
    x = np.linspace(0.0, 10.0, 11)
    tg = np.ones((11, 4)) * np.array([1.0, 2.0, 4.0, 8.0])
    totals = {ev.wear_numbers(x, tg, np.repeat(ang, 11, 0), side, (0.0, 10.0), "right",
                              WearZoneRule(n), wheel_s_m=np.repeat(s_w, 11, 0),
                              rail_inclination_rad=incl)["total"] for n in WEAR_ZONE_RULES}
    assert totals == {15.0}
    w = ev.wear_numbers(x, tg, np.repeat(ang, 11, 0), side, (0.0, 10.0), "right",
                        WearZoneRule("rail_region"), rail_inclination_rad=incl)
    assert (w["outer_tread"], w["outer_flange"]) == (11.0, 4.0)
    with pytest.raises(InputError, match="'wheel_coordinate' needs the patches' wheel"):
        ev.classify_zones(ang, side, "right", WearZoneRule("wheel_coordinate"))


@pytest.mark.parametrize("name, boundary, message", [
    ("contact", None, r"wear_zone_rule: 'contact' is not one of 'contact_angle'"),
    ("wheel_coordinate", 26.0, r"wear_zone_boundary: 26 m is outside the allowed range "
                               r"\[-0.07, 0\] m"),
    ("rail_region", 2.0, r"wear_zone_boundary: 2 rad is outside the allowed range"),
])
def test_zone_rule_inputs_are_checked(name, boundary, message):
    from railwear.contact.wear_zones import WearZoneRule
    from railwear.scenario import Scenario

    with pytest.raises(InputError, match=message):
        WearZoneRule(name, boundary)
    with pytest.raises(InputError, match=message):
        Scenario(wear_zone_rule=name, wear_zone_boundary=boundary)


def test_each_wheelset_is_evaluated_where_it_is():
    """EN 14363 evaluates a wheelset's forces at its own track position: with offsets the 2 m
    windows of a rear wheelset are placed by x - offset. A force pulse that the first wheelset
    meets at 40 m and a wheelset 16 m behind it at the same track position (so at x_first =
    56 m) is in the zone [30, 50] m for both only with the offsets; without them the rear
    wheelset's pulse falls outside (at 56 m) and another, at x_first = 45 m (the rear one
    at 29 m, before the zone), inside."""
    x = np.arange(0.0, 100.0, 0.05)
    t = x / 14.0
    y = np.zeros((x.size, 2, 2))
    q = np.full((x.size, 2, 2), 50e3)
    y[(x > 39.0) & (x < 41.0), 0, 0] = 10e3   # first wheelset at 40 m
    y[(x > 55.0) & (x < 57.0), 1, 0] = 10e3   # second one at 40 m of track (x_first 56)
    y[(x > 44.0) & (x < 46.0), 1, 0] = 20e3   # second one at 29 m of track (x_first 45)
    with_off = ev.safety_summary(t, x, y, q, 195e3, zone_m=(30.0, 50.0), offsets_m=[0.0, 16.0])
    plain = ev.safety_summary(t, x, y, q, 195e3, zone_m=(30.0, 50.0))
    assert with_off.max_sum_Y_2m_per_wheelset_N[1] == pytest.approx(
        with_off.max_sum_Y_2m_per_wheelset_N[0], rel=0.02)
    assert with_off.max_sum_Y_2m_per_wheelset_N[1] < 12e3
    assert plain.max_sum_Y_2m_per_wheelset_N[1] > 15e3  # the pulse before the zone
    with pytest.raises(InputError, match="offsets_m"):
        ev.safety_summary(t, x, y, q, 195e3, offsets_m=[0.0, -1.0])
