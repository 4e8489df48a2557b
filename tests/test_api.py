"""The Python entry points a notebook user finds at the top level, the DataFrame conversions and
the example that shows them (run in its quick mode)."""

from __future__ import annotations

import csv
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import railwear

ROOT = Path(__file__).resolve().parents[1]


def test_top_level_names_are_the_real_objects():
    from railwear.dynamics.curving import steady_curving
    from railwear.dynamics.simulate import SimulationResult, simulate
    from railwear.scenario import Scenario
    from railwear.study.pipeline import load_summary, read_summary, run_study
    from railwear.study.records import StudySummary
    from railwear.study.studyfile import load_study

    assert railwear.Scenario is Scenario and railwear.simulate is simulate
    assert railwear.SimulationResult is SimulationResult
    assert railwear.steady_curving is steady_curving
    assert railwear.load_study is load_study and railwear.run_study is run_study
    assert railwear.read_summary is read_summary
    assert railwear.load_summary is load_summary and railwear.StudySummary is StudySummary
    assert set(railwear.__all__) <= set(dir(railwear))
    with pytest.raises(AttributeError, match="no attribute 'simulat'"):
        railwear.simulat  # noqa: B018


def test_import_railwear_stays_light():
    """``import railwear`` loads none of the compiled physics until a name is used."""
    code = ("import sys, railwear; heavy = [m for m in sys.modules if m.startswith("
            "('railwear.dynamics', 'railwear.contact', 'numba'))]; print(len(heavy))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "0"


def test_simulation_histories_and_dataframe():
    r = railwear.simulate(railwear.Scenario(creep="polach", curve_length_m=20.0),
                          max_time_s=0.4)
    cols = r.histories()
    n = r.t_s.size
    assert all(v.shape == (n,) for v in cols.values())
    np.testing.assert_array_equal(cols["Y_w0_right_N"], r.Y_N[:, 0, 1])
    np.testing.assert_array_equal(cols["psi_w3_rad"], r.angle_of_attack_rad[:, 3])
    np.testing.assert_array_equal(cols["patch4_normal_N"], r.patches["normal_N"][:, 4])
    df = r.to_dataframe()
    assert list(df.columns) == list(cols) and len(df) == n
    np.testing.assert_array_equal(df["x_m"].to_numpy(), r.x_m)


def test_case_table_joins_plan_and_store(tmp_path):
    spec = railwear.load_study(ROOT / "examples" / "branin.toml", quick=True)
    railwear.run_study(spec, tmp_path / "s", workers=1)
    rows = railwear.case_table(tmp_path / "s")
    plan = __import__("json").loads((tmp_path / "s" / "plan.json").read_text())
    assert [r["key"] for r in rows] == [e["key"] for e in plan]
    assert all(r["status"] == "done" and r["railwear_version"] == railwear.__version__
               for r in rows)
    assert all("wear_number_N" in r and "superelevation_m" in r for r in rows)
    df = railwear.cases_dataframe(tmp_path / "s")
    assert len(df) == len(rows) and {"role", "level", "wear_number_N"} <= set(df.columns)


def test_python_api_example_runs_in_quick_mode(tmp_path):
    out = subprocess.run([sys.executable, str(ROOT / "examples" / "python_api.py"), "--quick",
                          "--out", str(tmp_path)], capture_output=True, text=True,
                         timeout=600, check=True)
    assert "total wear number" in out.stdout
    assert (tmp_path / "simulation.png").stat().st_size > 10_000
    with open(tmp_path / "history.csv") as fh:
        header = next(csv.reader(fh))
    assert {"t_s", "x_m", "y_w0_m", "Y_w0_right_N"} <= set(header)
    with open(tmp_path / "branin_cases.csv") as fh:
        assert sum(1 for _ in fh) > 100


def _run_example(name: str, out: Path) -> str:
    res = subprocess.run([sys.executable, str(ROOT / "examples" / name), "--quick", "--out",
                          str(out)], capture_output=True, text=True, timeout=600, check=True)
    return res.stdout


def test_contact_geometry_example_runs_in_quick_mode(tmp_path):
    """Tabulated benchmark profiles: the equivalent conicity it prints is a tread conicity
    (0.05-0.5) and the figure and the table are written."""
    out = _run_example("contact_geometry.py", tmp_path)
    tan = float(out.split("equivalent conicity at")[1].split(":")[1].split(";")[0])
    assert 0.05 < tan < 0.5
    assert (tmp_path / "contact_geometry.png").stat().st_size > 10_000
    with open(tmp_path / "contact_geometry.csv") as fh:
        assert sum(1 for _ in fh) > 30


def test_safety_example_runs_in_quick_mode(tmp_path):
    """examples/safety_like_for_like.py (docs/vehicle-track.md 13.8): per wheelset maxima on
    ideal and irregular track; the irregularities raise (sum Y)_2m, and most of the sum-Y
    variance inside the curve lies in 1-3 Hz, the carbody's lateral mode."""
    import json

    out = _run_example("safety_like_for_like.py", tmp_path)
    res = json.loads(out.strip().splitlines()[-1])
    assert res == json.loads((tmp_path / "safety.json").read_text())
    assert max(res["erri-low"]["max_sum_Y_2m_kN"]) > max(res["none"]["max_sum_Y_2m_kN"])
    assert min(res["erri-low"]["sum_Y_variance_share_1_3_Hz"]) > 0.5
    assert len(res["none"]["max_Y_over_Q_per_wheelset"]) == 4


def test_creep_curves_example_runs_in_quick_mode(tmp_path):
    """Every model's largest difference from FaStrip is printed and stays within 10 % of
    mu Fn on the tread patch (FASTSIM and Polach within 5-6 % of exact theory there)."""
    out = _run_example("creep_curves.py", tmp_path)
    devs = [float(line.split(":")[-1].split("%")[0]) for line in out.splitlines()
            if "largest difference" in line]
    assert len(devs) == 3 and all(0.0 < d < 10.0 for d in devs)
    assert (tmp_path / "creep_curves.png").stat().st_size > 10_000


def test_csv_study_example_finds_the_known_minimum(tmp_path):
    """The imported 'other simulator' is Branin: the study's optimum is one of its three
    minima (0.398) within 5 % on 11 x 11 imported layouts, and the report is written."""
    out = _run_example("csv_study.py", tmp_path)
    wear = float(out.split("wear number")[1].split("(")[0])
    assert wear == pytest.approx(0.3979, rel=0.05)
    assert (tmp_path / "study" / "report" / "index.html").is_file()


def test_the_own_curve_example_runs_with_its_sample_profile():
    """examples/my_curve.toml (600 m, 70 km/h) with examples/profiles/s1002_sample.csv, the
    two-column sample whose header documents the format: the file is S1002 at its points
    (to the 6 decimals it is written with), the scenario resolves the profile against its own
    folder and runs (0.3 s here; the whole run: docs/examples.md)."""
    import numpy as np

    from railwear.dynamics.simulate import simulate
    from railwear.profiles.loaders import load_two_column
    from railwear.profiles.standard import s1002_wheel
    from railwear.scenario import Scenario

    csv = ROOT / "examples" / "profiles" / "s1002_sample.csv"
    sample = load_two_column(csv, "wheel", "mm")
    ref = s1002_wheel()
    np.testing.assert_allclose(sample.f, np.interp(sample.s, ref.s, ref.f), atol=1e-9)
    assert sample.s.min() == pytest.approx(-0.070) and sample.s.max() == pytest.approx(0.060)
    s = Scenario.from_toml(ROOT / "examples" / "my_curve.toml")
    assert s.radius_m == 600.0 and s.wheel == str(csv.parent / "s1002_sample.csv")
    r = simulate(s, max_time_s=0.3)
    assert not r.derailed and r.summary()["inputs"]["files"]["wheel"]["path"] == s.wheel
