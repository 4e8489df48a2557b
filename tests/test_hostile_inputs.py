"""Bad inputs through the command line (issue 9): each gets exit status 2 and a one-line
message naming the field, never a traceback. New options inherit the check by adding a row."""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pytest

from railwear.cli import main
from railwear.profiles.standard import s1002_wheel, uic60e1_rail


@pytest.fixture(scope="module")
def files(tmp_path_factory) -> dict[str, str]:
    d = tmp_path_factory.mktemp("hostile")
    w = s1002_wheel(step_mm=0.2)
    (d / "wheel.txt").write_text("\n".join(f"{a * 1e3:.5f} {b * 1e3:.5f}"
                                           for a, b in zip(w.s, w.f, strict=True)))
    f = w.f.copy()
    f[int(np.argmin(np.abs(w.s - 0.005)))] += 0.005
    (d / "spiked.txt").write_text("\n".join(f"{a * 1e3:.5f} {b * 1e3:.5f}"
                                            for a, b in zip(w.s, f, strict=True)))
    r = uic60e1_rail(step_mm=0.2)
    t = math.atan(1 / 40)
    u, h = r.u * math.cos(t) - r.h * math.sin(t), r.u * math.sin(t) + r.h * math.cos(t)
    (d / "canted.txt").write_text("\n".join(f"{a * 1e3:.5f} {b * 1e3:.5f}"
                                            for a, b in zip(u, h, strict=True)))
    (d / "empty.txt").write_text("")
    huge = f.copy()
    huge[40] = -1.7976931348623157e305  # a damaged number (found by tests/test_fuzz_inputs.py)
    (d / "huge.txt").write_text("\n".join(f"{a * 1e3!r} {b * 1e3!r}"
                                          for a, b in zip(w.s.tolist(), huge.tolist(),
                                                          strict=True)))
    (d / "binary.prw").write_bytes(os.urandom(512) + b"\x00\xff")
    (d / "binary.toml").write_bytes(b"\x00\xff\xfe" + os.urandom(256))
    (d / "folder").mkdir()
    (d / "a_file").write_text("x")
    (d / "empty_study").mkdir()
    # vehicle files (issue 21 item 2)

    veh = (Path(__file__).parent / "data" / "vehicles" / "sgnss_y25_guided_full.toml").read_text()
    (d / "deep.toml").write_text("a = " + "[" * 3000 + "]" * 3000 + "\n")
    (d / "huge.toml").write_text("# padding\n" * 300_000)
    (d / "dir.toml").mkdir()
    os.symlink("/dev/zero", d / "zero.toml")
    (d / "negated.toml").write_text(veh.replace(
        'k_outer = "primary.outer_vertical_stiffness_N_per_m"',
        'k_outer = "-primary.outer_vertical_stiffness_N_per_m"', 1))
    (d / "feather.toml").write_text(veh.replace("value = 1121.0", "value = 1e-300"))
    (d / "tall.toml").write_text(veh.replace("cog_height_m = { value = 1.80",
                                             "cog_height_m = { value = 1800.0"))
    (d / "stiff.toml").write_text(veh.replace("value = 100.0e6", "value = 1e30", 1))
    import re as _re

    (d / "limp.toml").write_text(_re.sub(r"(_vertical_stiffness_N_per_m = \{ value = )[0-9.e]+",
                                         r"\g<1>10.0", veh))
    # rolling-rail track files (issue 20 item 5): a massless rail cannot roll; a pad roll
    # stiffness of a unit slip (kN m/rad written as N m/rad)
    roll = (Path(__file__).resolve().parents[1] / "src" / "railwear" / "data"
            / "track_heavy_rail_roll.toml").read_text()
    (d / "massless_roll.toml").write_text(roll.replace("comoving_mass_ratio = { value = 8.0",
                                                       "comoving_mass_ratio = { value = 0.0"))
    (d / "slack_roll.toml").write_text(roll.replace("stiffness_Nm_per_rad = { value = 5.25e5",
                                                    "stiffness_Nm_per_rad = { value = 525.0"))
    # an axle of 0.01 kg m^2 spin inertia (the range's floor): the dynamic spin's mode would
    # need RK4 steps of 5e-8 s, refused with the way out instead of a run of 1e9 steps
    (d / "flywheel.toml").write_text(
        '[meta]\nextends = "sgnss_y25"\nname = "f"\ndescription = "test"\n[wheelset]\n'
        'spin_inertia_kgm2 = { value = 0.01, source = "test" }\n')
    # a study and a calibration whose vehicle is broken: refused before the first case
    (d / "broken_study.toml").write_text(
        f'[study]\nname = "b"\nevaluator = "simulation"\n[scenario]\nvehicle = '
        f'"{d / "feather.toml"}"\ncurve_length_m = 30.0\n[variables.superelevation_m]\n'
        'min = 0.04\nmax = 0.12\nlevels = 2\n[variables.gauge_m]\nmin = 1.44\n'
        'max = 1.46\nlevels = 2\n')

    cal = Path(__file__).resolve().parents[1] / "examples" / "calibrate_sgnss_y25_guided.toml"
    text = cal.read_text().replace(
            '[[parameter]]\npath = "axlebox_guide.clearance_m"',
            '[[parameter]]\npath = "secondary.side_bearer_preload_N"\nbounds = [20000.0, 9.0e6]\n'
            'range_source = "test"\n\n[[parameter]]\npath = "axlebox_guide.clearance_m"', 1)
    assert "side_bearer_preload_N" in text
    (d / "broken_calibration.toml").write_text(text)
    (d / "bad_bound_calibration.toml").write_text(text.replace("bounds = [20000.0, 9.0e6]",
                                                               "bounds = [20000.0, 9.0e7]"))
    return ({k: str(d / k) for k in ("wheel.txt", "spiked.txt", "canted.txt", "empty.txt",
                                     "huge.txt",
                                    "binary.prw", "binary.toml", "folder", "a_file",
                                    "empty_study", "deep.toml", "huge.toml", "dir.toml",
                                    "zero.toml", "negated.toml", "feather.toml", "tall.toml",
                                    "stiff.toml", "limp.toml", "broken_study.toml",
                                    "broken_calibration.toml", "bad_bound_calibration.toml",
                                    "massless_roll.toml", "slack_roll.toml", "flywheel.toml")}
            | {"dir": str(d)})


CASES = [
    (["simulate", "--radius-m", "-5"], "radius_m"),
    (["simulate", "--speed-kmh", "0"], "speed_kmh"),
    (["simulate", "--superelevation-m", "80"], "superelevation"),
    (["simulate", "--gauge-m", "1440"], "gauge"),
    (["simulate", "--curve-length-m", "1e-6"], "curve_length_m"),
    (["simulate", "--curve-length-m", "12"], "curve_length_m: 12 m is shorter than the vehicle"),
    (["simulate", "--lead-in-m", "10", "--curve-length-m", "40"],
     "lead_in_m: 10 m is shorter than the vehicle needs"),
    (["simulate", "--rail-inclination", "1/20"], "1:N"),
    (["simulate", "--irregularities", "bumpy"], "irregularities"),
    (["simulate", "--creep", "magic"], "creep"),
    (["simulate", "--seed", "-1"], "seed"),
    (["simulate", "--vehicle", "no_such_vehicle"], "vehicle"),
    (["simulate", "--profile-unit", "cm"], "profile_unit"),
    (["simulate", "--profile-outliers", "ignore"], "profile_outliers"),
    (["simulate", "--wheel", "no_such.prw"], "wheel: 'no_such.prw' is neither a standard"),
    (["simulate", "--wheel", "{empty.txt}", "--profile-unit", "mm"], "the profile file is empty"),
    (["simulate", "--wheel", "{empty.txt}"], "the profile file is empty"),
    (["simulate", "--wheel", "{folder}"], "is a directory"),
    (["simulate", "--wheel", "{binary.prw}"], "binary content"),
    (["simulate", "--wheel", "{wheel.txt}"], "--profile-unit mm"),
    (["simulate", "--wheel", "{spiked.txt}", "--profile-unit", "mm"], "spike at 5.00 mm"),
    (["simulate", "--rail", "{canted.txt}", "--profile-unit", "mm"], "already canted"),
    (["curving", "--friction", "sticky"], "friction"),
    (["curving", "--path", "spiral"], "path"),
    (["curving", "--steps", "0"], "steps"),
    (["contact-geometry", "--gauge-mm", "1.435"], "gauge"),
    (["contact-geometry", "--wheel", "{spiked.txt}", "--profile-unit", "mm"], "spike at"),
    (["contact-geometry", "--wheel", "{huge.txt}", "--profile-unit", "mm",
      "--profile-outliers", "smooth"], "point 41: z = -1.79769e+305 m lies more than 1000 m"),
    (["study", "run", "no_such_study.toml", "--out", "{dir}/o1"], "not found"),
    (["study", "run", "{binary.toml}", "--out", "{dir}/o2"], "not valid TOML"),
    (["study", "run", "{folder}", "--out", "{dir}/o3"], "is a folder"),
    (["study", "run", "--problem", "branin", "--out", "{a_file}"], "exists and is not a folder"),
    (["study", "run", "--problem", "branin", "--out", "{dir}/o4", "--workers", "0"],
     "--workers"),
    (["study", "status", "{empty_study}"], "plan.json"),
    (["study", "report", "{empty_study}"], "summary"),
    (["study", "crosscheck", "{empty_study}", "--against", "{empty_study}"], "study.json"),
    (["study", "crosscheck", "{folder}", "--against", "{dir}"], "not a study folder"),
    (["calibrate", "no_such_calibration.toml", "--out", "{dir}/o5"], "not found"),
    (["calibrate", "{binary.toml}", "--out", "{dir}/o6"], "not valid TOML"),
    # vehicle files checked like every other input (issue 21 item 2)
    (["simulate", "--vehicle", "{binary.toml}"], "not UTF-8 text (a binary file?)"),
    (["simulate", "--vehicle", "{deep.toml}"], "nested too deeply"),
    (["simulate", "--vehicle", "{huge.toml}"], "larger than 2 MB"),
    (["simulate", "--vehicle", "{dir.toml}"], "exists but is a directory, not a regular file"),
    (["simulate", "--vehicle", "{zero.toml}"], "exists but is a FIFO or device, not a regular"),
    (["simulate", "--vehicle", "{negated.toml}"], "a force-law parameter is not negative"),
    (["simulate", "--vehicle", "{feather.toml}"], "wheelset_mass_kg: 1e-300 kg is outside"),
    (["simulate", "--vehicle", "{tall.toml}"], "carbody_cog_height_m: 1800 m is outside"),
    (["simulate", "--vehicle", "{stiff.toml}"], "1e+30 N/m is outside the range"),
    (["curving", "--vehicle", "{tall.toml}"], "carbody_cog_height_m: 1800 m is outside"),
    (["simulate", "--track", "{binary.toml}"], "not UTF-8 text (a binary file?)"),
    (["study", "run", "{broken_study.toml}", "--out", "{dir}/o7"],
     "wheelset_mass_kg: 1e-300 kg is outside"),
    (["calibrate", "{broken_calibration.toml}", "--out", "{dir}/o8"],
     "with secondary.side_bearer_preload_N at its upper bound 9e+06: "),
    (["calibrate", "{bad_bound_calibration.toml}", "--out", "{dir}/o9"],
     "parameter[0].bounds[1]: secondary_side_bearer_preload_N: 9e+07 N is outside the range"),
    # issue 21 item 7: every scenario field and command option (argparse errors in one line)
    (["simulate", "--radius-m", "abc"], "argument --radius-m: 'abc' is not a number"),
    (["simulate", "--seed", "1.5"], "argument --seed: '1.5' is not an integer"),
    (["curving", "--tol-n", "0"], "unrecognized arguments: --tol-n"),
    (["bogus-command"], "invalid choice: 'bogus-command'"),
    (["study", "run"], "the following arguments are required: --out"),
    (["simulate", "--friction-coefficient", "0"], "friction_coefficient: 0 is outside"),
    (["simulate", "--friction-coefficient", "1.5"], "friction_coefficient: 1.5 is outside"),
    (["simulate", "--speed-kmh", "nan"], "speed_kmh: expected a finite number"),
    (["simulate", "--transition-length-m", "-1"], "transition_length_m: -1 m is outside"),
    (["simulate", "--lead-in-m", "1e9"], "lead_in_m: 1e+09 m is outside"),
    (["simulate", "--exit-transition-m", "-5"], "exit_transition_m: -5 m is outside"),
    (["simulate", "--straight-gauge-m", "1.2"], "straight_gauge_m: 1.2 m differs from gauge_m"),
    (["simulate", "--superelevation-m", "-0.01"], "superelevation_m: -0.01 m is outside"),
    (["simulate", "--curve-direction", "up"], "curve_direction: 'up' is not one of"),
    (["simulate", "--measured-zone", "half"], "measured_zone: 'half' is not one of"),
    (["simulate", "--track", "no_track"], "track: 'no_track' is neither a bundled track set"),
    (["simulate", "--wheelset-spin", "frozen"], "wheelset_spin: 'frozen' is not one of"),
    (["simulate", "--irregularity-min-wavelength-m", "200"],
     "irregularity_max_wavelength_m: 150 m must exceed irregularity_min_wavelength_m"),
    (["simulate", "--dt-s", "0"], "dt_s: 0 s is outside the allowed range"),
    (["simulate", "--dt-s", "-1e-4"], "dt_s: -0.0001 s is outside the allowed range"),
    (["simulate", "--rail", "no_rail.csv"], "rail: 'no_rail.csv' is neither a standard"),
    (["curving", "--radius-m", "10"], "radius_m: 10 m is outside the allowed range"),
    (["contact-geometry", "--y-mm", "a:b:c"], "--y-mm: 'a:b:c' is not a range"),
    (["contact-geometry", "--y-mm", "-100:100:1"], "flangeway play"),
    (["contact-geometry", "--gap-tol-mm", "5"], "--gap-tol-mm: 5 mm is outside"),
    (["conicity", "--gauge-mm", "2000"], "--gauge-mm: 2000 mm is outside"),
    (["study", "run", "--problem", "nope", "--out", "{dir}/o10"],
     "--problem: 'nope' is not one of"),
    (["study", "status", "{dir}/no_such_folder"], "no plan.json (not a study folder"),
    (["study", "report", "{dir}/no_such_folder"], "no summary.json"),
    (["simulate", "--irregularities", "{folder}"], "exists but is a directory"),
    (["simulate", "--vehicle", "{empty.txt}"], "missing parameter(s) carbody_mass_kg"),
    (["simulate", "--track", "{dir.toml}"], "exists but is a directory"),
    (["simulate", "--track", "{negated.toml}"], "missing parameter(s) fastener_lateral"),
    (["simulate", "--track", "{massless_roll.toml}"],
     "rail_roll_stiffness_Nm_per_rad needs a rail with mass (rail_comoving_mass_ratio > 0)"),
    (["simulate", "--track", "{slack_roll.toml}"],
     "rail_roll_stiffness_Nm_per_rad: 525 is outside the allowed range [10000, 1e+08]"),
    (["simulate", "--contact-yaw", "exact"], "contact_yaw: 'exact' is not one of"),
    (["simulate", "--vehicle", "{flywheel.toml}", "--track", "track_heavy_rail"],
     "wheelset_spin: the dynamic spin's mode"),
    (["simulate", "--track", "track_heavy_rail", "--dt-s", "0.0007", "--curve-length-m", "30"],
     "dt_s: 0.0007 s is beyond RK4's stability limit on the dynamic spin's mode"),
    (["simulate", "--curve-length-m", "inf"], "curve_length_m: expected a finite number"),
    (["simulate", "--gauge-m", "nan"], "gauge_m: expected a finite number"),
    (["simulate", "--radius-m", "-inf"], "radius_m: -inf m is outside the allowed range"),
    (["simulate", "--speed-kmh", "500"], "speed_kmh: 500 km/h is outside"),
    (["simulate", "--irregularity-max-wavelength-m", "1e6"],
     "irregularity_max_wavelength_m: 1e+06 m is outside the allowed range [0.1, 1000] m"),
    (["contact-geometry", "--rail-inclination", "1:0"], "rail_inclination N (of 1:N): 0 is"),
    (["curving", "--steps", "-3"], "steps: -3 must be >= 1"),
    (["simulate", "--wear-zone-rule", "rail_region", "--wear-zone-boundary", "0.01"],
     "wear_zone_boundary: 0.01 rad is outside the allowed range [0.05, 1.2] rad"),
    (["simulate", "--vehicle", "{limp.toml}"],
     "static preload: a nested spring set cannot carry its static load"),
    (["simulate", "--wear-zone-rule", "wheel"], "wear_zone_rule: 'wheel' is not one of"),
    (["simulate", "--wear-zone-rule", "wheel_coordinate", "--wear-zone-boundary", "26"],
     "wear_zone_boundary: 26 m is outside the allowed range"),
]


@pytest.mark.parametrize("argv, message", CASES, ids=[" ".join(c[0][:3]) for c in CASES])
def test_bad_input_is_a_one_line_error(files, capsys, argv, message):
    for k, v in files.items():
        argv = [a.replace("{" + k + "}", v) for a in argv]
    code = main(argv)
    out, err = capsys.readouterr()
    assert code == 2, (argv, out, err)
    assert message in err, (argv, err)
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err
