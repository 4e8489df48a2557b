"""EN 15302 equivalent conicity: Annex E reference cases, exact limits, invariants, bad input.

Reference data: tests/data/en15302 (README.md there): the standard's nine Annex E
rolling-radius-difference functions dr_ce_E*.dat and the reference tan(gamma_e) with the
Annex F tolerance +-min(0.05, 0.5 tan(gamma_e)) in ben_E*.dat.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import quad

from railwear.contact.conicity import equivalent_conicity, kinematic_wavelength
from railwear.errors import InputError

# lateral grids of the dr_ce files (mm, step 0.1), from tests/data/en15302/README.md
GRIDS_MM = {
    "E1": (-6.8, 6.8), "E2": (-6.8, 6.8), "E3": (-6.8, 6.8), "E4": (-7.1, 7.1),
    "E5": (-6.8, 6.8), "E6": (-6.9, 6.8), "E7": (-6.8, 6.7), "E8": (-7.1, 7.0),
    "E9": (-6.8, 6.8),
}


def _load_case(ref: Path, case: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    folder = ref / "en15302"
    values = [float(s) for s in (folder / f"dr_ce_{case}.dat").read_text().split()]
    lo, hi = GRIDS_MM[case]
    n = int(round((hi - lo) / 0.1)) + 1
    assert len(values) == n, f"{case}: {len(values)} values, grid needs {n}"
    y = np.linspace(lo, hi, n) * 1e-3
    ben = np.loadtxt(folder / f"ben_{case}.dat")
    return y, np.array(values) * 1e-3, ben


@pytest.mark.parametrize("case", sorted(GRIDS_MM))
def test_annex_e_cases_within_annex_f_tolerance(reference_dir: Path, case: str) -> None:
    """Our tan(gamma_e) from each reference delta-r lies inside the Annex F band (columns 3, 4
    of ben_*.dat) at every tabulated amplitude whose oscillation fits inside the delta-r grid.

    The dr_ce grids stop at +-6.8..7.1 mm, so amplitudes up to 7.5 mm (and, for the asymmetric
    cases centred near y = -1.7..-2.9 mm, from about 5.2 mm) cannot be evaluated from them: they
    must raise InputError, not return a number. Measured worst margins to the band edge
    (half-width 0.05 where tan > 0.1): about 0.0495 in most cases, i.e. we agree with the
    reference to ~5e-4; E2/E3 0.012 of a 0.0125 half-band; E4 0 at 1 mm, where the reference is
    exactly 0 with a zero-width band and we return exactly 0.
    """
    y, dr, ben = _load_case(reference_dir, case)
    checked = 0
    worst = math.inf
    for amp_mm, _ref, upper, lower, *_ in ben:
        try:
            t = float(equivalent_conicity(y, dr, amp_mm * 1e-3)[0])
        except InputError as exc:
            assert "fits inside the delta_r domain" in str(exc) or "outside the allowed" in str(exc)
            continue
        assert lower - 1e-12 <= t <= upper + 1e-12, (case, amp_mm, t, lower, upper)
        worst = min(worst, upper - t, t - lower)
        checked += 1
    # how far the grids reach (measured: 42-61 of the 66 amplitudes, E7 fewest)
    assert checked >= 40, f"{case}: only {checked} amplitudes evaluated"
    assert worst >= 0.0


def test_linear_delta_r_gives_its_half_slope_exactly() -> None:
    """Coned wheels: Delta r = 2 k y -> tan(gamma_e) = k at every amplitude (Klingel). Exact for
    the piecewise-linear interpolant: tolerance 1e-9 relative (quadrature round-off)."""
    k = 0.2
    y = np.linspace(-0.008, 0.008, 81)
    amps = np.array([0.5e-3, 1e-3, 3e-3, 7.9e-3])
    t = equivalent_conicity(y, 2 * k * y, amps)
    np.testing.assert_allclose(t, k, rtol=1e-9)
    # non-uniform grid and an offset equilibrium (different wheel radii: Delta r(0) = 1 mm)
    rng = np.random.default_rng(3)
    yn = np.sort(np.concatenate(([-0.01, 0.01], rng.uniform(-0.01, 0.01, 60))))
    t2 = equivalent_conicity(yn, 2 * k * yn + 1e-3, np.array([1e-3, 4e-3, 6e-3]))
    np.testing.assert_allclose(t2, k, rtol=1e-9)


def test_cubic_delta_r_against_independent_quadrature() -> None:
    """Delta r = 2 k y + q y^3: P = k y^2 + q y^4 / 4 and C - P = (A^2 - y^2)(k + q (A^2 + y^2)/4),
    so the half-wavelength integral is a Gauss-Chebyshev-type integral that scipy ``quad``
    (weight 'alg') evaluates to 1e-12, independently of our code.

    Ours interpolates Delta r linearly; the potential of the interpolant then errs by
    ~h^2/12 (Delta r'(y) - Delta r'(y1)), i.e. a relative conicity error ~h^2 q / (4 k)
    (3e-5 at h = 18 um, measured 2.9e-5). On a non-uniform random grid of 3000 points
    (mean spacing 6 um, largest gaps ~40 um) we require 1e-4; and the error must fall as h^2
    (halving h on a uniform grid divides it by 3.5-4.5)."""
    k, q = 0.05, 2.0e4  # 1/m^2: Delta r = 2*0.05*6e-3 + 2e4*(6e-3)^3 = 0.6 mm + 4.3 mm
    rng = np.random.default_rng(7)
    y = np.sort(np.concatenate(([-0.009, 0.009], rng.uniform(-0.009, 0.009, 3000))))

    def exact(amp: float) -> float:
        integral, _ = quad(lambda v: 1.0 / math.sqrt(k + q * (amp * amp + v * v) / 4.0),
                           -amp, amp, weight="alg", wvar=(-0.5, -0.5), epsabs=0, epsrel=1e-13)
        return (math.pi / integral) ** 2

    for amp in (1e-3, 4e-3, 8e-3):
        want = exact(amp)
        got = float(equivalent_conicity(y, 2 * k * y + q * y**3, amp)[0])
        assert got == pytest.approx(want, rel=1e-4)
        assert got > k  # stiffening Delta r: conicity grows with amplitude
    errs = []
    for n in (1001, 2001):
        yu = np.linspace(-0.009, 0.009, n)
        errs.append(abs(float(equivalent_conicity(yu, 2 * k * yu + q * yu**3, 1e-3)[0])
                        / exact(1e-3) - 1.0))
    assert 3.5 < errs[0] / errs[1] < 4.5


def test_invariants_shift_scale_mirror() -> None:
    y = np.linspace(-0.007, 0.007, 141)
    dr = 2 * 0.1 * y + 3e4 * y**3 + 2e-4 * np.tanh(y / 1e-3)
    amps = np.array([1e-3, 3e-3, 5e-3])
    t = equivalent_conicity(y, dr, amps)
    # shifting the whole function along y (an offset wheelset centring) changes nothing: the
    # interpolant is shifted exactly, so only round-off (1e-9)
    np.testing.assert_allclose(equivalent_conicity(y + 1.3e-3, dr, amps), t, rtol=1e-9)
    # Delta r scaled by s: wavelength / sqrt(s), conicity * s (exact)
    np.testing.assert_allclose(equivalent_conicity(y, 2.5 * dr, amps), 2.5 * t, rtol=1e-9)
    # left/right swapped: Delta r_m(y) = -Delta r(-y) is the same wheelset seen mirrored
    np.testing.assert_allclose(equivalent_conicity(-y[::-1], -dr[::-1], amps), t, rtol=1e-9)


def test_wavelength_is_klingel_and_e0_r0_cancel_in_conicity() -> None:
    k, r0, e0 = 0.15, 0.46, 0.7505
    y = np.linspace(-0.008, 0.008, 33)
    lam = kinematic_wavelength(y, 2 * k * y, [2e-3, 5e-3], r0_m=r0, e0_m=e0)
    np.testing.assert_allclose(lam, 2 * math.pi * math.sqrt(e0 * r0 / k), rtol=1e-9)
    dr = 2 * k * y + 1e4 * y**3
    a = equivalent_conicity(y, dr, 3e-3, r0_m=0.46, e0_m=0.75)
    b = equivalent_conicity(y, dr, 3e-3, r0_m=0.30, e0_m=0.55)
    assert a[0] == b[0]


def test_flat_band_gives_zero_and_double_well_gives_nan() -> None:
    y = np.linspace(-0.008, 0.008, 161)
    # Delta r = 0 over |y| < 1.5 mm (as in EN 15302 case E4): no restoring for small amplitude
    dr = np.where(np.abs(y) < 1.5e-3, 0.0, 0.3 * (y - np.sign(y) * 1.5e-3))
    t = equivalent_conicity(y, dr, np.array([1e-3, 3e-3]))
    assert t[0] == 0.0
    assert t[1] > 0.0
    # double well: Delta r = c y (y - 3 mm)(y + 3 mm), stable zeros at +-3 mm, unstable at 0;
    # P = c (y^4/4 - 4.5e-6 y^2) has its hump P(0) = 0 and P < 0 for |y| < 4.24 mm.
    dr2 = 2e7 * y * (y - 3e-3) * (y + 3e-3)
    t2 = equivalent_conicity(y, dr2, np.array([1e-3, 3.5e-3, 5e-3]))
    # 1 mm: oscillation inside the left well (y_eq = -3 mm, the first of the two nearest zeros)
    assert np.isfinite(t2[0]) and t2[0] > 0.0
    # 3.5 mm: no single-well window fits (well 4.24 mm wide < 7 mm); the symmetric window
    # [-3.5, 3.5] mm has C = P(3.5 mm) < P(0): the hump blocks it -> NaN
    assert np.isnan(t2[1])
    # 5 mm: C = P(5 mm) > 0, the motion passes over the hump: one oscillation, finite
    assert np.isfinite(t2[2]) and t2[2] > 0.0


@pytest.mark.parametrize(
    ("y", "dr", "amp", "message"),
    [
        (np.array([0.0, 1e-3, 1e-3, 2e-3]), np.zeros(4), 1e-4,
         "y_m must increase strictly (point 2: 1 mm after 1 mm)"),
        (np.linspace(-1e-2, 1e-2, 5), np.zeros(4), 1e-3,
         "y_m and delta_r_m must be 1-D arrays of equal length"),
        (np.linspace(-1e-2, 1e-2, 5), np.array([0, 1, np.nan, 1, 1.0]), 1e-3,
         "delta_r_m: non-finite value nan at point 2"),
        (np.array([0.0, 1e-3]), np.zeros(2), 1e-4, "y_m: only 2 points"),
        (np.linspace(-1e-2, 1e-2, 21), 0.2 * np.linspace(-1e-2, 1e-2, 21), 0.011,
         "amplitude (amplitudes_m): 0.011 m is outside the allowed range (0, 0.01] m"),
        (np.linspace(-1e-2, 1e-2, 21), 0.2 * np.linspace(-1e-2, 1e-2, 21), -1e-3,
         "amplitude (amplitudes_m): -0.001 m is outside the allowed range (0, 0.01] m"),
        (np.linspace(-1e-2, 1e-2, 21), 0.2 * np.linspace(-1e-2, 1e-2, 21) + 1.2e-3, 8e-3,
         "amplitude 8 mm: no oscillation of this amplitude around the equilibrium y = -6 mm "
         "fits inside the delta_r domain [-10, 10] mm"),
        (np.linspace(-1e-2, 1e-2, 21), -0.2 * np.linspace(-1e-2, 1e-2, 21), 1e-3,
         "delta_r_m has no zero crossing from negative to positive"),
        (np.linspace(-1e-2, 1e-2, 21), np.full(21, 1e-3), 1e-3,
         "delta_r_m has no zero crossing from negative to positive"),
    ],
)
def test_bad_input_messages(y, dr, amp, message: str) -> None:
    with pytest.raises(InputError) as exc:
        equivalent_conicity(y, dr, amp)
    assert message in str(exc.value)


def test_outside_nan_mode(reference_dir: Path) -> None:
    """outside='nan': amplitudes that do not fit give NaN instead of an error, the others the
    same numbers as the default mode (bit-identical: same code path)."""
    y, dr, _ben = _load_case(reference_dir, "E5")
    amps = np.array([2e-3, 5e-3, 6e-3, 7.5e-3, 20e-3])
    t = equivalent_conicity(y, dr, amps, outside="nan")
    assert np.isnan(t[2:]).all()
    assert t[0] == equivalent_conicity(y, dr, 2e-3)[0]
    assert t[1] == equivalent_conicity(y, dr, 5e-3)[0]
    with pytest.raises(InputError, match="outside: 'skip' is not one of 'raise', 'nan'"):
        equivalent_conicity(y, dr, amps, outside="skip")


def test_bad_geometry_keywords() -> None:
    y = np.linspace(-1e-2, 1e-2, 21)
    with pytest.raises(InputError, match=r"r0_m \(nominal rolling radius\): 460 m is outside"):
        equivalent_conicity(y, 0.2 * y, 1e-3, r0_m=460.0)  # mm given as m
    with pytest.raises(InputError, match=r"e0_m .*: 0 m is outside"):
        kinematic_wavelength(y, 0.2 * y, 1e-3, r0_m=0.46, e0_m=0.0)
