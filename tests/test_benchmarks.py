"""The benchmark scripts run and end with their JSON line (their figures are measured, not
asserted: speed targets live in benchmarks/, not in timed tests)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_rhs_profile_benchmark_runs():
    out = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "bench_rhs_profile.py"),
                          "--quick"], capture_output=True, text=True, timeout=600, check=True)
    res = json.loads(out.stdout.strip().splitlines()[-1])
    for name in ("polach", "fastsim", "fastrip"):
        parts = (res["lookups_per_rhs_us"], res[f"creep_{name}_per_rhs_us"],
                 res[f"rest_{name}_us"])
        assert all(p > 0 for p in parts[:2]), res
        assert res[f"rhs_{name}_us"] > 0 and res[f"rk4_step_{name}_us"] > 0
    assert res["stiffest_modes"] and res["rk4_stable_dt_s"] > 0


@pytest.mark.parametrize("path", sorted((ROOT / "benchmarks").glob("bench_*.py")),
                         ids=lambda p: p.name)
def test_every_benchmark_imports(path):
    """`make bench` runs every benchmark; each at least loads against today's API (a removed
    name, as bench_study's simulator_available once was, fails here instead of there)."""
    import runpy

    runpy.run_path(str(path), run_name="benchmark_import_check")


def test_fidelity_speed_benchmark_runs_quick():
    """bench_fidelity_speed's quick mode (the normal track on a 100 m curve): both models run
    and their figures and differences come out finite (the acceptance itself is asserted in
    tests/dynamics/test_quasi_static.py and measured on 1 km by the benchmark)."""
    out = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "bench_fidelity_speed.py"),
                          "--quick", "--only", "normal"], capture_output=True, text=True,
                         timeout=900, check=True)
    res = json.loads(out.stdout.strip().splitlines()[-1])
    (row,) = res["rows"]
    assert row["scenario"] == "normal" and res["track"] == "track_heavy_rail"
    assert res["spin"] == "dynamic"  # the fast engine's spin since 2026-12-25
    for k in ("total", "max_Y_over_Q", "max_sum_Y_2m_kN", "max_Q_kN", "real_time_factor"):
        assert row["reference"][k] > 0 and row["fast"][k] > 0, k
    assert row["dt_fast_s"] > row["dt_reference_s"]
