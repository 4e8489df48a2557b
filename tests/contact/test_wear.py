"""T-gamma, USFD/BRR wear functions and the wear distribution (railwear.contact.wear).

Sources: T-gamma [GENSYS-doc], [Study] eq. 10; USFD regimes [Braghin2006] as coded in
[USFD-code], the depth conversion and its example computed from them; BRR [PearceSherratt1991]
(unverified); the mass bookkeeping of the module docstring (docs/references.md).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from railwear.contact.fastsim import fastsim_solution
from railwear.contact.wear import (
    brr_wear_rate,
    creep_forces,
    creep_forces_many,
    depth_per_passage_m,
    tgamma,
    usfd_rate_scalar,
    usfd_wear_rate,
    wear_distribution,
    wear_distribution_reference,
)
from railwear.errors import InputError

G, NU, MU, FN = 8.0e10, 0.28, 0.3, 8.0e4
KW = dict(g_pa=G, nu=NU, wheel_radius_m=0.46)


# ------------------------------------------------------------------ T-gamma


def test_tgamma_nonnegative_for_all_methods():
    """T-gamma >= 0 for every method over random patches (incl. spin, where Fy and eta may
    have the same sign), and equals -(Fx xi + Fy eta) without spin (forces oppose slip)."""
    rng = np.random.default_rng(0)
    n = 200
    a, b = rng.uniform(2e-3, 9e-3, (2, n))
    xi, eta = rng.uniform(-8e-3, 8e-3, (2, n))
    phi = rng.uniform(-3, 3, n)
    for meth in ("linear", "fastsim", "fastsim-elliptic", "fastrip", "polach"):
        fx, fy, mz = creep_forces_many(meth, a, b, FN, G, NU, MU, xi, eta, phi)
        assert np.all(tgamma(fx, fy, xi, eta) >= 0.0)
        assert np.all(tgamma(fx, fy, xi, eta, mz, phi, include_spin=True) >= 0.0)
        fx0, fy0, _ = creep_forces_many(meth, a, b, FN, G, NU, MU, xi, eta, 0.0)
        np.testing.assert_allclose(tgamma(fx0, fy0, xi, eta), -(fx0 * xi + fy0 * eta),
                                   rtol=1e-12)


def test_tgamma_value():
    assert tgamma(-1000.0, 2000.0, 1e-3, 2e-3) == pytest.approx(1.0 + 4.0, rel=1e-15)
    assert tgamma(-1000.0, 0.0, 1e-3, 0.0, mz=-5.0, phi=0.2, include_spin=True) == \
        pytest.approx(2.0, rel=1e-15)


# ------------------------------------------------------------------ wear functions


def test_usfd_regimes():
    """Braghin et al. (2006) regimes [Braghin2006]: mild 5.3 I, severe 55, catastrophic
    61.9 I - 4778.7 (exact arithmetic, rel 1e-12)."""
    assert usfd_wear_rate(5.0) == pytest.approx(26.5, rel=1e-12)
    assert usfd_wear_rate(10.0) == pytest.approx(53.0, rel=1e-12)
    assert usfd_wear_rate(40.0) == 55.0
    assert usfd_wear_rate(100.0) == pytest.approx(61.9 * 100 - 4778.7, rel=1e-12)
    assert usfd_wear_rate(0.0) == 0.0 and usfd_wear_rate(-3.0) == 0.0


def test_usfd_discontinuity_choice_is_pinned():
    """Chosen handling (module docstring): K = 55 at 10.4 and on (10.4, 77.2]; above 77.2 the
    plateau is kept until the catastrophic line exceeds it at 4833.7/61.9 = 78.089 N/mm^2,
    so K is continuous and non-decreasing above 10.4 (no drop to ~0 at 77.2)."""
    assert usfd_wear_rate(10.4) == 55.0
    assert usfd_wear_rate(77.2) == 55.0
    assert usfd_wear_rate(77.3) == 55.0
    assert usfd_wear_rate(78.0) == 55.0
    cross = 4833.7 / 61.9
    assert usfd_wear_rate(cross + 1e-6) == pytest.approx(55.0, abs=1e-3)
    assert usfd_wear_rate(78.5) == pytest.approx(61.9 * 78.5 - 4778.7, rel=1e-12)
    i = np.linspace(10.4, 300.0, 20001)
    k = usfd_wear_rate(i)
    assert np.all(np.diff(k) >= 0.0)
    assert np.max(np.abs(np.diff(k))) < 61.9 * (i[1] - i[0]) * 1.0001  # continuous


def test_usfd_scalar_matches_array():
    i = np.concatenate([np.linspace(-1, 400, 4001), [10.4, 77.2, 78.089]])
    np.testing.assert_array_equal([usfd_rate_scalar(v) for v in i], usfd_wear_rate(i))


def test_brr_regimes():
    """BRR ([PearceSherratt1991], unverified numbers): 0.25 T below 100 N, 25 up to 200 N,
    1.19 T - 154."""
    assert brr_wear_rate(40.0) == pytest.approx(10.0, rel=1e-12)
    assert brr_wear_rate(150.0) == 25.0
    assert brr_wear_rate(300.0) == pytest.approx(1.19 * 300 - 154, rel=1e-12)
    assert brr_wear_rate(-1.0) == 0.0


def test_depth_per_passage_example_of_facts():
    """Computed from [Braghin2006]: K = 55 ug/(m mm^2), patch length 10 mm, rho = 7.8 mg/mm^3
    -> 7.1e-5 mm.
    Exact value 55e-3 * 0.01 / 7800 m = 7.051e-8 m; the example rounds to 2 digits (1 %)."""
    assert depth_per_passage_m(55.0, 0.010) == pytest.approx(7.1e-8, rel=1e-2)
    assert depth_per_passage_m(55.0, 0.010) == pytest.approx(55e-3 * 0.01 / 7800, rel=1e-15)


# ------------------------------------------------------------------ wear distribution


def _history(n, seed=1):
    rng = np.random.default_rng(seed)
    return (rng.uniform(-0.02, 0.02, n), rng.uniform(0.0, 1.0, n), rng.uniform(3e-3, 8e-3, n),
            rng.uniform(2e-3, 8e-3, n), rng.uniform(2e4, 8e4, n), rng.uniform(-5e-3, 5e-3, n),
            rng.uniform(-5e-3, 5e-3, n), rng.uniform(-2, 2, n), 0.3, rng.uniform(0.1, 2.0, n))


@pytest.mark.parametrize("method", ["fastrip", "fastsim", "fastsim-elliptic"])
@pytest.mark.parametrize("wear_function", ["usfd", "brr"])
def test_mass_conservation(method, wear_function):
    """rho 2 pi r0 sum(depth dS) equals the summed patch masses (rel 1e-12: pure bookkeeping)
    when the grid covers every strip; with a narrow grid, grid + outside = total."""
    edges = np.linspace(-0.06, 0.06, 241)
    w = wear_distribution(edges, *_history(40), method=method, wear_function=wear_function,
                          **KW)
    assert w.total_mass_kg > 0.0
    assert w.grid_mass_kg() == pytest.approx(w.total_mass_kg, rel=1e-12)
    assert abs(w.mass_outside_kg) < 1e-12 * w.total_mass_kg
    narrow = wear_distribution(np.linspace(-0.01, 0.01, 41), *_history(40), method=method,
                               wear_function=wear_function, **KW)
    assert narrow.mass_outside_kg > 0.0
    assert narrow.grid_mass_kg() + narrow.mass_outside_kg == pytest.approx(
        narrow.total_mass_kg, rel=1e-12)


def test_patch_mass_equals_local_usfd_sum():
    """Mass of one sliding FASTSIM patch in the mild regime: 5.3 ug/(m mm^2) per N/mm^2, so
    mass [ug] = 5.3 * sum(work dA) [N] * ds [m] (rel 1e-12), and sum(work dA) = T-gamma
    (no spin: energy balance of the local work, rel 1e-10)."""
    a, b, xi, ds = 6e-3, 4e-3, 0.02, 3.0
    sol = fastsim_solution(a, b, FN, G, NU, MU, xi, 0.0, 0.0, elliptic_bound=True)
    assert np.max(sol.work) * 1e-6 < 10.4  # every element in the mild regime
    w = wear_distribution([-0.05, 0.05], 0.0, 0.0, a, b, FN, xi, 0.0, 0.0, MU, ds,
                          method="fastsim-elliptic", **KW)
    d_n = float(np.sum(sol.work * sol.area))
    assert w.total_mass_kg == pytest.approx(5.3e-9 * d_n * ds, rel=1e-12)
    assert d_n == pytest.approx(tgamma(sol.fx, sol.fy, xi, 0.0), rel=1e-10)


def test_compiled_matches_reference():
    """Compiled accumulation vs the readable reference (maps from *_solution, NumPy rates,
    500-point sub-sampling of each strip for binning): masses rel 1e-10, depth within 1 % of
    the peak (sub-sampling error at bin edges)."""
    edges = np.linspace(-0.05, 0.05, 101)
    hist = _history(15, seed=4)
    for method in ("fastrip", "fastsim"):
        w = wear_distribution(edges, *hist, method=method, **KW)
        d, m = wear_distribution_reference(edges, *hist, method=method, **KW)
        np.testing.assert_allclose(w.patch_mass_kg, m, rtol=1e-10)
        assert np.max(np.abs(w.depth_m - d)) < 1e-2 * np.max(w.depth_m)


def test_left_right_mirror_and_contact_angle():
    """The right wheel's S runs opposite to the contact-plane y: its depth profile is the
    mirror image of the left wheel's about S_c. A contact angle delta squeezes the worn band
    to width 2 b cos(delta) without changing the mass (radial depth rises by 1/cos(delta))."""
    edges = np.linspace(-0.02, 0.02, 401)
    patch = (0.0, 0.0, 6e-3, 5e-3, FN, 3e-3, 2e-3, 1.5, MU, 1.0)
    left = wear_distribution(edges, *patch, side="left", **KW)
    right = wear_distribution(edges, *patch, side="right", **KW)
    np.testing.assert_allclose(right.depth_m, left.depth_m[::-1], rtol=1e-9,
                               atol=1e-12 * left.depth_m.max())
    assert np.max(np.abs(left.depth_m - right.depth_m)) > 1e-3 * left.depth_m.max()  # asym.
    delta = math.radians(60.0)
    steep = wear_distribution(edges, *patch[:1], delta, *patch[2:], **KW)
    assert steep.total_mass_kg == pytest.approx(left.total_mass_kg, rel=1e-12)
    band = lambda w: np.ptp(w.s_centres_m[w.depth_m > 0])  # noqa: E731
    assert band(left) == pytest.approx(2 * 5e-3, abs=2 * 1e-4)
    assert band(steep) == pytest.approx(2 * 5e-3 * math.cos(delta), abs=2 * 1e-4)


def test_depth_scales_with_distance_and_sign_convention():
    """Depth is linear in the travelled distance (USFD rate per metre) and in mm x 1e3."""
    edges = np.linspace(-0.03, 0.03, 61)
    h1 = list(_history(5, seed=9))
    w1 = wear_distribution(edges, *h1, **KW)
    h1[-1] = 2 * h1[-1]
    w2 = wear_distribution(edges, *h1, **KW)
    np.testing.assert_allclose(w2.depth_m, 2 * w1.depth_m, rtol=1e-12)
    np.testing.assert_allclose(w1.depth_mm, 1e3 * w1.depth_m, rtol=1e-15)
    assert "railwear_version" in w1.provenance


def test_wear_distribution_bad_input():
    hist = _history(3)
    with pytest.raises(InputError, match="s_edges_m: expected at least 2 finite, strictly"):
        wear_distribution([0.0, 0.0], *hist, **KW)
    with pytest.raises(InputError, match=r"side: 'up' is not one of 'left', 'right'"):
        wear_distribution([-0.1, 0.1], *hist, side="up", **KW)
    bad = list(hist)
    bad[-1] = np.array([1.0, -1.0, 1.0])
    with pytest.raises(InputError, match=r"distance_m\[1\]: -1 is outside the allowed range"):
        wear_distribution([-0.1, 0.1], *bad, **KW)
    bad = list(hist)
    bad[2] = np.array([5e-3, -5e-3, 5e-3])
    with pytest.raises(InputError, match=r"patch 1: a_m: -0.005 m is outside"):
        wear_distribution([-0.1, 0.1], *bad, **KW)
    with pytest.raises(InputError, match=r"wheel_radius_m: 460 m is outside"):
        wear_distribution([-0.1, 0.1], *hist, g_pa=G, nu=NU, wheel_radius_m=460.0)


def test_creep_forces_dispatch_and_errors():
    for meth in ("linear", "fastsim", "fastsim-elliptic", "fastrip", "polach"):
        fx, fy, mz = creep_forces(meth, 6e-3, 4e-3, FN, G, NU, MU, 1e-3, 0.0, 0.0)
        assert fx < 0.0
    with pytest.raises(InputError, match=r"method: 'kalker' is not one of"):
        creep_forces("kalker", 6e-3, 4e-3, FN, G, NU, MU, 0, 0, 0)
    with pytest.raises(InputError, match=r"patch 2: xi: expected a finite number, got nan"):
        creep_forces_many("fastsim", 6e-3, 4e-3, FN, G, NU, MU, [0.0, 0.0, np.nan], 0.0, 0.0)
    with pytest.raises(InputError, match=r"nx: 0 is outside the allowed range \[1, 1000\]"):
        creep_forces_many("fastrip", 6e-3, 4e-3, FN, G, NU, MU, 0.0, 0.0, 0.0, nx=0)


def test_rail_distribution_conserves_the_wheels_mass():
    """The rail's side of the same patches: the same masses (one frictional work, one wear
    function), spread along the rail the history covers instead of around the wheel, so
    rho L sum(depth du) + outside = sum of patch masses = the wheel distribution's mass (rel.
    1e-12: the same compiled accumulation), and the depth scales as 2 pi r0 / L."""
    from railwear.contact.wear import rail_wear_distribution, wear_distribution

    rng = np.random.default_rng(3)
    n = 40
    s = rng.uniform(-0.035, 0.01, n)
    cols = dict(contact_angle_rad=rng.uniform(0.0, 0.5, n), a_m=rng.uniform(3e-3, 6e-3, n),
                b_m=rng.uniform(3e-3, 6e-3, n), fn_n=rng.uniform(3e4, 9e4, n),
                xi=rng.uniform(-4e-3, 4e-3, n), eta=rng.uniform(-6e-3, 6e-3, n),
                phi_per_m=rng.uniform(-1.0, 1.0, n), mu=np.full(n, 0.35),
                distance_m=np.full(n, 0.05))
    edges = np.linspace(-0.06, 0.03, 91)
    wheel = wear_distribution(edges, s, *cols.values(), g_pa=8.1e10, nu=0.28,
                              wheel_radius_m=0.46)
    rail = rail_wear_distribution(edges, s, *cols.values(), g_pa=8.1e10, nu=0.28)
    assert rail.total_mass_kg == pytest.approx(wheel.total_mass_kg, rel=1e-12)
    assert rail.total_mass_kg > 0.0
    assert rail.grid_mass_kg() + rail.mass_outside_kg == pytest.approx(rail.total_mass_kg,
                                                                       rel=1e-9)
    length = 0.05 * n
    np.testing.assert_allclose(rail.depth_m * length, wheel.depth_m * 2 * np.pi * 0.46,
                               rtol=1e-12, atol=1e-30)
    assert np.all(rail.depth_m >= 0.0)
    with pytest.raises(InputError, match=r"rail_u_m\[0\]"):
        rail_wear_distribution(edges, np.full(n, 0.5), *cols.values(), g_pa=8.1e10, nu=0.28)
    with pytest.raises(InputError, match="distance_m"):
        rail_wear_distribution(edges, s, *list(cols.values())[:-1], np.zeros(n), g_pa=8.1e10,
                               nu=0.28)
