"""The report's wear-distribution figure (Fig. 14) from a simulation-style patch history."""

from __future__ import annotations

import numpy as np

from railwear.study.report import wear_distribution_figure
from railwear.study.wear_profiles import sides_from_simulation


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


def test_provenance_and_timings_read_as_tables_not_json():
    """The report's provenance and timings are rows a person reads (item / value, stage /
    seconds), with nested tables flattened, counts told apart from times and no JSON left."""
    from railwear.study.report import provenance_rows, timing_rows

    prov = {"railwear_version": "0.2.0", "seeds": {"study": 1, "smt_krg": 41},
            "evaluator": {"evaluator": "simulation", "options": {}}, "inputs": ["a", "b"]}
    rows = provenance_rows(prov)
    assert ["railwear version", "0.2.0"] in rows and ["seeds: smt_krg", 41] in rows
    assert ["evaluator: options", "none"] in rows and ["inputs", "a, b"] in rows
    assert not any("{" in str(v) for _, v in rows)
    t = timing_rows({"sweep": 12.5, "cases_computed": 55,
                     "fit": {"1:40": {"wear_number_N": 0.2, "max_Y_over_Q": 0.5}}})
    assert t[0] == ["sweep", 12.5]
    assert t[1] == ["cases computed (a count, not a time)", 55]
    assert t[2][0].startswith("fit, level 1:40 (slowest: max_Y_over_Q")
    assert t[2][1] == 0.7


def test_report_page_has_no_json_dump(tmp_path):
    """A whole report (the analytic Branin study): its provenance and timings sections are
    tables."""
    from railwear.study.pipeline import run_study
    from railwear.study.report import write_report
    from railwear.study.studyfile import load_study

    spec = load_study(__import__("pathlib").Path(__file__).parents[2] / "examples"
                      / "branin.toml", quick=True)
    run_study(spec, tmp_path / "s", workers=1)
    page = write_report(tmp_path / "s").read_text()
    tail = page[page.index("<h2>Provenance</h2>"):]
    assert "<pre>" not in tail and '{"' not in tail and "<table>" in tail
    assert "<h2>Timings</h2>" in tail and "wall time [s]" in tail


def test_rail_wear_distribution_from_a_stored_simulation_history(tmp_path):
    """A simulated case's patch history, written and read back as a study stores it, gives the
    rails' wear distribution: the outer (right) rail worn on its gauge corner (beyond the 60E1
    R80/R13 tangent, u < -25.988 mm), the inner (left) rail on its crown, and the figure."""
    import numpy as np

    from railwear.dynamics.simulate import simulate
    from railwear.scenario import Scenario
    from railwear.study.evaluators import patch_history
    from railwear.study.history import history_to_bytes, read_history
    from railwear.study.report import rail_wear_distribution_figure
    from railwear.study.wear_profiles import rail_wear_profiles

    s = Scenario(creep="polach", curve_length_m=60.0, seed=1)
    path = tmp_path / "h.npz"
    path.write_bytes(history_to_bytes(patch_history(simulate(s), s)))
    hist = read_history(path)
    profiles, note = rail_wear_profiles({"normal": hist})
    right, left = profiles["normal"]["right"], profiles["normal"]["left"]
    assert right["u_m"][np.argmax(right["depth_m"])] < -0.025988
    assert abs(left["u_m"][np.argmax(left["depth_m"])]) < 0.015
    assert np.all(right["depth_m"] >= 0) and right["depth_m"].max() > 0
    fig, note = rail_wear_distribution_figure({"normal": hist}, tmp_path / "rail.png")
    assert fig is not None and fig.is_file() and "drawn for normal left" in note


def test_the_report_says_what_it_studied():
    """Issue 22 item 3: the report's header names the curve, speed, vehicle, profiles, curve
    length, creep model, irregularities, the equilibrium cant (study eq. 9: 11.8 v^2 / R =
    11.8 x 70^2 / 600 = 96.4 mm for someone's 600 m curve at 70 km/h) and the design space, and
    says when the equilibrium cant lies outside the cant range studied (0.04-0.09 m here)."""
    from railwear.study.records import StudySummary
    from railwear.study.report import _studied
    from railwear.study.studyfile import full_case

    sc = full_case({"radius_m": 600.0, "speed_kmh": 70.0, "vehicle": "sgnss_y25_tare"})
    s = StudySummary.from_dict({
        "provenance": {"evaluator": {"evaluator": "simulation"}, "scenario": sc},
        "variables": [{"name": "superelevation_m", "min": 0.04, "max": 0.09},
                      {"name": "gauge_m", "min": 1.44, "max": 1.46}],
        "factors": {"rail_inclination": ["1:40", "1:20"]}})
    page = "".join(_studied(s))
    for text in ("R 600 m", "70 km/h", "96.4 mm", "sgnss_y25_tare", "wheel S1002, rail UIC60E1",
                 "fastsim", "erri-low (seed 1)", "curve length 1000.0 m",
                 "design range, superelevation S [mm]</td><td class='l'>40-90",
                 "design range, gauge G [mm]</td><td class='l'>1440-1460", "1:40, 1:20",
                 "lies outside the cant range studied"):
        assert text in page, text
    # an older summary without the base scenario: no header, no error
    assert _studied(StudySummary.from_dict({"provenance": {}})) == []


def test_an_optimum_on_a_bound_is_said_in_words():
    """Issue 22 item 3: `make run`'s optimum sits on the lower cant bound (S 0.040 m) and
    nothing said so; now each such level gets a sentence. An interior optimum gets none."""
    from railwear.study.records import StudySummary
    from railwear.study.report import optimum_bound_notes

    doc = {"variables": [{"name": "superelevation_m", "min": 0.04, "max": 0.12},
                         {"name": "gauge_m", "min": 1.44, "max": 1.46}],
           "optimum": {"by_level": {"1:40": {"superelevation_m": 0.04, "gauge_m": 1.4491},
                                    "1:20": {"superelevation_m": 0.071, "gauge_m": 1.46}}}}
    notes = optimum_bound_notes(StudySummary.from_dict(doc))
    assert len(notes) == 2
    assert notes[0].startswith("Level 1:40: the optimum lies on the lower bound of "
                               "superelevation S [mm] (40.0)")
    assert "upper bound of gauge G [mm] (1460.0)" in notes[1]
    doc["optimum"]["by_level"] = {"1:40": {"superelevation_m": 0.07, "gauge_m": 1.45}}
    assert optimum_bound_notes(StudySummary.from_dict(doc)) == []


def test_the_wear_panels_are_named_inner_and_outer(tmp_path, monkeypatch):
    """Issue 22: the wheel-wear panels say inner and outer (and the rail side), the outer
    side from the study's curve direction; the depth axis says its distance basis."""
    import matplotlib.axes

    from railwear.study.records import StudySummary
    from railwear.study.report import _outer_side

    titles, labels = [], []
    monkeypatch.setattr(matplotlib.axes.Axes, "set_title",
                        lambda self, t, *a, **k: titles.append(t))
    monkeypatch.setattr(matplotlib.axes.Axes, "set_ylabel",
                        lambda self, t, *a, **k: labels.append(t))
    path, _note = wear_distribution_figure({"normal": _history()}, tmp_path / "w.png",
                                           outer_side="right")
    assert path is not None
    assert set(titles) == {"inner wheel (left)", "outer wheel (right)"}
    assert "wear depth over the measured curve [um]" in labels
    left = StudySummary.from_dict({"provenance": {"scenario": {"curve_direction": "left"}}})
    right = StudySummary.from_dict({"provenance": {"scenario": {"curve_direction": "right"}}})
    assert _outer_side(left) == "right" and _outer_side(right) == "left"


def test_engineering_units_and_the_layouts_indicators():
    """Issue 22 item 3: design variables in mm with one rounding, the sampling record and the
    optimal region's box in words (no printed dicts), and the compared layouts' cant
    deficiency / excess, Y/Q, sum-Y ratio and wheel unloading against their limits; a planted
    summary with garbage indicators gives '-' cells, not a crash."""
    from railwear.study.records import StudySummary
    from railwear.study.report import (
        _box_text,
        _indicator_section,
        _sampling_text,
        _var_label,
        _var_value,
    )
    from railwear.study.studyfile import full_case

    assert _var_label("gauge_m") == "gauge G [mm]" and _var_value("gauge_m", 1.4491) == "1449.1"
    assert _var_value("superelevation_m", 0.0726117) == "72.6"
    text = _sampling_text({"plan": "grid", "n_simulated": {"1:40": 25, "1:20": 24}})
    assert text == "plan grid; n simulated 25 (1:40), 24 (1:20)" and "{" not in text
    assert _box_text({"superelevation_m": [0.04, 0.12], "gauge_m": [1.456, 1.46]}) == (
        "superelevation S [mm] 40.0 to 120.0; gauge G [mm] 1456.0 to 1460.0")
    sc = full_case({"radius_m": 375.0, "speed_kmh": 51.0})
    ind = {"max_Y_over_Q": 0.109, "max_sum_Y_2m_kN": 11.9, "sum_Y_limit_kN": 74.95,
           "max_delta_Q_over_Q": 0.21}
    s = StudySummary.from_dict({
        "provenance": {"evaluator": {"evaluator": "simulation"}, "scenario": sc},
        "comparison": [{"name": "normal", "superelevation_m": 0.080, "indicators": ind},
                       {"name": "planted", "superelevation_m": 0.20,
                        "indicators": {"max_Y_over_Q": "x", "max_delta_Q_over_Q": [1]}}]})
    page = "".join(_indicator_section(s))
    # S_eq = 11.8 x 51^2 / 375 = 81.8 mm: deficiency 1.8 mm (normal), excess 118.2 mm (planted)
    for text in ("cant deficiency S_eq - S [mm]</td><td>1.8</td>", "<td>118.2</td>",
                 "<td>0.109</td>", "<td>0.159</td>", "<td>0.210</td>", "<td>0.6</td>",
                 "<td>-</td>", "<td>NO</td>"):
        assert text in page, text


def test_a_constant_map_keeps_its_panel_and_says_so(tmp_path, monkeypatch):
    """Issue 22 item 3: a response constant over the design space (an all-zero wear zone, the
    sum-Y limit) was dropped from the maps without a word; now it keeps its panel, which says
    'constant over the design space' with the value."""
    import matplotlib.axes

    from railwear.study.report import plot_maps

    said: list[str] = []
    real = matplotlib.axes.Axes.text

    def text(self, x, y, s, *a, **k):
        said.append(str(s))
        return real(self, x, y, s, *a, **k)

    monkeypatch.setattr(matplotlib.axes.Axes, "text", text)
    a0, a1 = np.linspace(0.04, 0.12, 5), np.linspace(1.44, 1.46, 4)
    g0, g1 = np.meshgrid(a0, a1)
    maps = {"axis0": a0, "axis1": a1, "train": np.zeros((0, 2)), "region": np.zeros_like(g0),
            "line": np.zeros((0, 2)), "line_feasible": np.zeros(0, bool),
            "mean__wear_number_N": 40.0 + 100.0 * g0, "mean__wear_outer_tread_N": 0.0 * g0,
            "mean__sum_Y_limit_kN": np.full_like(g0, 74.9478)}
    out = plot_maps(maps, ["wear_number_N", "wear_outer_tread_N", "sum_Y_limit_kN"],
                    ["superelevation_m", "gauge_m"], "maps", tmp_path / "m.png")
    assert out.stat().st_size > 5_000
    assert said == ["constant over the design space:\n0.00",
                    "constant over the design space:\n74.95"]
