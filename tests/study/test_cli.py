"""The command line: run / status / report, error messages, and resuming a killed sweep."""

from __future__ import annotations

import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from railwear.cli import main

from .test_pipeline import stable
from .test_studyfile import MINIMAL

_SCRIPT = Path(sys.executable).with_name("railwear")
#: the installed ``railwear`` command (the module's entry point when run from a bare source tree)
RAILWEAR = [str(_SCRIPT)] if _SCRIPT.is_file() else [sys.executable, "-m", "railwear.cli"]

#: 6 x 6 x 2 levels + 2 validation cases, 0.05 s per case: slow enough to be killed mid-sweep.
RESUME_STUDY = MINIMAL.replace("levels = 3", "levels = 6") + """
[factors]
rail_inclination = ["1:40", "1:20"]
[evaluator]
delay_s = 0.05
factor_offset_N = { "1:20" = 5.0 }
[[validation]]
case = { superelevation_m = 0.061, gauge_m = 1.451, rail_inclination = "1:40" }
[[validation]]
case = { superelevation_m = 0.093, gauge_m = 1.447, rail_inclination = "1:20" }
"""


def _rows(folder: Path) -> dict[str, tuple]:
    db = folder / "cases.sqlite"
    if not db.is_file():
        return {}
    con = sqlite3.connect(db, timeout=30)
    try:
        return {r[0]: r[1:] for r in con.execute(
            "SELECT key, status, run_id, finished_utc, responses_json FROM cases")}
    except sqlite3.OperationalError:  # table not created yet
        return {}
    finally:
        con.close()


def _wait_rows(folder: Path, n: int, proc: subprocess.Popen, timeout: float = 120.0) -> None:
    t0 = time.time()
    while len(_rows(folder)) < n:
        assert proc.poll() is None, "the run ended before it could be interrupted"
        assert time.time() - t0 < timeout, "no progress"
        time.sleep(0.05)


def _killpg(proc: subprocess.Popen) -> None:
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass


def _run(args: list[str], **kw) -> subprocess.CompletedProcess:
    return subprocess.run(RAILWEAR + args, capture_output=True, text=True, timeout=300, **kw)


def test_killed_sweep_resumes_without_recomputing(tmp_path):
    """SIGKILL (no clean-up at all) then SIGTERM (clean stop, exit 130) mid-sweep; the third
    run computes exactly the missing cases, never a finished one, and ends with the summary of
    an uninterrupted run."""
    study = tmp_path / "study.toml"
    study.write_text(RESUME_STUDY)
    ref = _run(["study", "run", str(study), "--out", str(tmp_path / "ref"), "--workers", "2",
                "--no-progress"])
    assert ref.returncode == 0, ref.stderr
    out = tmp_path / "run"
    cmd = RAILWEAR + ["study", "run", str(study), "--out", str(out), "--workers", "2",
                      "--no-progress"]
    p1 = subprocess.Popen(cmd, start_new_session=True, stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE)
    try:
        _wait_rows(out, 15, p1)
        os.killpg(p1.pid, signal.SIGKILL)
        p1.wait(timeout=30)
    finally:
        _killpg(p1)
    snap1 = _rows(out)
    assert 15 <= len(snap1) < 74  # killed mid-sweep

    p2 = subprocess.Popen(cmd, start_new_session=True, stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE, text=True)
    try:
        _wait_rows(out, len(snap1) + 10, p2)
        p2.send_signal(signal.SIGTERM)
        _, err2 = p2.communicate(timeout=60)
    finally:
        _killpg(p2)
    assert p2.returncode == 130, err2
    assert "interrupted; finished cases are stored" in err2
    snap2 = _rows(out)
    assert len(snap2) < 74
    assert all(snap2[k] == v for k, v in snap1.items())  # nothing recomputed or rewritten

    st = _run(["study", "status", str(out), "--json"])
    counts = json.loads(st.stdout)
    assert set(counts) == {"done", "failed", "pending", "stale"} and counts["stale"] == 0
    assert counts["done"] == len(snap2) and counts["pending"] > 0

    p3 = _run(["study", "run", str(study), "--out", str(out), "--workers", "2",
               "--no-progress"])
    assert p3.returncode == 0, p3.stderr
    final = _rows(out)
    assert all(final[k] == v for k, v in snap2.items())
    con = sqlite3.connect(out / "cases.sqlite")
    runs = con.execute("SELECT run_id, n_computed FROM runs ORDER BY started_utc").fetchall()
    con.close()
    assert len(runs) == 3
    assert runs[-1][1] == len(final) - len(snap2)  # only the missing cases were computed
    a = json.loads((tmp_path / "ref" / "summary.json").read_text())
    b = json.loads((out / "summary.json").read_text())
    assert stable(a) == stable(b)
    assert b["n_cases"] == len(final) == 76  # 72 + 2 validation + 2 re-simulated optima


def test_branin_problem_end_to_end_and_report(tmp_path):
    out = tmp_path / "b"
    r = _run(["study", "run", "--problem", "branin", "--quick", "--out", str(out),
              "--workers", "1", "--no-progress"])
    assert r.returncode == 0, r.stderr
    assert "optimum (1:40)" in r.stdout
    s = json.loads((out / "summary.json").read_text())
    assert s["n_failed"] == 0 and s["optimum"]["level"] == "1:40"
    r = _run(["study", "report", str(out)])
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == f"report written to {out / 'report' / 'index.html'}"
    r = _run(["study", "status", str(out)])
    assert r.returncode == 0 and "0 failed, 0 pending" in r.stdout


@pytest.mark.parametrize("args, message", [
    (["study", "run", "--out", "X"],
     "railwear study: error: study run: give either a study file or --problem NAME"),
    (["study", "run", "--problem", "rosenbrock", "--out", "X"],
     "railwear study: error: --problem: 'rosenbrock' is not one of 'branin', "
     "'branin-constrained'"),
    (["study", "run", "--problem", "branin", "--out", "X", "--workers", "0"],
     "railwear study: error: --workers: 0 is outside the allowed range [1, inf)"),
    (["study", "status", "no-such-dir"],
     "railwear study: error: study folder 'no-such-dir': no plan.json"),
    (["study", "report", "no-such-dir"],
     "railwear study: error: study folder 'no-such-dir': no summary.json"),
])
def test_cli_errors_are_one_line(args, message, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.strip() == err.strip().splitlines()[0]
    assert err.startswith(message)


def test_malformed_study_file_on_the_command_line(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text(MINIMAL.replace("min = 1.440\nmax = 1.460", "min = 1.460\nmax = 1.440"))
    assert main(["study", "run", str(bad), "--out", str(tmp_path / "o")]) == 2
    assert capsys.readouterr().err.strip() == (
        "railwear study: error: variables.gauge_m: min 1.46 must be below max 1.44")
