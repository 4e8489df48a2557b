"""`railwear calibrate` (issue 8 item 5): parameter-file overrides, the calibration file's
validation, and an end-to-end calibration that must recover a known parameter from synthetic
targets and predict a held-out target it never saw."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from railwear.cli import main
from railwear.errors import InputError
from railwear.study.calibrate import (
    CalibrationEvaluator,
    load_calibration,
    misfit,
    run_calibration,
)
from railwear.vehicle.parameters import (
    load_vehicle,
    override_parameter_text,
    read_parameter_file,
)

BASE = (Path(__file__).parents[1] / "data" / "vehicles" / "sgnss_y25_guided_full.toml"
        ).read_text()


def test_override_keeps_sources_and_marks_calibrated(tmp_path):
    text = override_parameter_text(BASE, {"axlebox_guide.stiffness_N_per_m": 5.0e7,
                                          "lenoir.link_angle_rad": 0.4},
                                   calibrated="cal.toml, 2026-12-14", meta_name="variant")
    p = tmp_path / "v.toml"
    p.write_text(text)
    v = load_vehicle(str(p))
    assert v.axlebox_guide_stiffness_N_per_m == 5.0e7 and v.lenoir_link_angle_rad == 0.4
    assert v.name == "variant"
    _, entries = read_parameter_file(p)
    e = entries["axlebox_guide_stiffness_N_per_m"]
    assert e.calibrated == "cal.toml, 2026-12-14"
    assert e.source.startswith("estimate: steel axlebox")  # the original source is kept
    assert entries["carbody_mass_kg"].calibrated == ""
    # every other line is unchanged
    changed = [a for a, b in zip(BASE.splitlines(), text.splitlines(), strict=True) if a != b]
    assert len(changed) == 3
    with pytest.raises(InputError, match="no entry lenoir.nothing_m"):
        override_parameter_text(BASE, {"lenoir.nothing_m": 1.0})


def _write(tmp_path: Path, body: str) -> Path:
    p = tmp_path / "cal.toml"
    p.write_text(body)
    return p


HEAD = """
[calibration]
name = "t"
vehicle = "sgnss_y25_guided"
model = "steady"
[scenario]
creep = "fast"
"""
PARAM = """
[[parameter]]
path = "axlebox_guide.stiffness_N_per_m"
bounds = [30.0e6, 300.0e6]
range_source = "test"
scale = "log"
"""
TARGET = """
[[target]]
name = "a"
case = { superelevation_m = 0.080, gauge_m = 1.440, rail_inclination = "1:40" }
response = "wear_number_N"
value = 128.0
source = "test"
"""


@pytest.mark.parametrize("body, message", [
    (HEAD + PARAM + TARGET + "[bogus]\n", "unknown key"),
    (HEAD + PARAM.replace("axlebox_guide.stiffness", "axlebox_guide.stiff") + TARGET,
     "is not an entry of"),
    (HEAD + PARAM.replace("[30.0e6, 300.0e6]", "[300.0e6, 30.0e6]") + TARGET,
     "must be below max"),
    (HEAD + PARAM + TARGET.replace("wear_number_N", "wear_nmbr"), "response"),
    (HEAD + PARAM + TARGET.replace("source = \"test\"", "source = \"test\"\nrole = \"holdout\""),
     "at least one target with role = 'fit'"),
    (HEAD + TARGET, "at least one \\[\\[parameter\\]\\]"),
    (HEAD + PARAM + TARGET.replace("value = 128.0", "value = 0.0"), "relative errors"),
    (HEAD + PARAM + TARGET.replace("0.080", "80.0"), "superelevation"),
    (HEAD + PARAM + TARGET + TARGET, "used twice"),
    (HEAD.replace('"steady"', '"fem"') + PARAM + TARGET, "calibration.model"),
    (HEAD + PARAM + TARGET.replace("gauge_m = 1.440, ", "").replace(
        'response = "wear_number_N"', 'response = "wear_number_N"\nkind = "optimum"\n'
        'variable = "gauge_m"'), "range"),
    # issue 21 item 5: bounds in the unit's range, the target's sign, a complete layout
    (HEAD + PARAM.replace("axlebox_guide.stiffness_N_per_m", "lenoir.friction_coefficient_ratio")
     .replace("[30.0e6, 300.0e6]", "[0.3, 4.0]"),
     r"parameter\[0\]\.bounds\[1\]: lenoir_friction_coefficient_ratio: 4 is outside the "
     r"allowed range \(0, 1\]"),
    (HEAD + PARAM.replace("[30.0e6, 300.0e6]", "[30.0e6, 3.0e12]"),
     r"bounds\[1\]: axlebox_guide_stiffness_N_per_m: 3e\+12 N/m is outside the range"),
    (HEAD + PARAM + TARGET.replace("value = 128.0", "value = -128.0"),
     r"target\[0\]\.value: -128 is outside the allowed range \(0, inf\]"),
    (HEAD + PARAM + TARGET.replace("value = 128.0", "value = 1.5").replace(
        "wear_number_N", "wear_share_outer_flange"),
     r"target\[0\]\.value: 1\.5 is outside the allowed range \(0, 1\]"),
    (HEAD + PARAM + TARGET.replace('superelevation_m = 0.080, ', ''),
     r"target\[0\]\.case: superelevation_m missing"),
    (HEAD + PARAM + TARGET.replace(', rail_inclination = "1:40"', ''),
     r"target\[0\]\.case: rail_inclination missing"),
    (HEAD + PARAM + TARGET.replace("superelevation_m = 0.080, ", "").replace(
        'response = "wear_number_N"', 'response = "wear_number_N"\nkind = "optimum"\n'
        'variable = "superelevation_m"\nrange = [0.04, 0.12]\npoints = 5').replace(
        "value = 128.0", "value = 0.2"),
     r"target\[0\]\.value: 0\.2 is outside the target's range \[0\.04, 0\.12\]"),
])
def test_bad_calibration_files_name_the_field(tmp_path, body, message):
    with pytest.raises(InputError, match=message):
        load_calibration(_write(tmp_path, body))



@pytest.mark.parametrize("extra, message", [
    ("[screen]\nkeep_threshold = 1.5\n",
     r"screen\.keep_threshold: 1\.5 is outside the allowed range \[0, 1\]"),
    ("[screen]\nkeep_threshold = true\n", r"screen\.keep_threshold: expected a finite number"),
    ('[screen]\nmodel = "fem"\n', "screen.model: 'fem' is not one of 'steady', 'simulation'"),
    ("[screen]\nkeep = 0.1\n", "screen: unknown key"),
    ("[sampling]\nn = 1\n", r"sampling\.n: 1 is outside the allowed range \[2, 10000\]"),
    ('[sampling]\nn = "6"\n', r"sampling\.n: expected an integer, got '6'"),
    ("[sampling]\nn = 6.5\n", r"sampling\.n: expected an integer, got 6\.5"),
    ("[optimise]\ninfill = true\n", r"optimise\.infill: expected an integer, got True"),
    ('[optimise]\nn_gen = "60"\n', r"optimise\.n_gen: expected an integer, got '60'"),
    ("[optimise]\ninfill = 51\n", r"optimise\.infill: 51 is outside the allowed range \[0, 50\]"),
    ("[optimise]\npop_size = 3\n",
     r"optimise\.pop_size: 3 is outside the allowed range \[4, 1000\]"),
    ("[optimise]\nn_gen = 0\n", r"optimise\.n_gen: 0 is outside the allowed range \[1, 10000\]"),
    ("[optimise]\nswarms = 2\n", "optimise: unknown key"),
    ('[confirm]\nmodel = "fem"\n', "confirm.model: 'fem' is not one of 'steady', 'simulation'"),
    ('[confirm]\nscenario = { creep = "slow" }\n', "creep"),
    ("[calibration2]\n", "unknown key"),
])
def test_bad_settings_name_the_field_and_range(tmp_path, extra, message):
    with pytest.raises(InputError, match=message):
        load_calibration(_write(tmp_path, HEAD + PARAM + TARGET + extra))


@pytest.mark.parametrize("old, new, message", [
    ('scale = "log"', 'scale = "lin"', "parameter\\[0\\].scale: 'lin' is not 'linear' or 'log'"),
    ("[30.0e6, 300.0e6]", "[0.0, 300.0e6]", "must be > 0"),
    ("[30.0e6, 300.0e6]", "[30.0e6]", "parameter\\[0\\].bounds: expected \\[min, max\\]"),
    ("value = 128.0", 'value = 128.0\nrole = "fitted"',
     "target\\[0\\].role: 'fitted' is not 'fit' or 'holdout'"),
    ("value = 128.0", 'value = 128.0\nkind = "best"',
     "target\\[0\\].kind: 'best' is not 'response' or 'optimum'"),
    ("value = 128.0", 'value = 128.0\nweight = 0',
     "target\\[0\\].weight: 0 is outside the allowed range \\(0, 1e\\+06\\]"),
    ("value = 128.0", 'value = 128.0\nkind = "optimum"\nvariable = "speed_kmh"\n'
     'range = [40.0, 60.0]\npoints = 2',
     "target\\[0\\].points: 2 is outside the allowed range \\[3, 101\\]"),
    ('response = "wear_number_N"', 'response = "max_Y_over_Q"', "needs model = 'simulation'"),
])
def test_bad_entries_name_the_field(tmp_path, old, new, message):
    body = HEAD + PARAM + TARGET
    assert body.count(old) == 1
    with pytest.raises(InputError, match=message):
        load_calibration(_write(tmp_path, body.replace(old, new)))


def test_settings_defaults_and_values(tmp_path):
    spec = load_calibration(_write(tmp_path, HEAD + PARAM + TARGET))
    assert (spec.seed, spec.keep_threshold, spec.n_samples, spec.infill, spec.pop_size,
            spec.n_gen) == (1, 0.02, 24, 2, 40, 60)
    assert (spec.model, spec.screen_model, spec.confirm_model) == ("steady", "steady",
                                                                   "simulation")
    assert spec.confirm_scenario == {} and spec.parameters[0].log
    # the screen's model defaults to the calibration's
    spec = load_calibration(_write(tmp_path, HEAD.replace('"steady"', '"simulation"') + PARAM
                                   + TARGET))
    assert spec.screen_model == "simulation"
    spec = load_calibration(_write(tmp_path, HEAD.replace('model = "steady"', 'seed = 7')
                                   + PARAM + TARGET + """
[screen]
keep_threshold = 0.1
model = "simulation"
[sampling]
n = 6
[optimise]
infill = 0
pop_size = 16
n_gen = 20
[confirm]
model = "steady"
scenario = { creep = "fastsim" }
"""))
    assert (spec.seed, spec.keep_threshold, spec.n_samples, spec.infill, spec.pop_size,
            spec.n_gen) == (7, 0.1, 6, 0, 16, 20)
    assert isinstance(spec.n_samples, int) and isinstance(spec.pop_size, int)
    assert (spec.model, spec.screen_model, spec.confirm_model) == ("steady", "simulation",
                                                                   "steady")
    assert spec.confirm_scenario == {"creep": "fastsim"}

def test_misfit_is_the_weighted_rms_relative_error():
    from railwear.study.calibrate import Target

    t = [Target("a", "fit", "wear_number_N", 100.0, "s", {}, 1.0),
         Target("b", "fit", "wear_number_N", 50.0, "s", {}, 3.0)]
    assert misfit({"a": 110.0, "b": 50.0}, t) == pytest.approx((0.01 / 4) ** 0.5)
    assert misfit({"a": 100.0, "b": 50.0}, t) == 0.0


def test_quick_sections_and_optimum_ranges_are_checked(tmp_path):
    """An unknown section under [quick] is refused when --quick applies it; an optimum
    target's range of strings is refused with the field named (it crashed before)."""
    with pytest.raises(InputError, match=r"quick\.bogus: unknown key"):
        load_calibration(_write(tmp_path, HEAD + PARAM + TARGET + "[quick.bogus]\nx = 1\n"),
                         quick=True)
    opt = """
[[target]]
name = "opt"
role = "holdout"
kind = "optimum"
response = "wear_number_N"
value = 0.07
variable = "superelevation_m"
case = { gauge_m = 1.440, rail_inclination = "1:40" }
range = ["a", "b"]
points = 5
source = "test"
"""
    with pytest.raises(InputError, match=r"target\[1\]\.range: expected \[min, max\] of two "
                                         r"finite numbers"):
        load_calibration(_write(tmp_path, HEAD + PARAM + TARGET + opt))


def test_the_seed_is_a_non_negative_integer(tmp_path):
    for bad, message in (("-1", r"calibration\.seed: -1 is outside the allowed range"),
                         ("1.5", r"calibration\.seed: expected an integer, got 1\.5"),
                         ("true", r"calibration\.seed: expected an integer, got True")):
        body = HEAD.replace('model = "steady"', f'model = "steady"\nseed = {bad}')
        with pytest.raises(InputError, match=message):
            load_calibration(_write(tmp_path, body + PARAM + TARGET))


def test_calibration_recovers_a_known_parameter(tmp_path):
    """Synthetic targets made by the model itself with the guide stiffness at 60 MN/m (inside
    the bounds 30-300 MN/m, base 100 MN/m): the calibration (steady model, 1 parameter, 6
    samples on a log scale + 3 infill points) must bring the fit misfit from its base value
    (1.6 %) to below 0.2 % and recover the stiffness within 15 %; a held-out target (another
    layout, never in the fit) must then be predicted within 0.5 %. Writes the calibrated file
    with the calibrated mark, the fit table and calibration.json; a second run computes
    nothing."""
    ev = CalibrationEvaluator()
    true = {"axlebox_guide.stiffness_N_per_m": 6.0e7}
    from railwear.scenario import Scenario
    from railwear.study.calibrate import _sha256, _vehicle_path

    vfile = str(_vehicle_path("sgnss_y25_guided", tmp_path))
    sha = _sha256(Path(vfile))

    def model_value(case: dict, response: str) -> float:
        scen = Scenario.from_dict({"creep": "fast", **case}).to_dict()
        scen.pop("vehicle")
        return ev({"parameters": true, "scenario": scen, "model": "steady",
                   "vehicle_file": vfile, "vehicle_sha256": sha})[response]

    fit_case = {"superelevation_m": 0.080, "gauge_m": 1.440, "rail_inclination": "1:40"}
    hold_case = {"superelevation_m": 0.040, "gauge_m": 1.450, "rail_inclination": "1:40"}
    y_fit = model_value(fit_case, "wear_number_N")
    y_flange = model_value(fit_case, "wear_outer_flange_N")
    y_hold = model_value(hold_case, "wear_number_N")
    body = HEAD + PARAM + f"""
[[target]]
name = "fit_total"
case = {{ superelevation_m = 0.080, gauge_m = 1.440, rail_inclination = "1:40" }}
response = "wear_number_N"
value = {y_fit!r}
source = "synthetic: the model at 60 MN/m"
[[target]]
name = "fit_flange"
case = {{ superelevation_m = 0.080, gauge_m = 1.440, rail_inclination = "1:40" }}
response = "wear_outer_flange_N"
value = {y_flange!r}
source = "synthetic: the model at 60 MN/m"
[[target]]
name = "held_out"
case = {{ superelevation_m = 0.040, gauge_m = 1.450, rail_inclination = "1:40" }}
response = "wear_number_N"
value = {y_hold!r}
source = "synthetic: the model at 60 MN/m"
role = "holdout"
[sampling]
n = 6
[optimise]
infill = 3
pop_size = 16
n_gen = 20
[confirm]
model = "steady"
"""
    spec = load_calibration(_write(tmp_path, body))
    out = tmp_path / "out"
    res = run_calibration(spec, out, workers=1, progress=False)
    assert res["misfit_fit"]["base"] > 0.005
    assert res["misfit_fit"]["calibrated"] < 0.002
    k = res["parameters"][0]["calibrated"]
    assert k == pytest.approx(6.0e7, rel=0.15)
    hold = next(r for r in res["fit_table"] if r["target"] == "held_out")
    assert abs(hold["steady_confirm_calibrated_error_rel"]) < 0.005
    assert abs(hold["steady_confirm_base_error_rel"]) > abs(
        hold["steady_confirm_calibrated_error_rel"])
    cal = read_parameter_file(out / "t.toml")[1]["axlebox_guide_stiffness_N_per_m"]
    assert cal.value == pytest.approx(k) and cal.calibrated.startswith("cal.toml, ")
    assert (out / "fit_table.csv").read_text().startswith("target,role,response,value")
    doc = json.loads((out / "calibration.json").read_text())
    assert doc["stages"]["screen"]["parameters"][0]["kept"] is True
    assert doc["cases"]["failed"] == 0 and doc["cases"]["pending"] == 0
    # resume: nothing new is computed, the result is the same
    res2 = run_calibration(spec, out, workers=1, progress=False)
    from railwear.study.store import CaseStore

    with CaseStore(out) as store:
        assert store.runs()[-1]["n_computed"] == 0
    assert res2["parameters"][0]["calibrated"] == k


def test_calibrate_cli_reports_a_bad_file(tmp_path, capsys):
    p = _write(tmp_path, HEAD + TARGET)
    assert main(["calibrate", str(p), "--out", str(tmp_path / "o")]) == 2
    assert "parameter" in capsys.readouterr().err


@pytest.mark.parametrize("example, n_fit, quick_length", [
    ("calibrate_sgnss_y25.toml", 10, 150.0), ("calibrate_sgnss_y25_guided.toml", 8, 200.0)])
def test_the_shipped_examples_have_the_issues_targets(example, n_fit, quick_length):
    """examples/calibrate_sgnss_y25.toml (the study's primary, issue 20 item 6): fit = Table 3
    normal (3 zones, total, max (Y/Q)_2m, max (sum Y)_2m) and Table 2's four 1:40 layouts;
    calibrate_sgnss_y25_guided.toml (issue 8): the same without the maxima. Held out in both:
    Table 3 optimised, Table 2's four 1:20 layouts and Fig. 13's two optimal superelevations;
    every parameter has bounds with a source; --quick shortens."""
    root = Path(__file__).resolve().parents[2]
    spec = load_calibration(root / "examples" / example)
    fit = {t.name for t in spec.fit_targets}
    hold = {t.name for t in spec.holdout_targets}
    assert len(fit) == n_fit and len(hold) == 10 and not fit & hold
    assert {t.case.get("rail_inclination") for t in spec.fit_targets} == {"1:40"}
    assert sum(t.case.get("rail_inclination") == "1:20" for t in spec.holdout_targets) == 4
    assert sorted(t.value for t in spec.holdout_targets if t.kind == "optimum") == [0.068, 0.075]
    assert all(p.lo < p.hi and p.range_source for p in spec.parameters)
    assert spec.confirm_scenario["creep"] == "fastsim" and spec.screen_model == "simulation"
    quick = load_calibration(root / "examples" / example, quick=True)
    assert quick.n_samples < spec.n_samples
    assert quick.scenario["curve_length_m"] == quick_length


def test_variants_of_a_vehicle_that_extends_a_relative_base_resolve(tmp_path):
    """A calibration of a user's vehicle written as a change of another file (``extends`` by a
    relative path): the variant, written to the temporary folder, names its base by the
    absolute path, carries the calibrated inherited entry with the base's source, and its
    hash follows the base."""
    from railwear.study.calibrate import _sha256, _variant_file
    from railwear.vehicle.parameters import load_vehicle

    (tmp_path / "base.toml").write_text(BASE)
    child = tmp_path / "child.toml"
    child.write_text('[meta]\nextends = "base.toml"\nname = "child"\n'
                     '[carbody]\nmass_kg = { value = 65000.0, source = "test" }\n')
    out = _variant_file(str(child), _sha256(child), {"lenoir.link_angle_rad": 0.4})
    v = load_vehicle(out)
    assert v.lenoir_link_angle_rad == 0.4 and v.carbody_mass_kg == 65000.0
    assert v.entries["lenoir_link_angle_rad"].source == load_vehicle(
        str(child)).entries["lenoir_link_angle_rad"].source
    assert str(tmp_path / "base.toml") in Path(out).read_text()
    before = _sha256(child)
    (tmp_path / "base.toml").write_text(BASE.replace("value = 1121.0", "value = 1122.0"))
    import os

    os.utime(tmp_path / "base.toml", (2, 2))
    assert _sha256(child) != before
