"""FASTSIM (railwear.contact.fastsim): limits, invariants, reference agreement, maps.

Limits from Kalker's linear theory ([Kalker1990], Table E.3) and Coulomb saturation; the model and
its discretisation are described in the module docstring.
"""

from __future__ import annotations

import numpy as np
import pytest

from railwear.contact.fastsim import (
    N_MAPS,
    _fastsim_maps,
    fastsim_forces,
    fastsim_forces_many,
    fastsim_reference,
    fastsim_solution,
)
from railwear.contact.kalker import linear_forces
from railwear.errors import InputError

from .test_fastrip import _spread  # the vehicle simulation's range of patches

G, NU, MU, FN = 8.0e10, 0.28, 0.3, 8.0e4
SHAPES = [(6e-3, 4e-3), (3e-3, 9e-3), (9e-3, 2e-3), (5e-3, 5e-3)]


@pytest.mark.parametrize("elliptic", [False, True])
def test_zero_creepage_zero_force(elliptic):
    assert fastsim_forces(6e-3, 4e-3, FN, G, NU, MU, 0.0, 0.0, 0.0, 20, 20, elliptic) == (
        0.0, 0.0, 0.0)


@pytest.mark.parametrize("a, b", SHAPES)
@pytest.mark.parametrize("elliptic", [False, True])
def test_small_creepage_reproduces_linear_theory(a, b, elliptic):
    """Fx(xi), Fy(eta), Fy(phi) within 1 % of -G c^2 C11 xi, -G c^2 C22 eta, -G c^3 C23 phi on
    the 20 x 20 grid (the full-adhesion tractions are exact at the element centres; the
    remaining error is the y strip sum, ~ 0.2 %). Creepages 1e-7 keep the patch in adhesion."""
    for cr, comp in (((1e-7, 0, 0), 0), ((0, 1e-7, 0), 1), ((0, 0, 1e-5), 1)):
        got = fastsim_forces(a, b, FN, G, NU, MU, *cr, 20, 20, elliptic)
        lin = linear_forces(a, b, G, NU, *cr)
        assert got[comp] == pytest.approx(lin[comp], rel=1e-2)
        assert got[1 - comp] == pytest.approx(0.0, abs=1e-9 * abs(lin[comp]))


def test_linear_limit_converges_with_grid():
    """The strip-sum error shrinks ~ 1/n^2: at 100 x 100 within 0.02 % of linear theory."""
    a, b = 6e-3, 4e-3
    got = fastsim_forces(a, b, FN, G, NU, MU, 1e-7, 0.0, 0.0, 100, 100, False)[0]
    assert got == pytest.approx(linear_forces(a, b, G, NU, 1e-7, 0, 0)[0], rel=2e-4)


@pytest.mark.parametrize("a, b", SHAPES)
@pytest.mark.parametrize("elliptic", [False, True])
def test_large_creepage_saturates_at_mu_fn(a, b, elliptic):
    """|F| = mu Fn within 0.5 % for large creepage (the discrete pressure sums to Fn)."""
    for cr in ((0.5, 0.0, 0.0), (0.0, -0.5, 0.0), (0.3, 0.4, 0.0), (0.05, -0.05, 1.0)):
        fx, fy, _ = fastsim_forces(a, b, FN, G, NU, MU, *cr, 20, 20, elliptic)
        assert np.hypot(fx, fy) == pytest.approx(MU * FN, rel=5e-3)
        assert np.hypot(fx, fy) <= MU * FN * (1 + 1e-12)  # never above the Coulomb limit


def test_direction_opposes_slip_in_full_sliding():
    fx, fy, _ = fastsim_forces(6e-3, 4e-3, FN, G, NU, MU, 0.3, 0.4, 0.0, 20, 20, True)
    assert fx == pytest.approx(-0.6 * MU * FN, rel=1e-3)
    assert fy == pytest.approx(-0.8 * MU * FN, rel=1e-3)


@pytest.mark.parametrize("elliptic", [False, True])
def test_forces_are_odd_in_the_creepages(elliptic):
    """F(-xi, -eta, -phi) = -F(xi, eta, phi) (symmetry of the model), to round-off."""
    rng = np.random.default_rng(5)
    for _ in range(10):
        cr = rng.uniform(-4e-3, 4e-3, 3) * np.array([1, 1, 500])
        f1 = np.array(fastsim_forces(6e-3, 4e-3, FN, G, NU, MU, *cr, 20, 20, elliptic))
        f2 = np.array(fastsim_forces(6e-3, 4e-3, FN, G, NU, MU, *(-cr), 20, 20, elliptic))
        np.testing.assert_allclose(f2, -f1, rtol=1e-12, atol=1e-9)


def test_spin_gives_lateral_force_with_linear_theory_sign():
    """Fy has the sign of -G c^3 C23 phi (negative for phi > 0) at small and large spin."""
    for phi in (0.01, 0.5, 3.0, 20.0):
        fy = fastsim_forces(6e-3, 4e-3, FN, G, NU, MU, 0.0, 0.0, phi, 20, 20, False)[1]
        assert fy < 0.0
        assert np.sign(fy) == np.sign(linear_forces(6e-3, 4e-3, G, NU, 0, 0, phi)[1])


def test_compiled_matches_numpy_reference():
    """Strip-vectorised kernel, strip-by-strip maps kernel and NumPy reference agree to 1e-10
    (same discretisation, different loop order/arithmetic)."""
    rng = np.random.default_rng(11)
    maps = np.zeros((N_MAPS, 15, 12))
    for _ in range(25):
        a, b = rng.uniform(2e-3, 9e-3, 2)
        fn = rng.uniform(1e4, 1e5)
        cr = rng.uniform(-5e-3, 5e-3, 3) * np.array([1, 1, 400])
        for ell in (False, True):
            f = fastsim_forces(a, b, fn, G, NU, MU, *cr, 12, 15, ell)
            r = fastsim_reference(a, b, fn, G, NU, MU, *cr, 12, 15, ell)
            m = _fastsim_maps(a, b, fn, G, NU, MU, *cr, 12, 15, ell, True, maps)
            np.testing.assert_allclose(f, r, rtol=1e-10, atol=1e-9)
            np.testing.assert_allclose(f, m, rtol=1e-10, atol=1e-9)


@pytest.mark.parametrize("elliptic", [False, True])
@pytest.mark.parametrize(("nx", "ny"), [(10, 10), (7, 13), (20, 20), (12, 40)])
def test_forces_kernel_matches_maps_kernel_on_spread(nx, ny, elliptic):
    """The forces-only kernel (closed-form leading cells, blocked march, magnitude march
    without spin) gives the forces of the strip-by-strip maps kernel (same cells) to rounding:
    |dF| < 1e-12 mu Fn, |dMz| < 1e-12 mu Fn sqrt(ab), over 2000 patches from full adhesion to
    full sliding (ny = 40: the row-march fallback)."""
    a, b, fn, xi, eta, phi = _spread(2000, 23)
    one = np.ones(a.size)
    fx, fy, mz = fastsim_forces_many(a, b, fn, G * one, NU * one, MU * one, xi, eta, phi,
                                     nx, ny, elliptic)
    maps = np.zeros((N_MAPS, ny, nx))
    ref = np.array([_fastsim_maps(*p[:3], G, NU, MU, *p[3:], nx, ny, elliptic, False, maps)
                    for p in zip(a, b, fn, xi, eta, phi, strict=True)])
    scale = MU * fn
    assert np.max(np.abs(fx - ref[:, 0]) / scale) < 1e-12
    assert np.max(np.abs(fy - ref[:, 1]) / scale) < 1e-12
    assert np.max(np.abs(mz - ref[:, 2]) / (scale * np.sqrt(a * b))) < 1e-12


def test_vectorised_entry_matches_scalar_calls():
    rng = np.random.default_rng(2)
    n = 50
    a, b = rng.uniform(2e-3, 9e-3, (2, n))
    xi, eta = rng.uniform(-5e-3, 5e-3, (2, n))
    phi = rng.uniform(-2, 2, n)
    one = np.ones(n)
    fx, fy, mz = fastsim_forces_many(a, b, FN * one, G * one, NU * one, MU * one, xi, eta, phi,
                                     20, 20, True)
    for k in range(0, n, 7):
        assert (fx[k], fy[k], mz[k]) == fastsim_forces(a[k], b[k], FN, G, NU, MU, xi[k], eta[k],
                                                       phi[k], 20, 20, True)


def test_solution_maps():
    """Map tractions integrate to the forces; slip starts at the trailing edge; work >= 0."""
    sol = fastsim_solution(6e-3, 4e-3, FN, G, NU, MU, 1e-3, 5e-4, 0.3, nx=20, ny=16)
    assert sol.px.shape == (16, 20)
    assert np.sum(sol.px * sol.area) == pytest.approx(sol.fx, rel=1e-12)
    assert np.sum(sol.py * sol.area) == pytest.approx(sol.fy, rel=1e-12)
    assert 0.05 < sol.adhesion_fraction < 0.95
    mid = sol.slip[8]
    assert not mid[0] and mid[-1]  # leading edge (first element) adheres, trailing slips
    assert np.all(sol.work >= 0.0) and np.any(sol.work > 0.0)
    # zero work in adhesion, except the trailing-edge exit step credited to the last element
    assert np.all(sol.work[:, :-1][~sol.slip[:, :-1]] == 0.0)
    assert np.all(np.hypot(sol.px, sol.py) <= MU * sol.pn * (1 + 1e-12))
    assert np.sum(sol.pn * sol.area) == pytest.approx(FN, rel=1e-12)


@pytest.mark.parametrize("elliptic", [False, True])
def test_local_work_sums_to_creep_force_dissipation(elliptic):
    """Energy balance of steady rolling: the local frictional work of the patch sums to
    -(Fx xi + Fy eta + Mz phi) (= T-gamma without spin), from adhesion to full sliding
    (rel 1e-10: exact discrete identity of the per-strip normalisation, which moves the raw
    step-model work by less than 3 % for FASTSIM)."""
    for cr in ((1e-4, 0, 0), (2e-3, 1e-3, 0.0), (1e-3, 5e-4, 0.3), (0, 0, 2.0),
               (0.06, 0.08, 0.0), (-3e-3, 2e-3, -1.5)):
        sol = fastsim_solution(6e-3, 4e-3, FN, G, NU, MU, *cr, elliptic_bound=elliptic)
        diss = -(sol.fx * cr[0] + sol.fy * cr[1] + sol.mz * cr[2])
        assert np.sum(sol.work * sol.area) == pytest.approx(diss, rel=1e-10)


@pytest.mark.parametrize("elliptic", [False, True])
def test_grid_convergence_20_to_40(elliptic):
    """Total force change from 20 x 20 to 40 x 40 stays below 1 % for tread-like patches in
    partial slip (the figures of docs/creep-and-wear.md come from benchmarks/bench_creep.py)."""
    for cr in ((1e-3, 5e-4, 0.3), (4e-3, -3e-3, 0.0), (0.0, 0.0, 2.0)):
        f20 = np.hypot(*fastsim_forces(6e-3, 4e-3, FN, G, NU, MU, *cr, 20, 20, elliptic)[:2])
        f40 = np.hypot(*fastsim_forces(6e-3, 4e-3, FN, G, NU, MU, *cr, 40, 40, elliptic)[:2])
        assert abs(f40 - f20) / f40 < 1e-2


def test_bad_input_messages():
    with pytest.raises(InputError, match=r"a_m: -0.006 m is outside the allowed range"):
        fastsim_solution(-6e-3, 4e-3, FN, G, NU, MU, 0, 0, 0)
    with pytest.raises(InputError, match=r"mu: 0 is outside the allowed range \(0, inf\]"):
        fastsim_solution(6e-3, 4e-3, FN, G, NU, 0.0, 0, 0, 0)
    with pytest.raises(InputError, match=r"nx: 0 is outside the allowed range \[1, 1000\]"):
        fastsim_solution(6e-3, 4e-3, FN, G, NU, MU, 0, 0, 0, nx=0)
    with pytest.raises(InputError, match=r"eta: expected a finite number, got nan"):
        fastsim_solution(6e-3, 4e-3, FN, G, NU, MU, 0, float("nan"), 0)


# CONTACT (Vollebregt & Kalker), public repository eve70a/CONTACT, examples/fastsim.inp and its
# reference output examples/fastsim.ref_out (revision 2356, 2023-05-10): a = 8 mm, b = 4 mm,
# Fn = 82 kN, G = 82 000 N/mm^2, nu = 0.28, mu = 0.3, xi = 0, eta = -6.25e-4,
# phi = 6.25e-4 rad/mm, FASTSIM M = 3 ("3 flexibilities", blended), on a 40-element (cases 2,
# 3) and a 200-element (cases 4, 5) grid across the patch. Printed: FLX1..3 = 0.4914e-4,
# 0.5122e-4, 0.4095e-4 mm^3/N; parabolic bound Fy = -1.500e4 / -1.559e4 N, Mz = -3.904e4 /
# -3.801e4 N mm; elliptic bound Fy = -1.478e4 / -1.463e4 N, Mz = -4.828e4 / -4.529e4 N mm.
CNT_CASE = dict(a=8e-3, b=4e-3, fn=82e3, g=8.2e10, nu=0.28, mu=0.3, xi=0.0, eta=-6.25e-4,
                phi=0.625)
CNT_FLX = (0.4914e-4 * 1e-9, 0.5122e-4 * 1e-9, 0.4095e-4 * 1e-9)  # mm^3/N -> m/Pa
CNT_FASTSIM = {  # bound: ((Fy_40, Fy_200) [N], (Mz_40, Mz_200) [N m])
    False: ((-1.500e4, -1.559e4), (-39.04, -38.01)),
    True: ((-1.478e4, -1.463e4), (-48.28, -45.29)),
}


def test_flexibilities_match_contact():
    """Blended flexibilities equal CONTACT's printed FLX1..3 (4 significant digits: 1e-3)."""
    from railwear.contact.kalker import blended_flexibilities

    c = CNT_CASE
    got = blended_flexibilities(c["a"], c["b"], c["fn"], c["g"], c["nu"], c["mu"], c["xi"],
                                c["eta"], c["phi"])[:3]
    np.testing.assert_allclose(got, CNT_FLX, rtol=1e-3)


@pytest.mark.parametrize("elliptic", [False, True])
def test_against_contact_fastsim_reference(elliptic):
    """railwear's FASTSIM (200 x 200) against CONTACT's FASTSIM extrapolated to a fine grid.

    CONTACT marches with a first-order step (dq = dx, slip at the element centre), railwear with
    the midpoint rule, so their grid errors differ; CONTACT's two published grids (n = 40 and
    200 elements across 2a) are Richardson-extrapolated for a first-order scheme,
    F_inf = F_200 + (F_200 - F_40)/4. Tolerances: Fy 0.5 %, Mz 1 % (the extrapolation of
    4-digit output is good to ~0.1 %; railwear's 200 x 200 is within 0.1 % of its own 400 x 400).
    """
    c = CNT_CASE
    (fy40, fy200), (mz40, mz200) = CNT_FASTSIM[elliptic]
    fy_inf = fy200 + (fy200 - fy40) / 4.0
    mz_inf = mz200 + (mz200 - mz40) / 4.0
    fx, fy, mz = fastsim_forces(c["a"], c["b"], c["fn"], c["g"], c["nu"], c["mu"], c["xi"],
                                c["eta"], c["phi"], 200, 200, elliptic)
    assert fx == pytest.approx(0.0, abs=1e-6 * abs(fy))
    assert fy == pytest.approx(fy_inf, rel=5e-3)
    assert mz == pytest.approx(mz_inf, rel=1e-2)
