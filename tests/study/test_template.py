"""`railwear study init` (issue 22 item 4): a study file for someone else's curve."""

from __future__ import annotations

import pytest

from railwear.cli import main
from railwear.study.studyfile import load_study
from railwear.study.template import cant_range_m, equilibrium_cant_m, study_template


def test_the_template_follows_the_curve(tmp_path):
    """600 m at 70 km/h: S_e = 11.8 x 70^2 / 600 = 96.37 mm; the cant range is S_e +- 40 mm
    (0.056-0.136 m), the file loads as a study of that curve, quick too, and has no published
    values (no [[validation]] or [[comparison]])."""
    assert equilibrium_cant_m(600.0, 70.0) == pytest.approx(0.0963667, rel=1e-6)
    assert cant_range_m(600.0, 70.0) == (0.056, 0.136)
    f = tmp_path / "mine.toml"
    assert main(["study", "init", "--radius-m", "600", "--speed-kmh", "70", "--out",
                 str(f)]) == 0
    spec = load_study(f)
    assert spec.scenario["radius_m"] == 600.0 and spec.scenario["speed_kmh"] == 70.0
    var = {v.name: v for v in spec.variables}
    assert var["superelevation_m"].lo < equilibrium_cant_m(600, 70) < var["superelevation_m"].hi
    assert not spec.validation and not spec.comparison
    text = f.read_text()
    assert "\n[[validation]]" not in text and "\n[[comparison]]" not in text
    assert "Table" not in text and "128" not in text
    quick = load_study(f, quick=True)
    assert quick.scenario["curve_length_m"] == 200.0


def test_the_cant_range_stays_within_the_standards_bound():
    """A fast tight curve (S_e 566 mm) is clipped to [120, 160] mm and says so; a slow wide
    one starts at zero cant."""
    assert cant_range_m(300.0, 120.0) == (0.12, 0.16)
    assert "NOTE: the equilibrium cant 566.4 mm lies outside" in study_template(300.0, 120.0)
    assert cant_range_m(3000.0, 40.0) == (0.0, 0.046)


@pytest.mark.parametrize("argv, message", [
    (["--radius-m", "-5", "--speed-kmh", "70"], "radius_m: -5 m is outside"),
    (["--radius-m", "600", "--speed-kmh", "900"], "speed_kmh: 900 km/h is outside"),
    (["--radius-m", "20", "--speed-kmh", "40"], "radius_m: 20 m is outside"),
    (["--radius-m", "600", "--speed-kmh", "70", "--vehicle", "nope"], "vehicle"),
    (["--radius-m", "600", "--speed-kmh", "70", "--name", "a b"], "name: 'a b'"),
])
def test_bad_init_inputs_are_one_line_errors(tmp_path, capsys, argv, message):
    assert main(["study", "init", *argv, "--out", str(tmp_path / "s.toml")]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "s.toml").exists()


def test_init_does_not_overwrite(tmp_path, capsys):
    f = tmp_path / "s.toml"
    f.write_text("mine")
    assert main(["study", "init", "--radius-m", "600", "--speed-kmh", "70", "--out",
                 str(f)]) == 2
    assert "exists" in capsys.readouterr().err and f.read_text() == "mine"
