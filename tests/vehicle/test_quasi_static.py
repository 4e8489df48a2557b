"""Quasi-static curving balance: limit cases and the roll-balance load transfer."""

from __future__ import annotations

import math

import pytest

from railwear.errors import InputError
from railwear.scenario import Scenario
from railwear.vehicle.parameters import load_vehicle
from railwear.vehicle.quasi_static import quasi_static_loads

VEH = load_vehicle()


def test_straight_level_track_gives_static_wheel_loads():
    r = quasi_static_loads(VEH, 14.17, math.inf, 0.0)
    assert r.q_outer_N == pytest.approx(VEH.static_wheel_load_N, rel=1e-12)
    assert r.q_inner_N == pytest.approx(VEH.static_wheel_load_N, rel=1e-12)
    assert r.delta_q_N == 0.0 and r.sum_y_per_wheelset_N == 0.0


def test_equilibrium_cant_balances_exactly():
    # at the exact balance cant tan(phi) = v^2/(g R) no load transfer and no lateral force
    v, radius = 51 / 3.6, 375.0
    phi = math.atan(v**2 / (9.80665 * radius))
    r = quasi_static_loads(VEH, v, radius, 1.5 * math.sin(phi))
    assert abs(r.a_q_ms2) < 1e-12 and abs(r.delta_q_N) < 1e-8
    # the total normal load is the weight times sqrt(1 + (a_c/g)^2) (resultant of g and a_c)
    total = 4 * (r.q_outer_N + r.q_inner_N)  # four wheelsets
    assert total == pytest.approx(VEH.total_mass_kg * math.hypot(9.80665, v**2 / radius),
                                  rel=1e-12)


def test_cant_deficiency_loads_the_outer_wheel():
    s = Scenario(superelevation_m=0.0, transition_length_m=60.0)
    r = quasi_static_loads(VEH, s.speed_ms, s.radius_m, 0.0)
    assert r.a_q_ms2 == pytest.approx(s.unbalanced_lateral_acceleration_ms2, rel=1e-12)
    # hand calculation: sum m h = 70000*1.8 + 2*1887*0.6 + (8*152 + 4*1121)*0.46 = 130 886 kg m;
    # dQ per wheelset = 130886 * 0.5351 / 0.75 / 4 = 23.35 kN (0.1 % for the rounding of a_q)
    assert r.delta_q_N == pytest.approx(130886.0 * 0.5351 / 0.75 / 4, rel=1e-3)
    assert r.q_outer_N > r.q_inner_N
    # cant excess (150 mm at 51 km/h) moves load to the inner wheel
    e = quasi_static_loads(VEH, s.speed_ms, s.radius_m, 0.150)
    assert e.q_inner_N > e.q_outer_N and e.sum_y_per_wheelset_N < 0.0


def test_bad_inputs():
    with pytest.raises(InputError, match=r"radius_m: -5 m is outside the allowed range"):
        quasi_static_loads(VEH, 10.0, -5.0, 0.0)
    with pytest.raises(InputError, match=r"superelevation_m: 2 m is outside \[0, 1.5\) m"):
        quasi_static_loads(VEH, 10.0, 300.0, 2.0)


def test_quasi_static_loads_of_manchester_vehicle():
    """The same balance for Manchester Vehicle 1 (no axlebox bodies): the wheel loads sum to
    M a_n / 4 per wheelset and the transfer is sum(m h) a_q / (4 b0)."""
    import math as _m

    from railwear.conventions import G_ACCEL as g
    from railwear.vehicle.parameters import load_vehicle as _lv

    v = _lv("manchester_v1")
    r = quasi_static_loads(v, radius_m=1500.0, speed_ms=80 / 3.6, superelevation_m=0.05)
    phi = _m.asin(0.05 / 1.5)
    ac = (80 / 3.6) ** 2 / 1500.0
    a_q = ac * _m.cos(phi) - g * _m.sin(phi)
    a_n = g * _m.cos(phi) + ac * _m.sin(phi)
    assert r.q_outer_N + r.q_inner_N == pytest.approx(v.total_mass_kg * a_n / 4, rel=1e-12)
    mh = 32000 * 1.8 + 2 * 2615 * 0.6 + 4 * 1813 * 0.46
    assert r.delta_q_N == pytest.approx(mh * a_q / 0.75 / 4, rel=1e-12)
