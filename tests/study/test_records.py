"""The typed study records read and write the study folder's files with their keys unchanged."""

from __future__ import annotations

import json

import pytest

from railwear.study.pipeline import build_plan, load_summary, read_planned_cases, run_study
from railwear.study.problems import builtin_study
from railwear.study.records import (
    SUMMARY_KEYS,
    FinishedCase,
    LevelOptimum,
    PlannedCase,
    StudySummary,
    rounded,
)
from railwear.study.runners import SerialRunner
from railwear.study.store import CaseStore
from railwear.study.studyfile import loads_study

from .test_studyfile import MINIMAL


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    spec = loads_study(MINIMAL)
    out = tmp_path_factory.mktemp("records")
    summary = run_study(spec, out, runner=SerialRunner(spec.evaluator), progress=False)
    return spec, out, summary


def test_planned_case_round_trips_plan_json(small_run):
    spec, out, _ = small_run
    raw = json.loads((out / "plan.json").read_text())
    typed = read_planned_cases(out)
    assert [e.to_dict() for e in typed] == raw  # same keys and values (the file sorts keys)
    planned = build_plan(spec)
    assert [e.key for e in planned] == [e.key for e in typed[:len(planned)]]
    assert typed[-1].role == "optimum" and typed[-1].wants_history
    assert not any(e.wants_history for e in typed if e.role == "sample")


def test_planned_case_of_an_older_plan_reads_with_empty_fields():
    e = PlannedCase.from_dict({"key": "abc", "role": "sample", "level": "all",
                               "values": {"gauge_m": 1.44}, "case": {"radius_m": 375.0}})
    assert (e.factor, e.name, e.inputs) == ({}, "", {})
    assert e.values == {"gauge_m": 1.44}


def test_finished_cases_are_the_store_rows(small_run):
    _, out, _ = small_run
    with CaseStore(out, readonly=True) as store:
        rows = store.rows()
        typed = store.finished()
    assert set(rows) == set(typed)
    for k, r in rows.items():
        f = typed[k]
        assert isinstance(f, FinishedCase)
        assert (f.status, f.responses, f.error, f.history_file) == (
            r["status"], r["responses"], r["error"], r["history_file"])
        assert f.done == (r["status"] == "done")
        assert f.response("wear_number_N") == (r["responses"] or {}).get("wear_number_N")


def test_summary_round_trips_summary_json(small_run):
    _, out, summary = small_run
    text = (out / "summary.json").read_text()
    doc = json.loads(text)
    assert list(doc) == list(SUMMARY_KEYS)
    s = load_summary(out)
    assert isinstance(s, StudySummary)
    assert json.dumps(s.to_dict(), indent=1, default=str) == text
    assert s.to_dict() == summary
    assert s.variable_names == ["superelevation_m", "gauge_m"]
    assert s.optimum_by_level() == doc["optimum"]["by_level"]


def test_summary_keeps_unknown_keys_and_reads_an_older_one():
    s = StudySummary.from_dict({"study": "old", "objective": "wear_number_N",
                                "n_cases": 3, "future_table": {"a": 1}})
    assert s.extra == {"future_table": {"a": 1}}
    assert s.to_dict()["future_table"] == {"a": 1}
    assert (s.n_cases, s.validation, s.maps, s.optimum) == (3, [], [], {})


def test_level_optimum_entry_has_the_summary_keys_in_order():
    o = LevelOptimum(label="1:40", level={"rail_inclination": "1:40"},
                     values={"superelevation_m": 0.0612345678901234, "gauge_m": 1.45},
                     objective="wear_number_N", f=110.0, feasible=True,
                     surrogate={"wear_number_N": 110.0}, surrogate_rmse={"wear_number_N": 0.1},
                     bruteforce={"wear_number_N": 110.1, "feasible": True})
    o.extra.update({"key": "k", "history_file": None})
    d = o.to_dict()
    assert list(d) == ["level", "rail_inclination", "superelevation_m", "gauge_m",
                       "wear_number_N", "feasible", "surrogate", "surrogate_rmse",
                       "bruteforce", "simulated", "key", "history_file"]
    assert d["superelevation_m"] == rounded(0.0612345678901234) == 0.0612345678901
    assert o.sort_key() < LevelOptimum(**{**o.__dict__, "feasible": False, "f": 1.0,
                                          "extra": {}}).sort_key()


def test_builtin_study_summary_has_the_typed_optimum(tmp_path):
    spec = builtin_study("branin", quick=True)
    s = run_study(spec, tmp_path, runner=SerialRunner(spec.evaluator), progress=False)
    best = min(s["optimum"]["by_level"].values(),
               key=lambda v: (not v["feasible"], v["wear_number_N"]))
    for k in ("level", "wear_number_N", "feasible", "simulated", "key"):
        assert s["optimum"][k] == best[k]
