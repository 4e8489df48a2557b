"""Co-moving flexible track: kernel vs matrices, static deflection, symmetry, frequencies."""

from __future__ import annotations

import numpy as np
import pytest

from railwear.track.flexible import (
    N_TRACK_DOF,
    ComovingTrack,
    comoving_track_forces,
    comoving_track_forces_reference,
)
from railwear.vehicle.parameters import load_track


@pytest.fixture(scope="module")
def track() -> ComovingTrack:
    # one rail seat per wheel: the hand formulas of the tests below
    return ComovingTrack.from_parameters(load_spreading=False)


def test_load_spreading_gives_the_winkler_point_stiffness():
    """With load spreading (the default) every support element of the co-moving track is
    scaled by n = k_beam / k_seat per direction, so that one seat's series stiffness becomes
    the Winkler point stiffness 2 k'/beta of the rail (railwear.vehicle.parameters); exact to
    rounding. For Table 1: n = 3.77 laterally, 2.37 vertically (Winkler, see the docstring)."""
    p = load_track()
    one = ComovingTrack.from_parameters(p, load_spreading=False)
    spread = ComovingTrack.from_parameters(p)
    for direction, ks in (("lateral", (0, 2, 4, 6)), ("vertical", (1, 3, 5, 7))):
        n = p.rail_static_stiffness_N_per_m(direction) / p.support_stiffness_per_seat_N_per_m(
            direction)
        assert n > 1.5
        np.testing.assert_allclose(spread.params[list(ks)], n * one.params[list(ks)], rtol=1e-12)
        kf, kb = spread.params[ks[0]], spread.params[ks[2]]
        assert 1.0 / (1.0 / kf + 1.0 / kb) == pytest.approx(
            p.rail_static_stiffness_N_per_m(direction), rel=1e-12)
    assert spread.params[8] == one.params[8]


def test_kernel_matches_matrix_reference(track):
    rng = np.random.default_rng(7)
    out = np.empty(N_TRACK_DOF)
    for _ in range(50):
        q = rng.normal(0, 1e-3, 7)
        qd = rng.normal(0, 1e-2, 7)
        comoving_track_forces(q, qd, track.params, out)
        ref = comoving_track_forces_reference(q, qd, track)
        # same sums in a different order: 1e-12 of the largest term
        np.testing.assert_allclose(out, ref, rtol=1e-10, atol=1e-12 * np.max(np.abs(ref)))


def test_static_deflection_under_symmetric_wheel_loads(track):
    # Q = 100 kN down on each rail: each rail sinks Q (1/k_fz + 1/k_bz) (springs in series,
    # one fastener and one ballast element per seat), the sleeper Q / k_bz, no roll.
    p = load_track()
    q_load = 100e3
    f = np.zeros(7)
    f[1] = f[3] = -q_load
    d = track.static_deflection(f)
    expect = -q_load * (1 / p.fastener_vertical_stiffness_N_per_m
                        + 1 / p.ballast_vertical_stiffness_N_per_m)
    assert d[1] == pytest.approx(expect, rel=1e-12) and d[3] == pytest.approx(expect, rel=1e-12)
    assert d[5] == pytest.approx(-q_load / p.ballast_vertical_stiffness_N_per_m, rel=1e-12)
    assert abs(d[6]) < 1e-15 and np.all(np.abs(d[[0, 2, 4]]) < 1e-15)
    # the per-seat series stiffness of the parameter set gives the same number
    assert -q_load / d[1] == pytest.approx(p.support_stiffness_per_seat_N_per_m("vertical"))


def test_lateral_and_roll_response(track):
    p = load_track()
    # 20 kN lateral on the right rail only (flange force toward +y on the outer rail's reaction)
    f = np.zeros(7)
    f[2] = 20e3
    d = track.static_deflection(f)
    kfy, kby = p.fastener_lateral_stiffness_N_per_m, p.ballast_lateral_stiffness_N_per_m
    assert d[2] == pytest.approx(20e3 / kfy + 20e3 / (2 * kby), rel=1e-12)
    assert d[4] == pytest.approx(20e3 / (2 * kby), rel=1e-12)
    # more load on the right rail sinks the right seat more: the sleeper rolls with its left
    # side up, positive roll (docs/nomenclature.md), phi = (dz_L - dz_R) / (2b) at the seats
    f = np.zeros(7)
    f[1], f[3] = -80e3, -120e3
    kbz = p.ballast_vertical_stiffness_N_per_m
    assert track.static_deflection(f)[6] == pytest.approx((-80e3 + 120e3) / kbz / 1.5,
                                                          rel=1e-12)


def test_mirror_symmetry(track):
    # mirroring y -> -y swaps the rails, flips lateral and roll coordinates
    rng = np.random.default_rng(3)
    q, qd = rng.normal(0, 1e-3, 7), rng.normal(0, 1e-2, 7)
    mirror = np.array([[0, 0, -1, 0, 0, 0, 0], [0, 0, 0, 1, 0, 0, 0], [-1, 0, 0, 0, 0, 0, 0],
                       [0, 1, 0, 0, 0, 0, 0], [0, 0, 0, 0, -1, 0, 0], [0, 0, 0, 0, 0, 1, 0],
                       [0, 0, 0, 0, 0, 0, -1]], dtype=float)
    f = comoving_track_forces_reference(q, qd, track)
    fm = comoving_track_forces_reference(mirror @ q, mirror @ qd, track)
    np.testing.assert_allclose(fm, mirror @ f, rtol=1e-12, atol=1e-9)


def test_damping_dissipates_and_frequencies_are_plausible(track):
    _, _, c = track.matrices()
    assert np.all(np.linalg.eigvalsh(0.5 * (c + c.T)) >= -1e-9)  # qd.C.qd >= 0
    f = track.natural_frequencies_hz()
    assert f.size == 7 and np.all(f > 0)
    # lateral rail on the 1.7 MN/m fastener (~100 kg): ~20 Hz; vertical rail on 280 MN/m
    # (~64 kg): a few hundred Hz. Order-of-magnitude bands (the values are estimates).
    assert 5.0 < f[0] < 40.0 and 150.0 < f[-1] < 600.0
