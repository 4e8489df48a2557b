"""Rigid multi-point contact geometry of S1002 on 60E1: placement, symmetry, contact jumps,
two-point contact, compiled kernel vs reference, input validation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from railwear.contact.geometry import (
    F_ANGLE,
    F_GAP,
    F_RADIUS,
    F_S,
    F_X,
    F_Y,
    WheelsetOnTrack,
    contact_candidates_reference,
    parse_rail_inclination,
)
from railwear.errors import InputError
from railwear.profiles.standard import s1002_wheel, uic60e1_rail


@pytest.fixture(scope="module")
def geo() -> WheelsetOnTrack:
    return WheelsetOnTrack(s1002_wheel(), uic60e1_rail(), gauge_m=1.435,
                           rail_inclination_rad=parse_rail_inclination("1:40"))


def test_parse_rail_inclination():
    assert parse_rail_inclination("1:40") == pytest.approx(math.atan(1 / 40))
    assert parse_rail_inclination(" 1 : 20 ") == pytest.approx(math.atan(1 / 20))
    assert parse_rail_inclination("vertical") == 0.0
    assert parse_rail_inclination(30) == pytest.approx(math.atan(1 / 30))
    with pytest.raises(InputError, match="not of the form '1:N'"):
        parse_rail_inclination("1/40")
    with pytest.raises(InputError, match=r"rail_inclination N .* outside the allowed range"):
        parse_rail_inclination("1:2")


def test_rail_tops_at_760_53_mm(geo):
    # computed from the 60E1 fits [EN13674-1], [CONTACT]: 60E1 at 1:40 and 1435 mm: canted tops
    # at +-(717.5 + 43.03) = +-760.53 mm
    assert geo.sides[0].rail.y_top * 1e3 == pytest.approx(760.53, abs=0.01)
    # the highest point of the canted head lies 7.49 mm field side of the rail axis (300/40)
    g90 = WheelsetOnTrack(s1002_wheel(), uic60e1_rail(), gauge_m=1.435, rail_inclination_rad=0.0)
    axis_y = g90.sides[0].rail.y_top  # vertical rail: top on the axis
    assert axis_y * 1e3 == pytest.approx(717.5 + 35.981, abs=0.01)


def test_centred_wheelset_symmetric(geo):
    rc = geo.rigid_contact(0.0)
    assert rc.roll_rad == pytest.approx(0.0, abs=1e-9)
    assert rc.delta_r_m == pytest.approx(0.0, abs=1e-9)  # equal radii: delta r(0) = 0
    assert rc.left[0, F_S] == pytest.approx(rc.right[0, F_S], abs=1e-9)


@pytest.mark.parametrize("y_mm", [0.7, 2.3, 4.9, 6.3, 7.4])
def test_mirror_symmetry(geo, y_mm):
    """y -> -y mirrors left and right: same contacts swapped, delta r and roll change sign."""
    a = geo.rigid_contact(y_mm * 1e-3)
    b = geo.rigid_contact(-y_mm * 1e-3)
    assert b.roll_rad == pytest.approx(-a.roll_rad, abs=1e-8)
    assert b.delta_r_m == pytest.approx(-a.delta_r_m, abs=1e-8)
    np.testing.assert_allclose(b.right[:, [F_S, F_Y, F_RADIUS]], a.left[:, [F_S, F_Y, F_RADIUS]],
                               atol=1e-8)
    np.testing.assert_allclose(b.left[:, [F_S, F_Y]], a.right[:, [F_S, F_Y]], atol=1e-8)


def _jumps(geo, y_grid_mm):
    """Lateral displacements where the main left contact jumps by more than 2 mm on the wheel."""
    s = np.array([geo.rigid_contact(y * 1e-3).left[:, F_S].min() for y in y_grid_mm])
    d = np.abs(np.diff(s)) * 1e3
    return [(y_grid_mm[i], y_grid_mm[i + 1], d[i]) for i in np.flatnonzero(d > 2.0)]


def test_contact_jumps_of_new_s1002_on_60e1_1_40(geo):
    """Issue 2: tread jump near y = 0.2 mm, flange root between 4.5 and 5.0 mm, flange between
    6.0 and 6.5 mm (grid 0.01 mm)."""
    grid = np.round(np.arange(0.0, 7.0, 0.01), 2)
    jumps = _jumps(geo, grid)
    assert len(jumps) == 3, jumps
    (a1, b1, _), (a2, b2, _), (a3, b3, _) = jumps
    assert 0.1 <= a1 and b1 <= 0.35
    assert 4.5 <= a2 and b2 <= 5.0
    assert 6.0 <= a3 and b3 <= 6.5


def test_flange_contact_angle_near_flank_angle(geo):
    """Just after the flange jump the contact sits on the 70 deg flank (S1002 section E,
    atan(2.747477) = 70.0 deg): within 1.5 deg."""
    grid = np.round(np.arange(6.0, 6.6, 0.01), 2)
    angles = []
    for y in grid:
        c = geo.rigid_contact(y * 1e-3).left
        main = c[np.argmin(c[:, F_GAP])]
        angles.append(abs(main[F_ANGLE]))
    peak = math.degrees(max(angles))
    assert peak == pytest.approx(math.degrees(math.atan(2.747477419)), abs=1.5)


def test_two_point_contact_is_found(geo):
    """Close to the flange-root jump both the tread and the flange-root point touch: the search
    must return both (a single-minimum search would hide one)."""
    grid = np.round(np.arange(4.5, 5.0, 0.005), 3)
    two = [y for y in grid if geo.rigid_contact(y * 1e-3, gap_tol_m=2e-5).left.shape[0] >= 2]
    assert two, "no two-point contact found around the flange-root jump"
    rc = geo.rigid_contact(two[0] * 1e-3, gap_tol_m=2e-5)
    s = np.sort(rc.left[:, F_S]) * 1e3
    assert s[0] < -25.0 < s[-1]  # one on the flange root, one on the tread
    assert np.all(np.abs(rc.left[:, F_GAP]) <= 2e-5)


def test_rolling_radius_difference_odd_and_rising(geo):
    ys = np.linspace(0.0, 4.0, 21)
    dr = np.array([geo.rigid_contact(y * 1e-3).delta_r_m for y in ys])
    assert np.all(np.diff(dr) >= -1e-9)
    # small-amplitude conicity of new S1002/60E1 1:40 at 1435 mm: delta r / (2y) at 3 mm lies in
    # the published range of ~0.15-0.20 for this pair (EN 15302 practice)
    assert 0.12 < dr[15] / (2 * 3e-3) < 0.22


def test_compiled_kernel_matches_reference(geo):
    """The numba search and its NumPy reference agree (same definitions; tolerance: the
    reference interpolates the rail slope linearly, 1e-6 rad / 1e-8 m)."""
    sd = geo.sides[0]
    for y, phi in ((0.0, 0.0), (0.003, 2e-4), (0.0049, 3.3e-4), (0.0066, 4.8e-3), (-0.004, -3e-4)):
        got = geo.candidates(0, y, 0.0, phi)
        ref = contact_candidates_reference(sd.wheel, sd.rail, sd.r0, sd.y_tape, y, sd.r0, phi)
        assert got.shape[0] == len(ref)
        for g, r in zip(got, ref, strict=True):
            assert g[F_GAP] == pytest.approx(r["gap_m"], abs=1e-8)
            assert g[F_S] == pytest.approx(r["wheel_s_m"], abs=1e-8)
            assert g[F_Y] == pytest.approx(r["y_m"], abs=1e-8)
            assert g[F_ANGLE] == pytest.approx(r["angle_rad"], abs=1e-5)


def test_yaw_moves_flange_contact_ahead(geo):
    """With the wheelset yawed nose-left (psi > 0) and the left flange in contact, the flange
    contact point leads the axle (x > 0): the angle-of-attack geometry of a leading wheelset.
    Zero yaw leaves x = 0."""
    rc0 = geo.rigid_contact(0.0066, 0.0)
    assert np.all(rc0.left[:, F_X] == 0.0)
    rc = geo.rigid_contact(0.0066, 0.005)
    flange = rc.left[np.argmax(np.abs(rc.left[:, F_ANGLE]))]
    assert flange[F_X] > 1e-3
    # tread contacts stay near the axle: |x| ~ r tan(delta) psi, delta the small tread angle
    tread = rc.right[0]
    assert abs(tread[F_X]) < 1e-3


def test_differing_radii_break_symmetry():
    g = WheelsetOnTrack(s1002_wheel(), uic60e1_rail(), wheel_radius_left_m=0.460,
                        wheel_radius_right_m=0.459)
    assert g.rigid_contact(0.0).delta_r_m == pytest.approx(0.001, abs=2e-4)


@pytest.mark.parametrize("kwargs, message", [
    ({"gauge_m": 1435.0}, r"gauge_m: 1435 m is outside the allowed range \[1, 1.7\] m"),
    ({"gauge_m": 1.40}, "too narrow for this wheelset"),
    ({"gauge_m": 1.50}, "too wide for this wheelset"),
    ({"wheel_radius_left_m": 460.0}, "wheel_radius_left_m: 460 m is outside"),
    ({"flange_back_distance_m": 0.5}, "flange_back_distance_m"),
    ({"rail_inclination_rad": 0.5}, "rail_inclination_rad"),
])
def test_unreasonable_layout_rejected(kwargs, message):
    with pytest.raises(InputError, match=message):
        WheelsetOnTrack(s1002_wheel(), uic60e1_rail(), **kwargs)


def test_other_gauges_and_inclinations_work():
    for gauge in (1.430, 1.440, 1.450, 1.460):
        for incl in ("1:20", "1:30", "1:40", "vertical"):
            g = WheelsetOnTrack(s1002_wheel(), uic60e1_rail(), gauge_m=gauge,
                                rail_inclination_rad=parse_rail_inclination(incl))
            rc = g.rigid_contact(0.002)
            assert rc.left.shape[0] >= 1 and rc.right.shape[0] >= 1
            assert rc.delta_r_m > 0


def test_two_point_band_of_s1002_on_60e1():
    """The outer wheel's rigid two-point band (tread + flange root within 0.05 mm of touching):
    S1002 on 60E1 1:40 at G 1.440 from 7.05 to 7.55 mm of lateral displacement (the probe of
    issue 20 found 7.0-7.6 mm); the gauge widened by 10 mm moves it 5 mm outward; mirror
    symmetric; a larger gap tolerance widens it."""
    from railwear.dynamics.simulate import contact_tables
    from railwear.scenario import Scenario

    geo = contact_tables(Scenario(gauge_m=1.440))[0]
    right = geo.two_point_band_m(1)
    np.testing.assert_allclose(right, (-7.05e-3, -7.55e-3), atol=6e-5)
    left = geo.two_point_band_m(0)
    np.testing.assert_allclose(left, (-right[0], -right[1]), atol=1e-12)
    wide = geo.two_point_band_m(1, gap_tol_m=1e-4)
    assert wide[0] > right[0] and wide[1] < right[1]
    geo2 = contact_tables(Scenario(gauge_m=1.450))[0]
    r2 = geo2.two_point_band_m(1)
    np.testing.assert_allclose(np.subtract(r2, right), (-5e-3, -5e-3), atol=1e-4)
