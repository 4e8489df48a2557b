"""`railwear contact-geometry` and `railwear conicity`: JSON interface and bad-input messages."""

from __future__ import annotations

import json
import math

import pytest

from railwear.cli import main


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_contact_geometry_json_interface(capsys, tmp_path):
    png = tmp_path / "cg.png"
    code, out, _ = run(capsys, "contact-geometry", "--wheel", "S1002", "--rail", "UIC60E1",
                       "--gauge-mm", "1435", "--rail-inclination", "1:40", "--y-mm", "0:10:0.5",
                       "--plot", str(png), "--json")
    assert code == 0
    doc = json.loads(out)
    assert set(doc) == {"inputs", "rows"}
    assert len(doc["rows"]) == 21
    row0 = doc["rows"][0]
    assert row0["y_mm"] == 0.0 and row0["delta_r_mm"] == pytest.approx(0.0, abs=1e-6)
    for key in ("y_mm", "roll_rad", "delta_r_mm", "left", "right"):
        assert key in row0
    c = row0["left"][0]
    for key in ("wheel_s_mm", "rail_y_mm", "contact_angle_rad", "rolling_radius_mm",
                "curvatures_per_m"):
        assert key in c
    # nominal contact near the taping line, gauge side of the inclined rail top (negative y)
    assert -5.0 < c["wheel_s_mm"] < 8.0 and c["rail_y_mm"] < 0.0
    assert c["rolling_radius_mm"] == pytest.approx(460.0, abs=0.5)
    # at y = 10 mm the left flange is in contact: contact angle above 40 deg
    assert max(cc["contact_angle_rad"] for cc in doc["rows"][-1]["left"]) > math.radians(40)
    assert png.stat().st_size > 10_000
    assert doc["inputs"]["rail_top_y_mm"][0] == pytest.approx(760.53, abs=0.01)


def test_contact_geometry_negative_range_and_yaw(capsys):
    code, out, _ = run(capsys, "contact-geometry", "--y-mm", "-3:3:3", "--yaw-mrad-per-mm",
                       "0.5", "--json")
    assert code == 0
    rows = json.loads(out)["rows"]
    assert [r["y_mm"] for r in rows] == [-3.0, 0.0, 3.0]
    assert rows[0]["delta_r_mm"] == pytest.approx(-rows[2]["delta_r_mm"], abs=1e-6)


def test_conicity_text_and_json(capsys):
    code, out, _ = run(capsys, "conicity", "--amplitude-mm", "1:6:1", "--json")
    assert code == 0
    doc = json.loads(out)
    tg = doc["tan_gamma_e"]
    assert len(tg) == 6 and all(t is not None and 0.05 < t < 0.6 for t in tg)
    code, out, _ = run(capsys, "conicity", "--amplitude-mm", "3")
    assert code == 0 and "tan_gamma_e" in out


@pytest.mark.parametrize("argv, message", [
    (["contact-geometry", "--gauge-mm", "1.435"], "--gauge-mm: 1.435 mm is outside the allowed "
                                                  "range [1000, 1700] mm"),
    (["contact-geometry", "--rail-inclination", "1/40"], "not of the form '1:N'"),
    (["contact-geometry", "--y-mm", "0:abc"], "--y-mm: '0:abc' is not a range"),
    (["contact-geometry", "--y-mm", "5:0:1"], "end 0 mm is below start 5 mm"),
    (["contact-geometry", "--y-mm", "0:30:1"], "must stay below"),
    (["contact-geometry", "--wheel", "nofile.prw"], "is neither a known profile"),
    (["contact-geometry", "--wheel-radius-mm", "0.46"], "--wheel-radius-mm: 0.46 mm"),
    (["contact-geometry", "--gauge-mm", "1400"], "too narrow for this wheelset"),
    (["conicity", "--amplitude-mm", "0:2:1"], "--amplitude-mm"),
])
def test_bad_inputs_give_one_line_errors(capsys, argv, message):
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert message in err
    assert "Traceback" not in err and err.count("\n") == 1


def test_wheel_file_given_as_rail_is_rejected(capsys, reference_dir):
    wheel_file = str(reference_dir / "profiles" / "MBench_S1002_v3.prw")
    code, _, err = run(capsys, "contact-geometry", "--rail", wheel_file)
    assert code == 2 and "MBench_S1002_v3.prw" in err
