"""The report's wear-distribution figure (Fig. 14) from a simulation-style patch history."""

from __future__ import annotations

import numpy as np

from railwear.study.report import sides_from_simulation, wear_distribution_figure


def _history(n: int = 200) -> dict:
    """A synthetic leading-wheelset history in the layout of SimulationResult.patches:
    (n, 8) arrays, slots 0-3 left, 4-7 right; one tread patch per wheel (slots 0 and 4) and
    a flange patch on the right wheel (slot 5) in the second half of the run."""
    z = np.zeros((n, 8))
    p = {k: z.copy() for k in ("normal_N", "tgamma_N", "angle_rad", "wheel_s_m", "a_m", "b_m",
                              "xi", "eta", "phi_per_m", "fx_N", "fy_N")}
    for slot, s_m, ang, fn in ((0, 0.002, 0.03, 60e3), (4, -0.004, 0.04, 55e3)):
        p["normal_N"][:, slot] = fn
        p["wheel_s_m"][:, slot] = s_m
        p["angle_rad"][:, slot] = ang
        p["a_m"][:, slot] = 6e-3
        p["b_m"][:, slot] = 4e-3
        p["xi"][:, slot] = 1e-3
        p["eta"][:, slot] = 2e-3
    h = slice(n // 2, n)
    p["normal_N"][h, 5] = 20e3
    p["wheel_s_m"][h, 5] = -0.030
    p["angle_rad"][h, 5] = -1.1  # signed in the history; the wear model gets |delta|
    p["a_m"][h, 5] = 3e-3
    p["b_m"][h, 5] = 2e-3
    p["eta"][h, 5] = 8e-3
    return {"x_m": np.linspace(100.0, 120.0, n), "patches": p, "friction_coefficient": 0.35,
            "g_pa": 8.0e10, "nu": 0.28, "wheel_radius_m": 0.46}


def test_sides_from_simulation_keeps_only_loaded_slots():
    sides = sides_from_simulation(_history())
    assert sides["left"]["wheel_s_m"].size == 200  # one loaded slot all the way
    assert sides["right"]["wheel_s_m"].size == 300  # tread + flange in the second half
    assert np.all(sides["right"]["contact_angle_rad"] >= 0)
    assert np.allclose(sides["left"]["distance_m"], 20.0 / 199)  # x step of the history
    assert sides["nu"] == 0.28


def test_wear_distribution_figure_is_drawn(tmp_path):
    path, note = wear_distribution_figure({"normal": _history()}, tmp_path / "w.png")
    assert path is not None and path.stat().st_size > 1000
    assert note == "drawn for normal left, normal right"


def test_wear_distribution_figure_says_what_is_missing(tmp_path):
    h = _history()
    del h["nu"]
    path, note = wear_distribution_figure({"normal": h}, tmp_path / "w.png")
    assert path is None and "lacks nu" in note
