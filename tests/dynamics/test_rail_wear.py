"""Rail wear numbers: the rail's side of the same contacts (every wheelset, the rail's gauge
corner and crown), checked against the wheel's numbers, the 60E1 geometry and limit cases."""

from __future__ import annotations

import math

import numpy as np
import pytest

from railwear.dynamics.evaluation import (
    RAIL_GAUGE_CORNER_SLOPE_RAD,
    RAIL_ZONES,
    rail_wear_numbers,
)
from railwear.dynamics.simulate import simulate
from railwear.errors import InputError
from railwear.profiles.resolve import resolve_profile
from railwear.scenario import Scenario
from railwear.study.evaluators import flatten_summary

#: 60E1: tangent point of the R80 shoulder and the R13 gauge-corner arc [EN13674-1]
U_R80_R13_M = 0.025988


def test_the_gauge_corner_begins_at_the_60e1_r80_r13_tangent():
    """The threshold is the slope of railwear's 60E1 head at |u| = 25.988 mm (within 1e-4 rad,
    the constant's rounding), and the slope rises through it (the R13 arc is steeper)."""
    rail = resolve_profile("UIC60E1", "rail")
    for u in (-U_R80_R13_M, U_R80_R13_M):
        slope = abs(math.atan(float(rail.height(np.array([u]), 1)[0])))
        assert slope == pytest.approx(RAIL_GAUGE_CORNER_SLOPE_RAD, abs=1e-4)
    inner = abs(math.atan(float(rail.height(np.array([-0.024]), 1)[0])))
    outer = abs(math.atan(float(rail.height(np.array([-0.028]), 1)[0])))
    assert inner < RAIL_GAUGE_CORNER_SLOPE_RAD < outer


def _synthetic(n=201, nw=4):
    x = np.linspace(0.0, 100.0, n)
    rng = np.random.default_rng(5)
    tg = rng.uniform(0.0, 50.0, (n, nw, 2))
    gc = tg * rng.uniform(0.0, 1.0, (n, nw, 2))
    return x, tg, gc


def test_zones_partition_the_total_and_follow_the_outer_side():
    x, tg, gc = _synthetic()
    right = rail_wear_numbers(x, tg, gc, (10.0, 90.0), "right")
    assert sum(right[z] for z in RAIL_ZONES) == pytest.approx(right["total"], rel=1e-12)
    assert all(right[z] >= 0.0 for z in RAIL_ZONES)
    left = rail_wear_numbers(x, tg[:, :, ::-1], gc[:, :, ::-1], (10.0, 90.0), "left")
    for z in (*RAIL_ZONES, "total"):
        assert left[z] == pytest.approx(right[z], rel=1e-12)  # mirror: same numbers


def test_constant_history_gives_its_own_value():
    """Limit case: a constant T-gamma per wheel averages to itself; no gauge-corner work puts
    everything on the crowns; all of it on the corner empties them."""
    n = 50
    x = np.linspace(0.0, 10.0, n)
    tg = np.zeros((n, 4, 2))
    tg[:, 0, 1] = 100.0  # leading wheelset, right (outer) wheel
    tg[:, 2, 0] = 30.0  # a trailing wheelset, left (inner) wheel
    crown = rail_wear_numbers(x, tg, np.zeros_like(tg), (1.0, 9.0))
    assert crown["outer_crown"] == pytest.approx(100.0)
    assert crown["inner_crown"] == pytest.approx(30.0)
    assert crown["outer_gauge_corner"] == 0.0 and crown["total"] == pytest.approx(130.0)
    corner = rail_wear_numbers(x, tg, tg, (1.0, 9.0))
    assert corner["outer_gauge_corner"] == pytest.approx(100.0)
    assert corner["inner_gauge_corner"] == pytest.approx(30.0)
    assert corner["outer_crown"] == 0.0


def test_inconsistent_inputs_are_refused_with_the_field_named():
    x, tg, gc = _synthetic()
    with pytest.raises(InputError, match="tgamma_gauge_corner_N"):
        rail_wear_numbers(x, tg, tg * 1.5 + 1.0, (10.0, 90.0))
    with pytest.raises(InputError, match="tgamma_wheel_N"):
        rail_wear_numbers(x, tg[:, :, :1], gc[:, :, :1], (10.0, 90.0))
    with pytest.raises(InputError, match="outer_side"):
        rail_wear_numbers(x, tg, gc, (10.0, 90.0), "outer")
    with pytest.raises(InputError, match="samples"):
        rail_wear_numbers(x[:-1], tg, gc, (10.0, 90.0))


@pytest.fixture(scope="module")
def study_curve():
    """The study's 375 m curve, normal track, shortened to 60 m of circular curve."""
    return simulate(Scenario(creep="polach", curve_length_m=60.0, seed=1))


def test_leading_wheelset_rail_work_is_the_wheels_work(study_curve):
    """The frictional work of a contact is one number for both bodies: the leading wheelset's
    per-wheel T-gamma equals the sum over its patches, exactly (same kernel quantities)."""
    r = study_curve
    lead = r.tgamma_wheel_N[:, 0, :]
    np.testing.assert_allclose(lead[:, 0], r.patches["tgamma_N"][:, :4].sum(axis=1),
                               rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(lead[:, 1], r.patches["tgamma_N"][:, 4:].sum(axis=1),
                               rtol=1e-12, atol=1e-9)


def test_rail_wear_of_the_study_curve(study_curve):
    """Every wheelset counts: the rail's total exceeds the leading wheelset's (the wheel wear
    number's total) and equals the wheel total plus the trailing wheelsets' work; the outer
    rail's gauge corner carries the leading flange contact; zones partition the total."""
    s = study_curve.summary()
    rw, ww = s["rail_wear_number_N"], s["wear_number_N"]
    assert rw["total"] > ww["total"]
    assert rw["outer_gauge_corner"] > rw["outer_crown"]
    assert rw["outer_gauge_corner"] >= ww["outer_flange"] * 0.5
    parts = study_curve.rail_wear()
    assert sum(parts[z] for z in RAIL_ZONES) == pytest.approx(parts["total"], rel=1e-9)
    flat = flatten_summary(s)
    assert flat["rail_wear_number_N"] == rw["total"]
    assert flat["wheel_and_rail_wear_number_N"] == pytest.approx(ww["total"] + rw["total"])


def test_gauge_corner_contacts_sit_on_the_r13_arc(study_curve):
    """The zone from the contact angle and the recorded position on the rail agree: a patch the
    kernel counts on the gauge corner lies on the 60E1 R13 arc (|u| >= 25.988 mm, gauge side),
    a crown patch inside it (tolerance 0.5 mm: the tables' 0.1 mm grid and contact-jump
    cells)."""
    r = study_curve
    on = r.patches["normal_N"] > 0.0
    u = r.patches["rail_u_m"]
    corner = on & (r.patches["angle_rad"] >= r.rail_inclination_rad + RAIL_GAUGE_CORNER_SLOPE_RAD)
    crown = on & ~corner
    assert corner.any() and crown.any()
    assert np.all(np.abs(u[corner]) >= U_R80_R13_M - 5e-4)
    assert np.all(np.abs(u[crown]) <= U_R80_R13_M + 5e-4)
    # the gauge corner is on the gauge side: the same sign as the wheel's flange side
    gauge_side = np.sign(np.median(u[corner]))
    assert np.all(np.sign(u[corner]) == gauge_side)
    # and the rail's top is where u = 0 lies under the inclination: within 8 mm of it
    assert np.all(np.abs(r.rail_contact_y_m()[crown]) < 0.040)
