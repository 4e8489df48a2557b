"""Polach's method (railwear.contact.polach): limits, invariants, reference, 2005 extension."""

from __future__ import annotations

import math

import numpy as np
import pytest

from railwear.contact.kalker import linear_forces
from railwear.contact.polach import (
    polach2005_forces,
    polach_checked,
    polach_forces,
    polach_forces_many,
    polach_reference,
)
from railwear.errors import InputError

G, NU, MU, FN = 8.0e10, 0.28, 0.3, 8.0e4
SHAPES = [(6e-3, 4e-3), (3e-3, 9e-3), (9e-3, 2e-3)]


def test_zero_creepage_zero_force():
    assert polach_forces(6e-3, 4e-3, FN, G, NU, MU, 0.0, 0.0, 0.0) == (0.0, 0.0, 0.0)


@pytest.mark.parametrize("a, b", SHAPES)
def test_small_creepage_reproduces_linear_theory(a, b):
    """F -> (2Q mu/pi)(2 eps) = G a b C_jj s: linear theory to O(eps^2) (rel 1e-6 at eps ~ 1e-4);
    the spin term -> -G c^3 C23 phi exactly in the limit."""
    for cr, comp in (((1e-7, 0, 0), 0), ((0, 1e-7, 0), 1), ((0, 0, 1e-5), 1)):
        got = polach_forces(a, b, FN, G, NU, MU, *cr)
        lin = linear_forces(a, b, G, NU, *cr)
        assert got[comp] == pytest.approx(lin[comp], rel=1e-6)


@pytest.mark.parametrize("a, b", SHAPES)
def test_large_creepage_saturates(a, b):
    """F -> Q mu: eps/(1+eps^2) + arctan(eps) = pi/2 - 2/(3 eps^3) + ...; within 0.5 %."""
    for cr in ((0.5, 0.0, 0.0), (0.0, -0.5, 0.0), (0.3, 0.4, 0.0)):
        fx, fy, _ = polach_forces(a, b, FN, G, NU, MU, *cr)
        assert math.hypot(fx, fy) == pytest.approx(MU * FN, rel=5e-3)
        assert math.hypot(fx, fy) <= MU * FN


def test_odd_and_spin_sign():
    rng = np.random.default_rng(1)
    for _ in range(20):
        cr = rng.uniform(-4e-3, 4e-3, 3) * np.array([1, 1, 500])
        f1 = np.array(polach_forces(6e-3, 4e-3, FN, G, NU, MU, *cr))
        f2 = np.array(polach_forces(6e-3, 4e-3, FN, G, NU, MU, *(-cr)))
        np.testing.assert_allclose(f2, -f1, rtol=1e-12, atol=1e-9)
    for phi in (0.01, 1.0, 10.0):
        assert polach_forces(6e-3, 4e-3, FN, G, NU, MU, 0.0, 0.0, phi)[1] < 0.0


def test_spin_correction_rule():
    """eta_C = eta + phi a only when it increases |eta| (Polach 1999 wording): with eta and
    phi a of opposite signs and |phi a| < 2|eta| the longitudinal force is as without spin."""
    a = 6e-3
    f_spin = polach_forces(a, 4e-3, FN, G, NU, MU, 1e-3, 1e-3, -0.1)
    f_none = polach_forces(a, 4e-3, FN, G, NU, MU, 1e-3, 1e-3, 0.0)
    assert f_spin[0] == f_none[0]
    f_same = polach_forces(a, 4e-3, FN, G, NU, MU, 1e-3, 1e-3, +0.1)
    assert abs(f_same[0]) < abs(f_none[0])  # larger s_C shares F with the lateral direction


def test_compiled_matches_reference():
    """Compiled and the term-by-term reference (which uses the equivalent stiffness form
    eps = (2/3) C pi a^2 b s_C/(Q mu), C = 3 G C_jj/(8a)) agree to 1e-12."""
    rng = np.random.default_rng(6)
    for _ in range(50):
        a, b = rng.uniform(2e-3, 9e-3, 2)
        cr = rng.uniform(-1e-2, 1e-2, 3) * np.array([1, 1, 300])
        np.testing.assert_allclose(polach_forces(a, b, FN, G, NU, MU, *cr),
                                   polach_reference(a, b, FN, G, NU, MU, *cr), rtol=1e-12,
                                   atol=1e-9)


def test_many_matches_scalar():
    rng = np.random.default_rng(9)
    n = 30
    a, b = rng.uniform(2e-3, 9e-3, (2, n))
    xi, eta, phi = rng.uniform(-1e-2, 1e-2, (3, n))
    one = np.ones(n)
    fx, fy, _ = polach_forces_many(a, b, FN * one, G * one, NU * one, MU * one, xi, eta, phi)
    for k in range(n):
        assert (fx[k], fy[k]) == polach_forces(a[k], b[k], FN, G, NU, MU, xi[k], eta[k],
                                               phi[k])[:2]


def test_polach_2005_extension():
    """k_A = k_S = 1, A = 1 gives the 1999 method; falling friction (A < 1, B > 0) lowers the
    force at high slip velocity towards A mu0 Q; k_S < 1 lowers the saturated force."""
    args = (6e-3, 4e-3, FN, G, NU, MU)
    cr = (3e-3, -1e-3, 0.5)
    assert polach2005_forces(*args, *cr, 30.0, 1.0, 1.0, 1.0, 0.6) == polach_forces(*args, *cr)
    fx_low = polach2005_forces(*args, 0.5, 0.0, 0.0, 30.0, 1.0, 1.0, 0.4, 0.6)[0]
    assert abs(fx_low) == pytest.approx(MU * FN * (0.6 * math.exp(-0.6 * 15.0) + 0.4),
                                        rel=5e-3)
    f_ks = abs(polach2005_forces(*args, 0.02, 0.0, 0.0, 0.0, 1.0, 0.4, 1.0, 0.0)[0])
    assert f_ks < 0.999 * abs(polach_forces(*args, 0.02, 0.0, 0.0)[0])


def test_checked_entry_messages():
    with pytest.raises(InputError, match=r"k_s: 0.9 is outside the allowed range \(0, 0.5\]"):
        polach_checked(6e-3, 4e-3, FN, G, NU, MU, 0, 0, 0, k_a=0.5, k_s=0.9)
    with pytest.raises(InputError, match=r"a_m: -0.001 m is outside"):
        polach_checked(-1e-3, 4e-3, FN, G, NU, MU, 0, 0, 0)
    with pytest.raises(InputError, match=r"mu: 0 is outside the allowed range"):
        polach_checked(6e-3, 4e-3, FN, G, NU, 0.0, 0, 0, 0)


def test_polach_with_given_kalker_coefficients_is_the_same_law():
    """polach_forces_kalker (coefficients tabulated per contact candidate, used by the vehicle
    simulation) equals polach_forces when given the coefficients of the same a/b and nu."""
    import numpy as np

    from railwear.contact.kalker import kalker_coefficients
    from railwear.contact.polach import polach_forces, polach_forces_kalker

    rng = np.random.default_rng(11)
    for _ in range(200):
        a, b = rng.uniform(2e-3, 9e-3, 2)
        fn = rng.uniform(1e4, 1.2e5)
        xi, eta = rng.normal(0, 3e-3, 2)
        phi = rng.normal(0, 1.0)
        c11, c22, c23, _ = kalker_coefficients(a / b, 0.28)
        ref = polach_forces(a, b, fn, 8.2e10, 0.28, 0.35, xi, eta, phi)
        got = polach_forces_kalker(a, b, fn, 8.2e10, 0.35, xi, eta, phi, 1.0, 1.0, c11, c22, c23)
        assert got == ref
