"""Measured-profile sanity (issue 9): a rail head's own cant, spikes and kinks."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from railwear.contact.geometry import WheelsetOnTrack, parse_rail_inclination
from railwear.errors import InputError
from railwear.profiles.loaders import load_profile
from railwear.profiles.sanity import head_cant_rad, profile_outliers
from railwear.profiles.standard import s1002_wheel, uic60e1_rail


def _write_mm(path: Path, x_m: np.ndarray, z_m: np.ndarray) -> Path:
    path.write_text("\n".join(f"{a * 1e3:.6f} {b * 1e3:.6f}" for a, b in zip(x_m, z_m,
                                                                             strict=True)))
    return path


def _canted_rail(t: float) -> tuple[np.ndarray, np.ndarray]:
    """60E1 turned by t toward the gauge side (-u goes down), as a rail inclined in track."""
    r = uic60e1_rail(step_mm=0.1)
    u, h = r.u, r.h
    return u * math.cos(t) - h * math.sin(t), u * math.sin(t) + h * math.cos(t)


@pytest.mark.parametrize("n", [20, 40, 100])
def test_head_cant_of_an_inclined_60e1(n):
    """The cant found from the head's symmetry equals the rotation applied, within 0.3 mrad
    (the symmetry minimum is flat to about that); an upright 60E1 gives below 0.1 mrad."""
    t = math.atan(1.0 / n)
    u, h = _canted_rail(t)
    assert head_cant_rad(u, h) == pytest.approx(t, abs=3e-4)
    r = uic60e1_rail()
    assert abs(head_cant_rad(r.u, r.h)) < 1e-4


def test_a_pre_canted_rail_is_not_inclined_twice(tmp_path):
    """A 1:40-canted 60E1 file with the track's 1:40 on top is refused, naming the file, its
    cant and the two ways out; with --rail-inclination 0 it gives the contact geometry of the
    upright rail at 1:40 (rolling-radius difference at 2 mm within 0.01 mm)."""
    t = math.atan(1.0 / 40.0)
    f = _write_mm(tmp_path / "canted.txt", *_canted_rail(t))
    rail = load_profile(f, "rail", unit="mm")
    assert rail.head_cant_rad == pytest.approx(t, abs=3e-4)
    with pytest.raises(InputError, match=r"canted.txt.*already canted by 25.0 mrad.*1:40.*"
                                         r"--rail-inclination 0"):
        WheelsetOnTrack(s1002_wheel(), rail, gauge_m=1.435,
                        rail_inclination_rad=parse_rail_inclination("1:40"))
    geo0 = WheelsetOnTrack(s1002_wheel(), rail, gauge_m=1.435, rail_inclination_rad=0.0)
    ref = WheelsetOnTrack(s1002_wheel(), uic60e1_rail(), gauge_m=1.435,
                          rail_inclination_rad=parse_rail_inclination("1:40"))

    def dr(g, y):
        c = g.rigid_contact(y)
        return c.delta_r_m

    assert dr(geo0, 0.002) == pytest.approx(dr(ref, 0.002), abs=1e-5)


def test_a_spike_is_reported_with_its_position_and_can_be_smoothed(tmp_path):
    """One point of a measured S1002 5 mm high at s = 5 mm: refused, naming the position and the
    size; smoothed, the profile is the clean one again (1 um); accepted, it is kept and the
    profile's source says so. The clean standard profiles have no outlier."""
    w = s1002_wheel(step_mm=0.2)
    assert profile_outliers(w.s, w.f) == []
    r = uic60e1_rail(step_mm=0.2)
    assert profile_outliers(r.u, r.h) == []
    f = w.f.copy()
    j = int(np.argmin(np.abs(w.s - 0.005)))
    f[j] += 0.005
    p = _write_mm(tmp_path / "spiked.txt", w.s, f)
    with pytest.raises(InputError, match=r"spiked.txt: 1 point\(s\) no wheel or rail surface "
                                         r"can have: spike at 5.00 mm \(\+4.99\d mm off"):
        load_profile(p, "wheel", unit="mm")
    sm = load_profile(p, "wheel", unit="mm", outliers="smooth")
    np.testing.assert_allclose(sm.f, w.f, atol=1e-6)
    assert "smoothed" in sm.source
    acc = load_profile(p, "wheel", unit="mm", outliers="accept")
    assert acc.f[j] == pytest.approx(f[j]) and "accepted" in acc.source


def test_a_kink_is_reported(tmp_path):
    """A tread with a 30 deg corner (two straight lines meeting at s = 10 mm, sampled every
    0.2 mm) is a kink."""
    w = s1002_wheel(step_mm=0.2)
    f = w.f.copy()
    sel = w.s > 0.010
    f[sel] = f[sel] - (w.s[sel] - 0.010) * math.tan(math.radians(30))
    found = profile_outliers(w.s, f)
    assert any(o.kind == "kink" and abs(o.position_m - 0.010) < 3e-4 for o in found), found


def test_reference_profiles_have_no_outliers(reference_dir):
    for name, kind, kw in (("profiles/MBench_S1002_v3.prw", "wheel", {}),
                           ("profiles/MBench_UIC60_v3.prr", "rail", {"rail_inclination": 40}),
                           ("en15302/SUIC519A.dat", "rail", {"unit": "mm"})):
        load_profile(reference_dir / name, kind, **kw)  # raises on an outlier
    canted = load_profile(reference_dir / "profiles/MBench_UIC60_v3.prr", "rail")
    assert canted.head_cant_rad == pytest.approx(math.atan(1 / 40), abs=5e-4)
    s519 = load_profile(reference_dir / "en15302/SUIC519A.dat", "rail", unit="mm")
    assert s519.head_cant_rad == pytest.approx(math.atan(1 / 20), abs=5e-4)
