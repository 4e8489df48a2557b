"""Bad inputs through the command line (issue 9): each gets exit status 2 and a one-line
message naming the field, never a traceback. New options inherit the check by adding a row."""

from __future__ import annotations

import math
import os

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
    (d / "binary.prw").write_bytes(os.urandom(512) + b"\x00\xff")
    (d / "binary.toml").write_bytes(b"\x00\xff\xfe" + os.urandom(256))
    (d / "folder").mkdir()
    (d / "a_file").write_text("x")
    (d / "empty_study").mkdir()
    return {k: str(d / k) for k in ("wheel.txt", "spiked.txt", "canted.txt", "empty.txt",
                                    "binary.prw", "binary.toml", "folder", "a_file",
                                    "empty_study")} | {"dir": str(d)}


CASES = [
    (["simulate", "--radius-m", "-5"], "radius_m"),
    (["simulate", "--speed-kmh", "0"], "speed_kmh"),
    (["simulate", "--superelevation-m", "80"], "superelevation"),
    (["simulate", "--gauge-m", "1440"], "gauge"),
    (["simulate", "--curve-length-m", "1e-6"], "curve_length_m"),
    (["simulate", "--curve-length-m", "12"], "curve_length_m: 12 m is shorter than the vehicle"),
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
