"""Vehicle and track parameter sets: study Table 1 values, derived loads and limits, file checks."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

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
    """The guided Sgnss as one complete file (tests/data/vehicles)."""
    return (Path(__file__).parents[1] / "data" / "vehicles" / "sgnss_y25_guided_full.toml"
            ).read_text()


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


# ---------------------------------------------------------------- extends (issue 22 item 4)
def test_an_extends_file_is_the_vehicle_it_describes():
    """The bundled guided and tare sets are written as their differences to sgnss_y25; each is
    the same vehicle as its complete file (the guided one as railwear 0.3 shipped it,
    tests/data/vehicles): every entry with its source, every element row, mass and body."""
    import numpy as np

    a = load_vehicle("sgnss_y25_guided")
    b = load_vehicle(str(Path(__file__).parents[1] / "data" / "vehicles"
                         / "sgnss_y25_guided_full.toml"))
    assert {k: (e.value, e.source) for k, e in a.entries.items()} == {
        k: (e.value, e.source) for k, e in b.entries.items()}
    ma, mb = a.model(), b.model()
    for f in ("elem_i", "elem_f", "body_i", "body_f", "mass", "ws_i", "wheelset_x0_m"):
        np.testing.assert_array_equal(getattr(ma, f), getattr(mb, f), err_msg=f)
    assert [g.name for g in ma.groups] == [g.name for g in mb.groups]
    assert a.name == "sgnss_y25_guided"
    tare, laden = load_vehicle("sgnss_y25_tare"), load_vehicle("sgnss_y25")
    changed = {k for k in laden.entries if tare.entries[k] != laden.entries[k]}
    assert changed == {"carbody_mass_kg", "carbody_roll_inertia_kgm2", "carbody_pitch_inertia_kgm2",
                       "carbody_yaw_inertia_kgm2", "carbody_cog_height_m",
                       "secondary_side_bearer_preload_N"}


def _write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return str(p)


def test_extends_replaces_adds_and_removes(tmp_path):
    """An entry of the file replaces the base's; [meta] remove drops a section; an element of
    the base's name is replaced in place, one with remove = true dropped, a new one put before
    the element ``before`` names; the chain is what the vehicle is made of."""
    from railwear.vehicle.parameters import vehicle_file_chain

    f = _write(tmp_path, "soft.toml", '[meta]\nextends = "sgnss_y25"\nname = "soft"\n'
               '[axlebox_stop]\nstiffness_N_per_m = { value = 5.0e6, source = "test" }\n')
    v = load_vehicle(f)
    assert v.axlebox_stop_stiffness_N_per_m == 5.0e6 and v.name == "soft"
    assert v.entries["axlebox_stop_clearance_m"].value == 0.002  # inherited
    assert [p.name for p in vehicle_file_chain(f)] == ["soft.toml", "sgnss_y25.toml"]
    # a file that extends an extends file: three in the chain
    g = _write(tmp_path, "softer.toml", '[meta]\nextends = "soft.toml"\n'
               '[carbody]\nmass_kg = { value = 60000.0, source = "test" }\n')
    assert load_vehicle(g).carbody_mass_kg == 60000.0
    assert len(vehicle_file_chain(g)) == 3
    # the guided set moves its guide to the stop's place in the element order
    names = [g.name for g in load_vehicle("sgnss_y25_guided").model().groups]
    base = [g.name for g in load_vehicle("sgnss_y25").model().groups]
    assert names == [("axlebox_guide" if n == "primary_stop_longitudinal" else n) for n in base]


@pytest.mark.parametrize(("text", "message"), [
    ('[meta]\nextends = "nothing_here"\n', r"extends 'nothing_here': neither a bundled vehicle"),
    ('[meta]\nextends = "loop.toml"\n', r"a cycle of extends"),
    ('[meta]\nextends = "sgnss_y25"\nremove = ["axlebox_guide"]\n',
     r"remove 'axlebox_guide': the base has no such"),
    ('[meta]\nextends = "sgnss_y25"\nremove = "axlebox_stop"\n', r"remove: expected a list"),
    ('[meta]\nremove = ["carbody"]\n', r"remove needs extends"),
    ('[meta]\nextends = "sgnss_y25"\n[[element]]\nname = "pusher"\nremove = true\n',
     r"element 'pusher': remove = true, but the base has no element"),
    ('[meta]\nextends = "sgnss_y25"\n[[element]]\nname = "x"\nbefore = "nope"\n',
     r"before = 'nope' names no element"),
    ('[meta]\nextends = 3\n', r"extends: expected a vehicle name or file"),
    # the merged file is checked like any other: the guide's entries without its element
    ('[meta]\nextends = "sgnss_y25"\n[axlebox_guide]\n'
     'clearance_m = { value = 0.002, source = "t" }\n', r"used by no body or element"),
])
def test_bad_extends_files_name_the_problem(tmp_path, text, message):
    _write(tmp_path, "loop.toml", '[meta]\nextends = "loop.toml"\n')
    with pytest.raises(InputError, match=message):
        load_vehicle(_write(tmp_path, "v.toml", text))


def test_a_changed_base_is_a_changed_vehicle(tmp_path):
    """A case's identity hashes the whole chain: editing the base of an extends file changes
    the scenario's vehicle hash (a vehicle that extends nothing keeps its file's own hash)."""
    from railwear.provenance import file_sha256
    from railwear.scenario import Scenario

    base = _write(tmp_path, "base.toml", _bundled_text())
    child = _write(tmp_path, "child.toml", '[meta]\nextends = "base.toml"\n')
    h1 = Scenario(vehicle=child).input_hashes()["vehicle"]["sha256"]
    assert Scenario(vehicle=base).input_hashes()["vehicle"]["sha256"] == file_sha256(base)
    Path(base).write_text(_bundled_text().replace("value = 1121.0", "value = 1122.0"))
    import os

    os.utime(base, (1, 1))  # a new mtime for the hash cache
    h2 = Scenario(vehicle=child).input_hashes()["vehicle"]["sha256"]
    assert h1 != h2 and Path(child).read_text() == '[meta]\nextends = "base.toml"\n'


def test_calibrating_an_inherited_entry_writes_it_with_its_source():
    """override_parameter_text on a file that extends a base: an entry only the base has is
    written into the file's own section (or a new one) with the base's source and the mark."""
    from importlib import resources

    from railwear.parameter_files import override_parameter_text

    text = (resources.files("railwear") / "data" / "sgnss_y25_guided.toml").read_text()
    inherited = load_vehicle("sgnss_y25_guided").entries
    out = override_parameter_text(text, {"lenoir.link_angle_rad": 0.4,
                                         "axlebox_guide.stiffness_N_per_m": 5.0e7},
                                  calibrated="c.toml", inherited=inherited)
    assert "link_angle_rad = { value = 0.4, source = " in out and "[lenoir]" in out
    assert out.count("[axlebox_guide]") == 1 and "value = 50000000.0" in out
    import tomllib

    assert tomllib.loads(out)["lenoir"]["link_angle_rad"]["calibrated"] == "c.toml"
    with pytest.raises(InputError, match="no entry lenoir.nothing_rad in the file or its base"):
        override_parameter_text(text, {"lenoir.nothing_rad": 1.0}, inherited=inherited)
