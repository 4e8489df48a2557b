"""Study integrity (issue 9): content-keyed cases, the folder lock, damaged stores, interrupts
that never record a fake failure, no-optimum exit status, data-only histories."""

from __future__ import annotations

import json
import os
import pickle
import shutil
import signal
import sqlite3
import subprocess
import time
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

from railwear.cli import main
from railwear.errors import InputError
from railwear.study.history import history_to_bytes, read_history
from railwear.study.store import CaseStore

from .test_cli import RAILWEAR, _rows, _wait_rows
from .test_studyfile import MINIMAL

BUNDLED_VEHICLE = Path(str(resources.files("railwear") / "data" / "sgnss_y25.toml"))


def _study(tmp_path: Path, extra: str = "") -> Path:
    veh = tmp_path / "vehicle.toml"
    if not veh.exists():
        shutil.copy(BUNDLED_VEHICLE, veh)
    p = tmp_path / "study.toml"
    p.write_text(MINIMAL + '\n[scenario]\nvehicle = "vehicle.toml"\n' + extra)
    return p


def test_an_edited_input_file_is_a_new_case(tmp_path, capsys):
    """Halving the carbody mass in the study's vehicle file (same path) makes every case new:
    `study status` reports the planned cases as stale before the rerun, and the rerun computes
    all of them again instead of reporting the old optimum (railwear 0.1 keyed by the path and
    computed 0 cases)."""
    study = _study(tmp_path)
    out = tmp_path / "out"
    assert main(["study", "run", str(study), "--out", str(out), "--workers", "1",
                 "--no-progress"]) == 0
    n = len(_rows(out))
    assert n == 10  # 3 x 3 samples and the re-simulated optimum
    assert main(["study", "status", str(out), "--json"]) == 0
    assert json.loads(capsys.readouterr().out.splitlines()[-1])["stale"] == 0
    veh = tmp_path / "vehicle.toml"
    veh.write_text(veh.read_text().replace("value = 70000.0", "value = 35000.0", 1))
    assert main(["study", "status", str(out)]) == 0
    text = capsys.readouterr().out
    assert f"{n} planned cases no longer match their input files" in text
    assert "vehicle (" in text
    assert main(["study", "run", str(study), "--out", str(out), "--workers", "1",
                 "--no-progress"]) == 0
    with CaseStore(out, readonly=True) as store:
        assert store.runs()[-1]["n_computed"] == n
    assert len(_rows(out)) == 2 * n


def test_a_second_run_on_a_folder_is_refused(tmp_path):
    with CaseStore(tmp_path / "f", lock=True):
        with pytest.raises(InputError, match=r"is in use by pid \d+ on .* since"):
            CaseStore(tmp_path / "f", lock=True)
    # released with the first store
    with CaseStore(tmp_path / "f", lock=True):
        pass


def test_a_damaged_store_is_a_one_line_error_and_nothing_is_rewritten(tmp_path, capsys):
    study = _study(tmp_path)
    out = tmp_path / "out"
    assert main(["study", "run", str(study), "--out", str(out), "--workers", "1",
                 "--no-progress"]) == 0
    capsys.readouterr()
    plan_before = (out / "plan.json").read_bytes()
    study_json = (out / "study.json").read_bytes()
    for f in out.glob("cases.sqlite*"):
        f.unlink()
    (out / "cases.sqlite").write_bytes(b"SQLite format 3\x00" + os.urandom(4096))
    for argv in (["study", "run", str(study), "--out", str(out), "--no-progress"],
                 ["study", "status", str(out)], ["study", "report", str(out)]):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert "cases.sqlite is damaged or not a case store" in err and "Traceback" not in err
    assert (out / "plan.json").read_bytes() == plan_before
    assert (out / "study.json").read_bytes() == study_json


def test_status_and_report_only_read(tmp_path, capsys):
    study = _study(tmp_path)
    out = tmp_path / "out"
    assert main(["study", "run", str(study), "--out", str(out), "--workers", "1",
                 "--no-progress"]) == 0
    before = {p.name: p.stat().st_mtime_ns for p in out.iterdir() if p.is_file()}
    assert main(["study", "status", str(out)]) == 0
    after = {p.name: p.stat().st_mtime_ns for p in out.iterdir() if p.is_file()}
    assert before == after


def test_out_naming_a_file_and_a_binary_study_file(tmp_path, capsys):
    study = _study(tmp_path)
    f = tmp_path / "a_file"
    f.write_text("x")
    assert main(["study", "run", str(study), "--out", str(f)]) == 2
    assert "exists and is not a folder" in capsys.readouterr().err
    b = tmp_path / "binary.toml"
    b.write_bytes(os.urandom(256) + b"\xff\xfe")
    assert main(["study", "run", str(b), "--out", str(tmp_path / "o")]) == 2
    assert "not valid TOML" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_a_study_whose_cases_all_fail_exits_non_zero(tmp_path, capsys):
    study = _study(tmp_path, "[evaluator]\nfail_cases = [{}]\n")
    code = main(["study", "run", str(study), "--out", str(tmp_path / "o"), "--workers", "1",
                 "--no-progress"])
    assert code == 1
    err = capsys.readouterr().err
    assert "no optimum: 9 of 9 cases failed" in err


def test_unreachable_scheduler_is_refused_before_writing(tmp_path, capsys):
    study = _study(tmp_path)
    out = tmp_path / "o"
    t0 = time.time()
    assert main(["study", "run", str(study), "--out", str(out),
                 "--scheduler", "tcp://127.0.0.1:9"]) == 2
    assert time.time() - t0 < 40
    assert "no Dask scheduler answers" in capsys.readouterr().err
    assert not out.exists()


def test_histories_are_data_only(tmp_path, capsys):
    """A history round-trips through .npz; a pickle planted in a study folder (here one that
    would create a file when unpickled) is refused by `study report`, never opened."""
    hist = {"x_m": np.linspace(0, 1, 5), "patches": {"normal_N": np.ones((5, 8))},
            "measured_m": (0.0, 1.0), "outer_side": "right", "friction_coefficient": 0.35}
    p = tmp_path / "h.npz"
    p.write_bytes(history_to_bytes(hist))
    back = read_history(p)
    assert back["outer_side"] == "right" and back["measured_m"] == (0.0, 1.0)
    np.testing.assert_array_equal(back["patches"]["normal_N"], np.ones((5, 8)))
    with pytest.raises(TypeError):
        history_to_bytes({"x": np.array([object()])})

    study = _study(tmp_path)
    out = tmp_path / "out"
    assert main(["study", "run", str(study), "--out", str(out), "--workers", "1",
                 "--no-progress"]) == 0
    marker = tmp_path / "pwned"

    class Evil:
        def __reduce__(self):
            return (Path.touch, (marker,))

    (out / "history").mkdir(exist_ok=True)
    (out / "history" / "planted.pkl").write_bytes(pickle.dumps(Evil()))
    summary = json.loads((out / "summary.json").read_text())
    summary["optimum"]["history_file"] = "history/planted.pkl"
    (out / "summary.json").write_text(json.dumps(summary))
    capsys.readouterr()
    assert main(["study", "report", str(out)]) == 0
    err = capsys.readouterr().err
    assert "can carry code and is not opened" in err
    assert not marker.exists()
    with pytest.raises(InputError, match="can carry code"):
        read_history(out / "history" / "planted.pkl")


SIM_STUDY = """
[study]
name = "sim"
evaluator = "simulation"
[variables.superelevation_m]
min = 0.060
max = 0.100
levels = 3
[variables.gauge_m]
min = 1.440
max = 1.450
levels = 2
[scenario]
creep = "fast"
curve_length_m = 60.0
lead_in_m = 30.0
transition_length_m = 40.0
irregularities = "none"
[optimisation]
line_points = 3
swarms = 1
n_gen = 5
bruteforce_points_2d = 21
"""


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_interrupting_a_serial_sweep_records_no_failure(tmp_path, sig):
    """`--workers 1` runs the (numba-compiled) simulation in the coordinating process; a signal
    there surfaced as SystemError and was recorded as a failed case, and the run went on and
    exited 0. Now: exit 130, the finished cases kept, no failed row, and a resume completes."""
    study = tmp_path / "sim.toml"
    study.write_text(SIM_STUDY)
    out = tmp_path / "out"
    proc = subprocess.Popen(RAILWEAR + ["study", "run", str(study), "--out", str(out),
                                        "--workers", "1", "--no-progress"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        _wait_rows(out, 1, proc, timeout=300)
        time.sleep(0.3)  # inside the next case's integration
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, err
    rows = _rows(out)
    assert rows and all(r[0] == "done" for r in rows.values()), rows
    con = sqlite3.connect(out / "cases.sqlite")
    assert con.execute("SELECT count(*) FROM cases WHERE status = 'failed'").fetchone()[0] == 0
    con.close()


@pytest.fixture(scope="module")
def branin_folder(tmp_path_factory):
    out = tmp_path_factory.mktemp("branin") / "out"
    assert main(["study", "run", "--problem", "branin", "--quick", "--out", str(out),
                 "--workers", "1", "--no-progress"]) == 0
    return out


def _tamper_summary(edit):
    def do(folder: Path) -> None:
        doc = json.loads((folder / "summary.json").read_text())
        edit(doc)
        (folder / "summary.json").write_text(json.dumps(doc))
    return do


def _object_npz(folder: Path) -> None:
    maps = json.loads((folder / "summary.json").read_text())["maps"][0]["file"]
    np.savez(folder / maps, wear_number_N=np.array([object(), 1], dtype=object))


def _bad_row(folder: Path) -> None:
    con = sqlite3.connect(folder / "cases.sqlite")
    key = con.execute("SELECT key FROM cases LIMIT 1").fetchone()[0]
    con.execute("UPDATE cases SET responses_json = '{not json' WHERE key = ?", (key,))
    con.commit()
    con.close()


TAMPER = [
    ("report", _object_npz, "not a plain numeric .npz"),
    ("report", lambda f: (f / "summary.json").write_text("{garbage"), "not valid JSON"),
    ("report", lambda f: (f / "summary.json").write_text("[1, 2]"),
     "expected a JSON object, got list"),
    ("report", lambda f: (f / "summary.json").write_text(""), "not valid JSON"),
    ("report", _tamper_summary(lambda d: d.update(maps="x")), "maps is a str, expected a list"),
    ("report", _tamper_summary(lambda d: d.update(variables=[3])),
     "variables[0] is not a table with a name"),
    ("report", _tamper_summary(lambda d: d["maps"][0].update(file="/etc/passwd")),
     "'/etc/passwd' is outside the study folder"),
    ("report", _tamper_summary(lambda d: d["optimum"].update(history_file="../../x.npz")),
     "optimum.history_file: '../../x.npz' is outside the study folder"),
    ("report", _bad_row, "has a damaged responses_json (not JSON)"),
    ("status", _bad_row, "has a damaged responses_json (not JSON)"),
    ("crosscheck", lambda f: (f / "study.json").write_text("{garbage"), "not valid JSON"),
    ("crosscheck", lambda f: (f / "study.json").write_text("[]"), "expected a JSON object"),
    ("crosscheck", lambda f: (f / "study.json").write_text('{"study": 3}'),
     "study is not a table"),
]


@pytest.mark.parametrize("command, tamper, message", TAMPER,
                         ids=[f"{c}-{m[:30]}" for c, _t, m in TAMPER])
def test_a_tampered_folder_is_refused_in_one_line(branin_folder, tmp_path, capsys, command,
                                                  tamper, message):
    """Issue 21 item 4: a study folder is untrusted data. Damaged or planted files (an object
    array in a map, a bad or mistyped summary.json or study.json, a damaged cases.sqlite row, a
    path out of the folder) are refused with exit 2 and one line, never a traceback, and the
    report writes nothing before it has read everything."""
    folder = tmp_path / "copy"
    shutil.copytree(branin_folder, folder)
    shutil.rmtree(folder / "report", ignore_errors=True)
    tamper(folder)
    argv = {"report": ["study", "report", str(folder)],
            "status": ["study", "status", str(folder)],
            "crosscheck": ["study", "crosscheck", str(folder), "--against",
                           str(branin_folder)]}[command]
    capsys.readouterr()
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err, err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert not (folder / "report").exists()
