"""Smoothing of measured profiles (railwear.profiles.smoothing; issue 21 item 6).

The kernel is held to plain least squares; the noise estimate to known noise; the smoothing to
the limits it must keep (an exact quadratic, an exact profile); and the whole chain to its
purpose: a measured S1002 (two-column CSV or SIMPACK file) rounded to 1 um or with 5 um of
noise gives the wear of the exact file within 2 % on the study's 1 km normal track.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from railwear.profiles import smoothing as sm
from railwear.profiles.loaders import load_profile
from railwear.profiles.standard import s1002_wheel


def _s1002_points(step_mm: float = 0.1) -> tuple[np.ndarray, np.ndarray]:
    w = s1002_wheel(step_mm=0.05)
    s = np.arange(-70.0, 60.0 + 1e-9, step_mm) * 1e-3
    return s, w.height(s)


def test_fits_are_least_squares_in_the_turned_frame():
    """_lpa_fits against numpy's lstsq on the same points, in the same turned frame: the
    coefficients to 1e-9 of their scale (the kernel accumulates moments, lstsq solves by SVD)."""
    rng = np.random.default_rng(3)
    x = np.sort(rng.uniform(-0.02, 0.02, 300))
    z = 0.3 * x**2 + 0.2 * x + rng.normal(0, 2e-6, x.size)
    hs = np.geomspace(5e-4, 6e-3, 6)
    slope = np.gradient(z, x)
    cs = 1.0 / np.sqrt(1 + slope**2)
    est = np.zeros((x.size, hs.size, 3))
    var = np.zeros_like(est)
    sm._lpa_fits(x, z, cs, slope * cs, hs, est, var)
    for i in (20, 150, 280):
        for k in (0, 3, 5):
            t = (x - x[i]) * cs[i] + (z - z[i]) * slope[i] * cs[i]
            n = (z - z[i]) * cs[i] - (x - x[i]) * slope[i] * cs[i]
            j0 = i
            while j0 > 0 and -t[j0 - 1] <= hs[k]:
                j0 -= 1
            j1 = i
            while j1 < x.size - 1 and t[j1 + 1] <= hs[k]:
                j1 += 1
            tt, nn = t[j0:j1 + 1], n[j0:j1 + 1]
            a = np.stack([np.ones_like(tt), tt, tt**2], axis=1)
            c = np.linalg.lstsq(a, nn, rcond=None)[0]
            np.testing.assert_allclose(est[i, k], c, rtol=1e-7, atol=1e-12)
            inv = np.linalg.inv(a.T @ a)
            np.testing.assert_allclose(var[i, k], np.diag(inv), rtol=1e-6)


def test_noise_estimate():
    """sigma of Gaussian noise on S1002 within 6 % (1300 points: the MAD's own scatter is about
    3 %); an exact profile gives below 1 nm (the cubic pseudo-residuals do not see its shape);
    1 um rounding about its 1/sqrt(12) um (0.2-0.45 um)."""
    s, f = _s1002_points()
    for seed, sigma in ((1, 5e-6), (2, 2e-6), (3, 1e-5)):
        z = f + np.random.default_rng(seed).normal(0, sigma, s.size)
        assert sm.noise_sigma_m(s, z) == pytest.approx(sigma, rel=0.06)
    assert sm.noise_sigma_m(s, f) < 1e-9
    assert 0.2e-6 < sm.noise_sigma_m(s, np.round(f * 1e6) / 1e6) < 0.45e-6


def test_limits_exact_quadratic_and_exact_profile():
    """A noise-free quadratic (1 nm of noise, just above the computed-file limit) is returned
    with its height and slope to 1e-12 / 1e-9 and its d2z/dx2 to 0.5 % (the curvature is fitted
    in the tangent frame, where a parabola of slope 0.175 at the ends is not quite a parabola);
    S1002 with 1 nm of noise keeps its height to 0.1 um and its slope to 2e-3 on the running
    surface (1.6e-3 at s = -35 mm, where the smallest window, 0.5 mm either side, spans the
    jump of curvature at the end of the flange-root radius)."""
    x = np.linspace(-0.03, 0.03, 601)
    z = 2.5 * x**2 - 0.025 * x + 1e-3
    r = sm.smooth_profile_points(x, z, sigma_m=1e-9)
    np.testing.assert_allclose(r.z, z, atol=1e-12)
    np.testing.assert_allclose(r.z1, 5.0 * x - 0.025, atol=1e-9)
    np.testing.assert_allclose(r.z2, 5.0, rtol=5e-3)
    s, f = _s1002_points()
    w = s1002_wheel(step_mm=0.05)
    r = sm.smooth_profile_points(s, f, sigma_m=1e-9)
    run = (s > -0.035) & (s < 0.04)
    assert np.max(np.abs(r.z - f)[run]) < 1e-7
    assert np.max(np.abs(r.z1 - w.height(s, 1))[run]) < 2e-3


def test_noisy_tread_curvature_follows_the_profile():
    """5 um of noise at 0.1 mm: the spline through the points has tread curvatures off by
    hundreds of 1/m (docs/vehicle-track.md 11.9); smoothed, the median error on the tread is
    below 0.5 1/m and the 95th percentile below 5 1/m (the tread's own curvature is 0-10 1/m)."""
    s, f = _s1002_points()
    w = s1002_wheel(step_mm=0.05)
    z = f + np.random.default_rng(1).normal(0, 5e-6, s.size)
    r = sm.smooth_profile_points(s, z)

    def k(z2, z1):
        return z2 / (1 + z1**2) ** 1.5

    err = np.abs(k(r.z2, r.z1) - k(w.height(s, 2), w.height(s, 1)))
    tread = (s > -0.02) & (s < 0.03)
    assert np.median(err[tread]) < 0.5
    assert np.percentile(err[tread], 95) < 5.0


def test_a_file_profile_carries_its_smoothing(tmp_path: Path):
    """A measured file (1 um) carries its smoothing and uses it; a computed one (full
    precision, noise below 5 nm) and the analytic profile keep the spline through the points."""
    s, f = _s1002_points()
    p = tmp_path / "w.csv"
    p.write_text("\n".join(f"{a * 1e3:.4f},{b * 1e3:.3f}" for a, b in zip(s.tolist(),
                                                                           f.tolist(),
                                                                           strict=True)))
    w = load_profile(p, "wheel", unit="mm")
    assert w.smoothing is not None and "smoothed" in w.source
    np.testing.assert_array_equal(w.height(s[100:110], 2), np.interp(s[100:110], w.smoothing.x,
                                                                      w.smoothing.z2))
    np.testing.assert_allclose(w.height(s[100:110], 1), w.smoothing.z1[100:110], atol=1e-15)
    assert s1002_wheel().smoothing is None
    p.write_text("\n".join(f"{a * 1e3!r},{b * 1e3!r}" for a, b in zip(s.tolist(), f.tolist(),
                                                                       strict=True)))
    exact = load_profile(p, "wheel", unit="mm")
    assert exact.smoothing is None and "smoothed" not in exact.source
    np.testing.assert_allclose(exact.height(s), f, atol=1e-15)


# ---------------------------------------------------------------------------------------------
# the purpose: the wear of a measured wheel


def _write_csv(path: Path, s_mm: np.ndarray, f_mm: np.ndarray, fmt: str) -> None:
    path.write_text("# s [mm], f [mm]\n" + "\n".join(fmt.format(a, b) for a, b in
                                                      zip(s_mm.tolist(), f_mm.tolist(),
                                                          strict=True)) + "\n")


def _write_prw(path: Path, s_mm: np.ndarray, f_mm: np.ndarray) -> None:
    """A SIMPACK wheel file in the layout of the Manchester benchmark's (tests/data/profiles):
    lateral coordinate mirrored, points in inverse order, mm."""
    pts = "\n".join(f"{-a:.7e}\t{b:.7e}" for a, b in zip(s_mm[::-1].tolist(),
                                                          f_mm[::-1].tolist(), strict=True))
    path.write_text("header.begin\n  version = 1\n  type = 1\nheader.end\nspline.begin\n"
                    "  units.len.f = 1000\n  mirror.y = 1\n  inversion = 1\n  point.begin\n"
                    f"{pts}\n  point.end\nspline.end\n")


def test_measured_wheel_wear_within_2_percent(tmp_path: Path):
    """400 m of the study's normal track (R 375 m, 51 km/h, S 0.080 m, G 1.440 m, ERRI low, seed
    1; Polach, fast engine): S1002 at 0.1 mm written exactly to a CSV is the reference; the same
    rounded to 1 um (CSV), with 5 um Gaussian noise (CSV, seed 1) and with 5 um noise (SIMPACK
    .prw, seed 2) give its total wear within 2 %. Measured 2026-12-22: +0.40 %, +1.24 %,
    -0.09 % (on 1 km +0.27 %, +1.27 %, and without the smoothing -1.55 % and -17.5 % for the
    CSVs: docs/vehicle-track.md 11.9). 400 m keeps the test's time to a third of 1 km's."""
    from railwear.dynamics.simulate import simulate

    s, f = _s1002_points()
    s_mm, f_mm = s * 1e3, f * 1e3
    files = {"exact": tmp_path / "exact.csv", "round": tmp_path / "round.csv",
             "noise_csv": tmp_path / "noise.csv", "noise_prw": tmp_path / "noise.prw"}
    _write_csv(files["exact"], s_mm, f_mm, "{!r},{!r}")
    _write_csv(files["round"], s_mm, np.round(f_mm, 3), "{:.3f},{:.3f}")
    _write_csv(files["noise_csv"], s_mm,
               f_mm + np.random.default_rng(1).normal(0, 5e-3, s.size), "{!r},{!r}")
    _write_prw(files["noise_prw"], s_mm, f_mm + np.random.default_rng(2).normal(0, 5e-3, s.size))
    base = dict(radius_m=375.0, speed_kmh=51.0, superelevation_m=0.080, gauge_m=1.440,
                curve_length_m=400.0, irregularities="erri-low", seed=1, creep="polach",
                track="track_heavy_rail", wheelset_spin="quasi-static", profile_unit="mm",
                profile_outliers="accept")
    wear = {}
    for key, path in files.items():
        res = simulate(dict(base, wheel=str(path)))
        assert not res.derailed
        wear[key] = res.summary()["wear_number_N"]["total"]
    for key in ("round", "noise_csv", "noise_prw"):
        assert wear[key] == pytest.approx(wear["exact"], rel=0.02), (key, wear)
