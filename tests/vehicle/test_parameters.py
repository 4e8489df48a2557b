"""Vehicle and track parameter sets: study Table 1 values, derived loads and limits, file checks."""

from __future__ import annotations

import dataclasses
import re
from importlib import resources

import pytest

from railwear.errors import InputError
from railwear.vehicle.parameters import (
    describe,
    load_track,
    load_vehicle,
    read_parameter_file,
)


def test_study_table1_values_are_carried(reference_dir):
    # Cross-check a sample of Table 1 values against the study text itself (exact numbers).
    text = (reference_dir / "published" / "study_table1.md").read_text(encoding="utf-8")
    v = load_vehicle()
    for label, value in [("Bogie frame mass", v.bogie_frame_mass_kg),
                         ("Axlebox mass", v.axlebox_mass_kg),
                         ("Wheelset mass", v.wheelset_mass_kg),
                         ("Pivot distance", v.geometry_pivot_distance_m)]:
        row = next(ln for ln in text.splitlines() if label in ln)
        assert f"{value:g}" in row.replace(" ", "")
    assert v.carbody_mass_kg == 70000.0 and v.wheelset_wheel_diameter_m == 0.920
    assert v.contact_friction_coefficient_ratio == 0.35 and v.contact_poisson_ratio == 0.28
    t = load_track()
    assert (t.fastener_lateral_stiffness_N_per_m, t.fastener_vertical_stiffness_N_per_m) == (
        1.7e6, 280e6)
    assert (t.ballast_lateral_damping_Ns_per_m, t.ballast_vertical_damping_Ns_per_m) == (49e3, 94e3)
    assert t.sleeper_mass_kg == 330.0


def test_static_axle_load_and_lateral_force_limit():
    v = load_vehicle()
    # M = 70000 + 2*1887 + 8*152 + 4*1121 = 79474 kg; P0 = M g / 4 = 194.84 kN (g = 9.80665)
    assert v.total_mass_kg == 79474.0
    assert v.static_axle_load_N == pytest.approx(79474.0 * 9.80665 / 4, rel=1e-12)
    # The study's constraint Y <= 74.9 kN (eq. 13 with its P0): ours 74.95 kN; the study rounds
    # to 0.1 kN (and may use g = 9.81: 74.97 kN), so 0.1 kN tolerance.
    assert v.sum_y_limit_N() / 1e3 == pytest.approx(74.9, abs=0.1)
    assert v.sum_y_limit_N(0.85) == pytest.approx(0.85 * v.sum_y_limit_N(), rel=1e-12)


def test_derived_suspension_quantities_in_plausible_ranges():
    v = load_vehicle()
    vm = v.model()
    d0 = vm.elem_f[vm.group("primary_spring_set").rows[0], 3 + 7]
    # laden static deflection 50-60 mm per [Y25-indicative] ("about"): accept 40-70 mm
    assert 0.040 < d0 < 0.070
    # Lenoir friction / axlebox load 0.05-0.15 ([Y25-indicative])
    assert 0.05 < vm.elem_f[vm.group("lenoir").rows[0], 3 + 4] < 0.15
    # the inner spring is engaged at the laden static load (two-stage law, laden wagon)
    assert d0 > v.primary_inner_clearance_m
    assert v.half_wheelbase_m == 0.9 and v.half_pivot_distance_m == 7.1


def test_every_value_has_a_source_and_estimates_are_marked():
    for p in (load_vehicle(), load_track()):
        rows = describe(p)
        assert rows and all(r["source"].strip() for r in rows)
        for r in rows:
            if r["source"].startswith("estimate"):
                assert r["estimate"], r["field"]
    v = load_vehicle()
    assert "carbody_mass_kg" not in v.estimates and "lenoir_link_angle_rad" in v.estimates


def test_co_moving_rail_masses():
    t = load_track()
    # Winkler beam: m_eff = 1.5 m' / beta, beta = (k'/(4EI))^(1/4). Vertical: k_series =
    # 1/(1/280e6 + 1/75e6) = 59.15 MN/m per 0.6 m seat -> beta = 1.402 1/m -> 64.4 kg.
    assert t.support_stiffness_per_seat_N_per_m("vertical") == pytest.approx(59.155e6, rel=1e-4)
    assert t.effective_rail_mass_kg("vertical") == pytest.approx(64.4, abs=0.1)
    assert t.effective_rail_mass_kg("lateral") == pytest.approx(102.3, abs=0.1)
    # limit case: a stiffer support localises the deflection -> less co-moving mass, as k'^(-1/4)
    stiff = dataclasses.replace(t, ballast_vertical_stiffness_N_per_m=1e12,
                                fastener_vertical_stiffness_N_per_m=1e12)
    ratio = stiff.effective_rail_mass_kg("vertical") / t.effective_rail_mass_kg("vertical")
    k_ratio = (stiff.support_stiffness_per_seat_N_per_m("vertical")
               / t.support_stiffness_per_seat_N_per_m("vertical"))
    assert ratio == pytest.approx(k_ratio ** -0.25, rel=1e-12)
    with pytest.raises(InputError, match=r"direction: 'axial' is not one of"):
        t.effective_rail_mass_kg("axial")


def _bundled_text() -> str:
    return (resources.files("railwear") / "data" / "sgnss_y25_guided.toml").read_text()


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda s: s.replace('mass_kg = { value = 1887.0, source = "Study Table 1: m_b = 1887 kg"'
                             ' }', 'mass_kg = { value = 1887.0 }'),
         r"\[bogie_frame\] mass_kg: every value needs a source"),
        (lambda s: s.replace("wheelbase_m =", "wheelbase ="),
         r"'wheelbase' does not end in a unit"),
        (lambda s: s.replace("value = 1121.0", "value = -1121.0"),
         r"wheelset_mass_kg: -1121 is outside the allowed range \(0, inf\)"),
        (lambda s: s.replace('value = 0.30, source = "[Y25-indicative]',
                             'value = 1.3, source = "[Y25-indicative]'),
         r"lenoir_friction_coefficient_ratio: 1.3 is outside the allowed range \(0, 1\]"),
        (lambda s: re.sub(r"^cog_height_m = .*\n", "", s, count=1, flags=re.M),
         r"missing parameter\(s\) carbody_cog_height_m"),
        (lambda s: s + '\n[extra]\nfoo_m = { value = 1.0, source = "x" }\n',
         r"parameter\(s\) extra_foo_m are used by no body or element"),
        (lambda s: s.replace("value = 152.0", 'value = "152"'), r"value '152' is not a finite"),
        # a parameter file of railwear before issue 8: the missing guide named with its
        # replacement (the old key is also unknown, reported once the file is complete)
        (lambda s: re.sub(r"^\[axlebox_guide\]\n.*?\n\n", "", s, count=1,
                          flags=re.S | re.M).replace(
            "[primary_stops]\n", '[primary_stops]\nlongitudinal_clearance_m = { value = 0.004, '
            'source = "old" }\n'),
         r"primary_stops_longitudinal_clearance_m was replaced by the \[axlebox_guide\]"),
        # issue 21 item 2: magnitudes by unit, negated force-law parameters, positions
        (lambda s: s.replace("value = 1121.0", "value = 1e-300"),
         r"wheelset_mass_kg: 1e-300 kg is outside the range of a kg value \[1, 200000\]"),
        (lambda s: s.replace("cog_height_m = { value = 1.80", "cog_height_m = { value = 1800.0"),
         r"carbody_cog_height_m: 1800 m is outside the range of a m value \[0, 100\]"),
        (lambda s: s.replace("value = 100.0e6", "value = 1e30", 1),
         r"stiffness_N_per_m: 1e\+30 N/m is outside the range of a N_per_m value"),
        (lambda s: s.replace('k_outer = "primary.outer_vertical_stiffness_N_per_m"',
                             'k_outer = "-primary.outer_vertical_stiffness_N_per_m"', 1),
         r"parameters\.k_outer: -\d+ \(from '-primary\.outer_vertical_stiffness_N_per_m'\) is "
         r"outside the allowed range \[0, inf\)"),
        (lambda s: s.replace('z_m = "geometry.primary_spring_top_height_m"', "z_m = 1.0e6", 1),
         r"z_m: 1e\+06 m is outside the allowed range \[-50, 50\] m"),
    ],
)
def test_bad_parameter_files(tmp_path, edit, message):
    f = tmp_path / "veh.toml"
    text = edit(_bundled_text())
    assert text != _bundled_text()
    f.write_text(text)
    with pytest.raises(InputError, match=message):
        load_vehicle(str(f))


def test_missing_file():
    with pytest.raises(InputError, match=r"parameter file: 'nothere.toml' not found"):
        read_parameter_file("nothere.toml")
