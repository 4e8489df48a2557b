"""Elastic contact tables: the compiled lookup against the direct contact search, coverage of
the lateral range for wide gauges, and the table coordinates (taping point)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from railwear.contact.geometry import (
    F_ANGLE,
    F_GAP,
    F_S,
    WheelsetOnTrack,
    parse_rail_inclination,
)
from railwear.contact.tables import (
    NT_OUT,
    T_KH,
    T_WEIGHT,
    build_wheelset_tables,
    table_lookup,
    taping_point,
)
from railwear.profiles.standard import s1002_wheel, uic60e1_rail


@pytest.fixture(scope="module")
def setup():
    geo = WheelsetOnTrack(s1002_wheel(), uic60e1_rail(), gauge_m=1.435,
                          rail_inclination_rad=parse_rail_inclination("1:40"))
    return geo, build_wheelset_tables(geo)


def test_table_covers_15_mm_at_0_05_mm(setup):
    geo, (left, right) = setup
    assert right is left  # identical sides share one table
    lo, hi = left.y_range
    assert lo <= -0.015 and hi >= 0.015
    assert left.dy == pytest.approx(5e-5)
    assert np.all(left.count >= 1)  # every node has at least one candidate


def test_lookup_matches_direct_search(setup):
    """At random wheelset states (y in +-12 mm, roll in +-8 mrad, height in +-0.2 mm) the
    looked-up lowest gap matches a direct fine search (wheel sampled every 0.02 mm): 99 % of the
    states within 0.5 um, all within 25 um (the few worst lie at contact jumps inside a table
    cell); typical penetrations are 20-150 um. The position on the wheel agrees within 0.1 mm
    for 99 % of the states (the tread contact of S1002 on 60E1 is near-conformal, so its
    position is sensitive)."""
    geo, (table, _) = setup
    fine = WheelsetOnTrack(s1002_wheel(), uic60e1_rail(), gauge_m=1.435,
                           rail_inclination_rad=parse_rail_inclination("1:40"), wheel_step_m=2e-5)
    sd = geo.sides[0]
    rng = np.random.default_rng(7)
    gap_err, s_err = [], []
    for _ in range(600):
        y = rng.uniform(-0.012, 0.012)
        phi = rng.uniform(-0.008, 0.008)
        dz = rng.uniform(-2e-4, 2e-4)
        direct = fine.candidates(0, y, dz, phi)
        y_rel, z_rel = taping_point(y, dz + sd.r0, phi, sd.y_tape, sd.r0)
        tab = table.lookup(y_rel, phi)
        i, j = np.argmin(direct[:, F_GAP]), np.argmin(tab[:, F_GAP])
        if abs(direct[i, F_S] - tab[j, F_S]) < 2e-3:  # the same contact (not across a jump)
            gap_err.append(abs(direct[i, F_GAP] - (tab[j, F_GAP] + z_rel)))
            s_err.append(abs(direct[i, F_S] - tab[j, F_S]))
    assert len(gap_err) > 580
    assert np.percentile(gap_err, 99) < 5e-7
    assert max(gap_err) < 2.5e-5
    assert np.percentile(s_err, 99) < 1e-4


def test_mirror_for_right_wheel(setup):
    """The right wheel reads the same table with y -> -y, roll -> -roll (side-local frame)."""
    geo, (table, _) = setup
    sd = geo.sides[1]
    y, phi = 0.004, 0.0003
    direct = geo.candidates(1, y, 0.0, phi)
    y_rel, z_rel = taping_point(-y, sd.r0, -phi, sd.y_tape, sd.r0)
    tab = table.lookup(y_rel, -phi)
    assert (tab[:, F_GAP] + z_rel).min() == pytest.approx(direct[:, F_GAP].min(), abs=5e-7)


def test_wide_gauge_table_reaches_flange_contact():
    geo = WheelsetOnTrack(s1002_wheel(), uic60e1_rail(), gauge_m=1.460,
                          rail_inclination_rad=parse_rail_inclination("1:20"))
    left, _ = build_wheelset_tables(geo)
    play = geo.flangeway_play_m()
    assert left.y_range[1] >= 0.5 * play + 0.005
    # just past half the play the flange (steep contact angle) is among the candidates
    far = left.lookup(0.5 * play + 5e-4, 0.0)
    assert np.max(np.abs(far[:, F_ANGLE])) > math.radians(55)


def test_lookup_outside_table_reports(setup):
    _, (table, _) = setup
    out = np.empty((table.data.shape[2], NT_OUT))
    n = table_lookup(table.data, table.count, table.y0, table.dy, table.roll0, table.droll,
                     1.0, 0.0, out)
    assert n == -1
    with pytest.raises(ValueError, match="outside the table"):
        table.lookup(0.5, 0.0)


def test_tabulated_hertz_constants(setup):
    """The Hertz constants stored with each candidate reproduce the Hertz solution of its
    curvatures (railwear.contact.hertz reference): Fn = K_H delta^1.5, a = a1 sqrt(delta)."""
    from railwear.contact.geometry import F_KRY, F_KWX, F_KWY
    from railwear.contact.hertz import contact_modulus, hertz_from_approach
    from railwear.contact.tables import T_A1, T_B1, T_BCLAMP, T_KH

    _, (table, _) = setup
    # at a table node (no interpolation between nodes), roll 0
    y_node = table.y0 + round((0.003 - table.y0) / table.dy) * table.dy
    roll_node = table.roll0 + round(-table.roll0 / table.droll) * table.droll
    c = table.lookup(y_node, roll_node)[0]
    assert c[T_BCLAMP] == 0.0
    a_curv, b_curv = 0.5 * c[F_KWX], 0.5 * (c[F_KWY] + c[F_KRY])
    delta = 8e-5
    ref = hertz_from_approach(a_curv, b_curv, delta, contact_modulus(2.1e11, 0.28))
    assert c[T_KH] * delta**1.5 == pytest.approx(ref.fn_n, rel=1e-6)
    assert c[T_A1] * math.sqrt(delta) == pytest.approx(ref.a_m, rel=1e-6)
    assert c[T_B1] * math.sqrt(delta) == pytest.approx(ref.b_m, rel=1e-6)
    from railwear.contact.kalker import kalker_coefficients
    from railwear.contact.tables import T_C11, T_C22, T_C23

    kc = kalker_coefficients(c[T_A1] / c[T_B1], 0.28)
    assert (c[T_C11], c[T_C22], c[T_C23]) == pytest.approx(kc[:3], rel=1e-12)
    # a wheel load of the Sgnss wagon (~55 kN) gives a tread approach of 50-150 um
    d55 = (55e3 / c[T_KH]) ** (2 / 3)
    assert 3e-5 < d55 < 1.5e-4


def _jump_cells(table, j):
    """Lateral cells (i, i + 1) of roll row j whose two nodes hold different contacts."""
    cells = []
    for i in range(table.count.shape[1] - 1):
        n0, n1 = table.count[j, i], table.count[j, i + 1]
        s0 = np.sort(table.data[j, i, :n0, 1])
        s1 = np.sort(table.data[j, i + 1, :n1, 1])
        if n0 != n1 or np.any(np.abs(s0 - s1) > 2e-3):
            cells.append(i)
    return cells


def test_contact_forces_continuous_across_contact_jumps(setup):
    """Where a contact appears or disappears between two table nodes (a contact jump), the
    lookup returns the union of the nodes' contacts with weights (the bilinear weights of the
    nodes holding each), so the Hertz force sum_k w_k K_H,k delta_k^1.5 is continuous across
    the cell. Checked on S1002/60E1 1:40 at roll 0 in every jump cell of +-12 mm: weights in
    (0, 1], and between 41 samples across the cell the force changes by less than 5 % of the
    wheel load (a smooth change over 0.05 mm; the nearest-node lookup of railwear 0.1 jumped
    at the midline, by up to 46 kN of ~100 kN at the tread jump near 2.7 mm, which this test
    fails)."""
    _, (table, _) = setup
    j = int(round(-table.roll0 / table.droll))
    assert abs(table.roll0 + j * table.droll) < 1e-12
    cells = [i for i in _jump_cells(table, j)
             if abs(table.y0 + i * table.dy) < 0.012]
    assert len(cells) >= 2  # S1002/60E1 has tread jumps inside +-12 mm
    out = np.empty((table.data.shape[2], NT_OUT))
    for i in cells:
        y_a = table.y0 + i * table.dy
        # reference height: the lowest gap at the cell's left node penetrates 80 um
        z = -(np.min(table.data[j, i, :table.count[j, i], F_GAP]) + 8e-5)
        forces = []
        for y in np.linspace(y_a, y_a + table.dy, 41):
            n = table_lookup(table.data, table.count, table.y0, table.dy, table.roll0,
                             table.droll, float(y), 0.0, out)
            assert n >= 1
            w = out[:n, T_WEIGHT]
            assert np.all((w > 0.0) & (w <= 1.0 + 1e-12))
            d = np.maximum(-(out[:n, F_GAP] + z), 0.0)
            forces.append(float(np.sum(w * out[:n, T_KH] * d**1.5)))
        f = np.array(forces)
        assert np.max(np.abs(np.diff(f))) < 0.05 * max(f.max(), 50e3), (i, y_a, f)
