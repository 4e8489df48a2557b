"""The study chain: plan -> resumable sweep -> Kriging -> validation -> PSO -> Pareto fronts
-> summary.

:func:`run_study` writes into the study folder ``DIR``:

- ``study.json``: the validated study (after ``--quick``) and its hash;
- ``plan.json``: every planned case (role, factor level, design values, full scenario, key);
- ``cases.sqlite``: the case store (:mod:`railwear.study.store`);
- ``history/KEY.npz``: contact-patch histories (data only, :mod:`railwear.study.history`) of
  the comparison / optimum cases, when the
  evaluator provides them (for the wear distribution of the report);
- ``maps_I.npz``: surrogate maps (mean and RMSE of every response), optimal line and region of
  factor level I, read by the report;
- ``summary.json``: the interface summary (``n_cases``, ``n_failed``, ``surrogate``,
  ``optimal_line``, ``optimum``, ``timings_s``) plus validation, comparison, region, the Pareto
  fronts of wear against safety (``pareto``), checks and provenance. Apart from
  ``timings_s`` and ``runner`` it depends only on the study and the finished cases, so an
  interrupted and resumed study ends with the same summary.
"""

from __future__ import annotations

import json
import platform
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from railwear import __version__
from railwear.errors import InputError
from railwear.provenance import provenance
from railwear.study import optimise as opt
from railwear.study import pareto as pa
from railwear.study.adaptive import AdaptiveSettings, infill_points, start_points, stop_reason
from railwear.study.history import HISTORY_SUFFIX
from railwear.study.progress import Progress
from railwear.study.records import (
    FinishedCase,
    LevelFit,
    LevelOptimum,
    PlannedCase,
    StudySummary,
    TrainingPoint,
    rounded,
)
from railwear.study.runners import make_runner
from railwear.study.sampling import design_points
from railwear.study.store import (
    CaseStore,
    atomic_write_bytes,
    atomic_write_text,
    case_key,
    read_plan,
    write_plan,
)
from railwear.study.studyfile import StudySpec, full_case, level_label
from railwear.study.surrogate import KrigingModel, grid_axes

SUMMARY_NAME = "summary.json"
STUDY_NAME = "study.json"
#: Seed of SMT's Kriging hyperparameter optimisation (recorded in the provenance).
KRIGING_SEED = 41


# --------------------------------------------------------------------------- planning
def _entry(spec: StudySpec, role: str, level: dict[str, Any], values: dict[str, Any],
           name: str = "") -> PlannedCase:
    case = full_case({**spec.scenario, **level, **values})
    inputs = spec.evaluator.case_inputs(case)
    return PlannedCase(key=case_key(case, spec.evaluator.identity(), inputs), role=role,
                       level=level_label(level), factor=dict(level),
                       values={k: values[k] for k in spec.variable_names if k in values},
                       name=name, case=case, inputs=inputs)


def stale_entries(plan: list[PlannedCase]) -> list[tuple[PlannedCase, list[str]]]:
    """Planned cases whose input files changed (or vanished) since they were planned: each
    with the changed fields ("vehicle (path)", ...). Their stored results belong to the old
    inputs; the next run computes them anew."""
    from railwear.scenario import input_file_sha256

    seen: dict[tuple[str, str], str | None] = {}
    out = []
    for e in plan:
        changed = []
        for field_, ref in e.inputs.items():
            path = ref["path"]
            # "vehicle@member" is a vehicle: hashed with the files it extends
            key = (field_.split("@")[0], path)
            if key not in seen:
                try:
                    seen[key] = input_file_sha256(key[0], Path(path))
                except (OSError, InputError):
                    seen[key] = None
            if seen[key] != ref["sha256"]:
                changed.append(f"{field_} ({path})")
        if changed:
            out.append((e, changed))
    return out


def build_plan(spec: StudySpec) -> list[PlannedCase]:
    """Every case of the study: the sampling plan for each factor level, then the validation
    and comparison cases. Deterministic order."""
    vn = spec.variable_names
    lo = [v.lo for v in spec.variables]
    hi = [v.hi for v in spec.variables]
    s = spec.sampling
    pts = None
    if s["plan"] == "list":
        pts = [[p[k] for k in vn] for p in s["points"]]
    if s["plan"] == "adaptive":  # the start design; the infill follows in adaptive_sweeps
        x = start_points(np.array(lo), np.array(hi), adaptive_settings(spec))
    else:
        x = design_points(s["plan"], lo=lo, hi=hi, levels=[v.levels for v in spec.variables],
                          n=s.get("n"), seed=s["seed"], points=pts)
    plan: list[PlannedCase] = []
    for level in spec.factor_levels():
        for row in x:
            plan.append(_entry(spec, "sample", level, dict(zip(vn, map(float, row), strict=True))))
    for role, items in (("validation", spec.validation), ("comparison", spec.comparison)):
        for item in items:
            c = dict(item["case"])
            level = {f: c.pop(f) for f in spec.factors}
            plan.append(_entry(spec, role, level, c, item.get("name", "")))
    return plan


def read_planned_cases(folder: str | Path) -> list[PlannedCase]:
    """The planned cases of a study folder (its ``plan.json``)."""
    return [PlannedCase.from_dict(e) for e in read_plan(folder)]


def _write_plan(out: Path, plan: list[PlannedCase]) -> None:
    write_plan(out, [e.to_dict() for e in plan])


#: a sweep's progress: the bar (True), none (False) or a callable (done, total, failed)
ProgressArg = bool | Callable[[int, int, int], None]


# --------------------------------------------------------------------------- sweep
def sweep(store: CaseStore, entries: list[PlannedCase], runner: Any, run_id: str,
          out: Path, *, progress: ProgressArg = True,
          retry_failed: bool = False) -> dict[str, Any]:
    """Run every planned case that is not in the store; each result is stored as it finishes.
    ``progress``: show the bar (True), not (False), or a callable ``progress(done, total,
    failed)`` called after every case (and the bar shown too)."""
    cases: dict[str, dict[str, Any]] = {}
    want: dict[str, bool] = {}
    for e in entries:
        cases.setdefault(e.key, e.case)
        want[e.key] = want.get(e.key, False) or e.wants_history
    stored = {k: r.status for k, r in store.finished(cases).items()}
    todo = [(k, cases[k], want[k]) for k in cases
            if k not in stored or (retry_failed and stored[k] == "failed")]
    bar = Progress(len(cases), len(cases) - len(todo), enabled=bool(progress),
                   callback=progress if callable(progress) else None)
    bar.start("(the first cases also build the contact tables and compile the kernels)")
    (out / "history").mkdir(exist_ok=True)

    def on_result(key: str, res: dict[str, Any]) -> None:
        hist = None
        if res.get("history") is not None:
            hist = f"history/{key}{HISTORY_SUFFIX}"
            atomic_write_bytes(out / hist, res["history"])
        store.record(key, res["status"], cases[key], res["responses"], res["error"],
                     res["wall_s"], run_id, hist)
        bar.update(failed=res["status"] != "done")

    t0 = time.perf_counter()
    try:
        if todo:
            runner.run(todo, on_result)
    finally:
        bar.close()
    return {"n_planned": len(cases), "n_computed": len(todo), "wall_s": time.perf_counter() - t0}


# --------------------------------------------------------------------------- main entry
def run_study(spec: StudySpec, out: str | Path, *, workers: int | None = None,
              scheduler: str | None = None, runner: Any = None,
              progress: ProgressArg = True,
              retry_failed: bool = False, command: str = "") -> dict[str, Any]:
    """Run (or resume) the study into folder ``out`` and return the summary (also written to
    ``out/summary.json``). ``progress``: the bar on stderr (True), none (False), or a callable
    ``progress(done, total, failed)`` called after every case of the sweep (from Python: a
    notebook's bar, a log), the bar shown too."""
    t_all = time.perf_counter()
    out = Path(out)
    ev = spec.evaluator
    ev.check_available()
    plan = build_plan(spec)
    ev.check_inputs([e.case for e in plan])
    runner = runner or make_runner(ev, workers=workers, scheduler=scheduler)
    if hasattr(runner, "check"):
        runner.check()  # e.g. an unreachable Dask scheduler, before anything is written
    # the store first: a locked, damaged or read-only folder stops here, before the study's
    # files are rewritten
    with CaseStore(out, lock=True) as store:
        return _run_locked(spec, out, plan, runner, store, t_all, progress, retry_failed,
                           command)


def _write_study_file(spec: StudySpec, out: Path) -> None:
    """``study.json``, with a note when the folder held another study (its finished cases
    that are identical to this study's are reused by key, the others stay unused)."""
    prev = out / STUDY_NAME
    if prev.is_file():
        try:
            old = json.loads(prev.read_text())
        except (OSError, UnicodeDecodeError, ValueError, RecursionError):
            old = {}
        if not isinstance(old, dict):
            old = {}  # a damaged study.json is rewritten below
        if old.get("study_hash") not in (None, spec.study_hash()):
            print(f"note: {out} held another study ({old.get('name')!r}, hash "
                  f"{old.get('study_hash')}); finished cases identical to this study's are "
                  "reused, the others stay in the store unused", file=sys.stderr)
    atomic_write_text(out / STUDY_NAME, json.dumps(
        {"name": spec.name, "study_hash": spec.study_hash(), "quick": spec.quick,
         "base_dir": spec.base_dir, "evaluator": spec.evaluator.identity(), "study": spec.raw},
        indent=1, default=str))


def _run_locked(spec: StudySpec, out: Path, plan: list[PlannedCase], runner: Any,
                store: CaseStore, t_all: float, progress: ProgressArg, retry_failed: bool,
                command: str) -> dict[str, Any]:
    ev = spec.evaluator
    _write_study_file(spec, out)
    _write_plan(out, plan)
    timings: dict[str, Any] = {}
    # the store is open (and locked) for the whole run
    run_id = store.start_run(command)
    sw = sweep(store, plan, runner, run_id, out, progress=progress,
               retry_failed=retry_failed)
    timings["sweep"] = sw["wall_s"]
    timings["cases_computed"] = sw["n_computed"]
    stop: dict[str, str] = {}
    if spec.sampling["plan"] == "adaptive":
        plan, stop = adaptive_sweeps(spec, plan, store, runner, run_id, out, timings,
                                     progress=progress, retry_failed=retry_failed)
    summary, optima = analyse(spec, plan, store, out, timings)
    summary.sampling = sampling_table(spec, plan, store, stop)
    # re-simulate the optimum of every factor level
    t0 = time.perf_counter()
    if optima and getattr(ev, "name", "") != "csv":
        opt_entries = [_entry(spec, "optimum", o.level, o.values, f"optimum {o.label}")
                       for o in optima]
        plan = plan + opt_entries
        _write_plan(out, plan)
        sw2 = sweep(store, opt_entries, runner, run_id, out, progress=False,
                    retry_failed=retry_failed)
        timings["cases_computed"] += sw2["n_computed"]
        resimulate(spec, optima, store, opt_entries)
    summary.optimum = optimum_table(optima)
    if spec.traffic:
        summary.traffic = traffic_table(spec, summary.optimum)
    if optima and getattr(ev, "name", "") == "csv":
        summary.optimum["simulated_note"] = ("not re-simulated: the responses were "
                                             "imported from a CSV file")
    timings["resimulation"] = time.perf_counter() - t0
    keys = list(dict.fromkeys(e.key for e in plan))
    st = store.status_of(keys)
    summary.n_cases = len(keys)
    summary.n_failed = st["failed"]
    summary.n_done = st["done"]
    summary.n_pending = st["pending"]
    timings["total"] = time.perf_counter() - t_all
    summary.timings_s = timings
    summary.runner = runner.describe()
    doc = summary.to_dict()
    atomic_write_text(out / SUMMARY_NAME, json.dumps(doc, indent=1, default=str))
    return doc


# --------------------------------------------------------------------------- adaptive sampling
def adaptive_settings(spec: StudySpec) -> AdaptiveSettings:
    """The adaptive plan's settings from the study's ``[sampling]``."""
    s = spec.sampling
    return AdaptiveSettings(n_start=s["n_start"], batch=s["batch"], max_points=s["max_points"],
                            criterion=s["criterion"], stop_loo_rel=s["stop_loo_rel"],
                            stop_ei_rel=s["stop_ei_rel"], candidates=s["candidates"],
                            min_distance=s["min_distance"], seed=s["seed"])


def adaptive_sweeps(spec: StudySpec, plan: list[PlannedCase], store: CaseStore, runner: Any,
                    run_id: str, out: Path, timings: dict[str, Any], *,
                    progress: ProgressArg = True,
                    retry_failed: bool = False) -> tuple[list[PlannedCase], dict[str, str]]:
    """The adaptive plan's batches (:mod:`railwear.study.adaptive`): per factor level, fit the
    objective's and the constrained responses' models on the level's finished sample cases,
    stop (budget, converged) or plan the next batch; sweep the batches of all levels together;
    repeat. Each batch depends only on finished cases, so a resumed study re-derives the same
    batches and finds their cases in the store. Returns the grown plan and each level's stop
    reason."""
    settings = adaptive_settings(spec)
    lo, hi = _bounds(spec)
    vn = spec.variable_names
    stopped: dict[str, str] = {}
    t0 = time.perf_counter()
    computed = 0
    iteration = 0
    while True:
        rows = store.finished(e.key for e in plan)
        new: list[PlannedCase] = []
        for level in spec.factor_levels():
            label = level_label(level)
            if label in stopped:
                continue
            batch, reason = _next_batch(spec, level, plan, rows, settings, iteration, lo, hi)
            if reason:
                stopped[label] = reason
            new += [_entry(spec, "sample", level, dict(zip(vn, map(float, p), strict=True)),
                           f"infill {iteration + 1}") for p in batch]
        if progress:
            n_by = {level_label(lv): sum(1 for e in plan if e.role == "sample"
                                         and e.level == level_label(lv))
                    for lv in spec.factor_levels()}
            print(f"adaptive sampling: batch {iteration + 1}: {len(new)} new cases; sample "
                  f"cases per level {n_by}; stopped {stopped or 'none'}", file=sys.stderr)
        if not new:
            break
        plan = plan + new
        _write_plan(out, plan)
        sw = sweep(store, new, runner, run_id, out, progress=progress,
                   retry_failed=retry_failed)
        computed += sw["n_computed"]
        iteration += 1
    timings["adaptive"] = {"batches": iteration, "cases_computed": computed,
                           "wall_s": time.perf_counter() - t0}
    timings["cases_computed"] += computed
    return plan, stopped


def _next_batch(spec: StudySpec, level: dict[str, Any], plan: list[PlannedCase],
                rows: dict[str, FinishedCase], settings: AdaptiveSettings, iteration: int,
                lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, str | None]:
    """One level's next batch (physical units) and, when it stops, why."""
    label = level_label(level)
    samples = [e for e in plan if e.role == "sample" and e.level == label]
    train = [TrainingPoint(e.values, rows[e.key].responses or {}) for e in samples
             if e.key in rows and rows[e.key].done and spec.objective in
             (rows[e.key].responses or {})]
    if len(train) < 3:
        return np.zeros((0, len(lo))), f"too few finished sample cases ({len(train)})"
    wanted = [spec.objective] + [c.response for c in spec.constraints] + [
        c.max_from for c in spec.constraints if c.max_from]
    models, _ = _fit_models(spec, train, list(dict.fromkeys(wanted)))
    obj = models[spec.objective]
    cons = []
    for c in spec.constraints:
        limit: Any = c.max if c.max is not None else models[c.max_from]
        if isinstance(limit, KrigingModel) and limit.constant is not None:
            limit = limit.constant
        cons.append((models[c.response], limit))
    x_done = lo + obj.x_unit * (hi - lo)
    pts, info = infill_points(obj, [models[c.response] for c in spec.constraints], cons, lo, hi,
                              x_done, obj.y, settings, iteration)
    reason = stop_reason(obj, len(samples), info, settings)
    if reason:
        return np.zeros((0, len(lo))), reason
    return pts[:max(0, settings.max_points - len(samples))], None


def sampling_table(spec: StudySpec, plan: list[PlannedCase], store: CaseStore,
                   stop: dict[str, str]) -> dict[str, Any]:
    """``summary.json["sampling"]``: the plan's settings, ``n_simulated`` (finished sample
    cases per level) and ``stop_reason`` per level (``fixed plan`` unless adaptive)."""
    rows = store.finished(e.key for e in plan if e.role == "sample")
    out = {k: v for k, v in spec.sampling.items() if k != "points"}
    out["n_simulated"] = {}
    for level in spec.factor_levels():
        label = level_label(level)
        out["n_simulated"][label] = sum(1 for e in plan if e.role == "sample"
                                        and e.level == label and e.key in rows
                                        and rows[e.key].done)
    out["stop_reason"] = {level_label(lv): stop.get(level_label(lv), "fixed plan"
                                                     if spec.sampling["plan"] != "adaptive"
                                                     else "not run")
                          for lv in spec.factor_levels()}
    return out


# --------------------------------------------------------------------------- analysis
def analyse(spec: StudySpec, plan: list[PlannedCase], store: CaseStore, out: Path,
            timings: dict[str, Any]) -> tuple[StudySummary, list[LevelOptimum]]:
    """From the finished cases: fit the surrogates of every factor level, validate them at the
    held-out layouts, set the comparison cases beside them, optimise, compute the Pareto
    fronts of wear against safety, and write the maps. The summary's optimum is filled after
    the re-simulation (:func:`optimum_table`)."""
    rows = store.finished(e.key for e in plan)
    checks: dict[str, Any] = {"agreement_rel": opt.AGREEMENT_REL, "optimal_line": {},
                              "optimum": {}}
    fits, limits_seen = fit(spec, plan, rows, checks, timings)
    surrogate = surrogate_table(spec, fits)
    validation = validate(spec, plan, rows, fits, surrogate)
    comparison = compare(spec, plan, rows, fits)
    optimal_line, optima = optimise(spec, fits, checks, timings)
    pareto = pareto_fronts(spec, fits, optima, checks, timings)
    maps_index, regions = write_maps(spec, fits, optima, optimal_line, out, timings)
    for q in surrogate.values():  # the worst level of each response
        loos = [v["loo_rmse"] for v in q["by_level"].values() if v["loo_rmse"] is not None]
        vals = [v["validation_max_rel_error"] for v in q["by_level"].values()
                if v["validation_max_rel_error"] is not None]
        q["loo_rmse"] = max(loos) if loos else None
        q["validation_max_rel_error"] = max(vals) if vals else None
    failed = [{"key": e.key, "role": e.role, "level": e.level, "values": e.values,
               "error": rows[e.key].error}
              for e in plan if e.key in rows and rows[e.key].status == "failed"]
    summary = StudySummary(
        study=spec.name, quick=spec.quick, objective=spec.objective,
        variables=[{"name": v.name, "min": v.lo, "max": v.hi, "levels": v.levels}
                   for v in spec.variables],
        factors=spec.factors, responses=spec.responses,
        sampling={k: v for k, v in spec.sampling.items() if k != "points"},
        constraints=_constraints_table(spec, limits_seen), surrogate=surrogate,
        optimal_line=optimal_line, optimum=optimum_table(optima), optimal_region=regions,
        validation=validation, comparison=comparison, failed_cases=failed, checks=checks,
        maps=maps_index, optimisation=dict(spec.optimisation), provenance=_provenance(spec),
        pareto=pareto)
    return summary, optima


def _bounds(spec: StudySpec) -> tuple[np.ndarray, np.ndarray]:
    return (np.array([v.lo for v in spec.variables]), np.array([v.hi for v in spec.variables]))


def fit(spec: StudySpec, plan: list[PlannedCase], rows: dict[str, FinishedCase],
        checks: dict[str, Any], timings: dict[str, Any]
        ) -> tuple[list[LevelFit], dict[str, list[float]]]:
    """One Kriging model per response and factor level, on the level's finished sample cases
    (a level with fewer than two is skipped with a note in ``checks``). Also returns, per
    ``max_from`` response, the limits the finished cases carried."""
    fits: list[LevelFit] = []
    limits_seen: dict[str, list[float]] = {}
    for li, level in enumerate(spec.factor_levels()):
        label = level_label(level)
        train = [TrainingPoint(e.values, rows[e.key].responses or {}) for e in plan
                 if e.role == "sample" and e.level == label and e.key in rows
                 and rows[e.key].done]
        for c in spec.constraints:
            if c.max_from:
                limits_seen.setdefault(c.max_from, []).extend(
                    t.responses[c.max_from] for t in train if c.max_from in t.responses)
        if len(train) < 2:
            checks.setdefault("notes", []).append(
                f"level {label}: only {len(train)} finished sample cases")
            continue
        models, fit_s = _fit_models(spec, train, spec.responses)
        fits.append(LevelFit(li, label, dict(level), train, models, fit_s))
    timings["fit"] = {f.label: f.fit_s for f in fits}
    timings["fit_max_per_response"] = max((t for f in fits for t in f.fit_s.values()),
                                          default=0.0)
    return fits, limits_seen


def _fit_models(spec: StudySpec, train: list[TrainingPoint], responses: list[str]
                ) -> tuple[dict[str, KrigingModel], dict[str, float]]:
    """One Kriging model per response on the training points that have it (the study's
    ``[surrogate]`` settings, seed :data:`KRIGING_SEED`), with the fit times [s]."""
    lo, hi = _bounds(spec)
    vn = spec.variable_names
    models: dict[str, KrigingModel] = {}
    fit_s: dict[str, float] = {}
    for r in responses:
        good = [t for t in train if r in t.responses]
        x = np.array([[t.values[k] for k in vn] for t in good], float)
        y = np.array([t.responses[r] for t in good], float)
        m = KrigingModel.fit(r, x, y, lo, hi, hyper_opt=spec.surrogate["hyper_opt"],
                             n_start=spec.surrogate["n_start"], seed=KRIGING_SEED,
                             eval_noise=spec.surrogate["eval_noise"])
        models[r] = m
        fit_s[r] = m.fit_s
    return models, fit_s


def surrogate_table(spec: StudySpec, fits: list[LevelFit]) -> dict[str, Any]:
    """``summary.json["surrogate"]``: per response, each level's fit statistics
    (:meth:`LevelFit.statistics`); the worst level's figures are set after validation."""
    return {r: {"loo_rmse": None, "validation_max_rel_error": None,
                "by_level": {f.label: f.statistics(r) for f in fits}} for r in spec.responses}


def validate(spec: StudySpec, plan: list[PlannedCase], rows: dict[str, FinishedCase],
             fits: list[LevelFit], surrogate: dict[str, Any]) -> list[dict[str, Any]]:
    """The study's Table 2: the surrogate at each held-out validation layout beside its
    simulation, rel. error = (surrogate - simulated) / |simulated|; each level's largest
    |rel. error| goes into ``surrogate``."""
    vn = spec.variable_names
    out: list[dict[str, Any]] = []
    for lf in fits:
        for e in plan:
            if e.role != "validation" or e.level != lf.label:
                continue
            row = rows.get(e.key)
            item = next(v for v in spec.validation if _same_case(v["case"], e))
            entry: dict[str, Any] = {"level": lf.label, **lf.level, **e.values, "key": e.key,
                                     "status": row.status if row else "pending",
                                     "source": item["source"], "responses": {}}
            for r in lf.models:
                pred, rmse = lf.predict(r, e.values, vn)
                sim = row.response(r) if row else None
                rel = None if sim is None or sim == 0 else (pred - sim) / abs(sim)
                entry["responses"][r] = {
                    "surrogate": rounded(pred), "simulated": rounded(sim),
                    "rel_error": rounded(rel), "rmse": rounded(rmse),
                    "reference": item["reference"].get(r),
                    "surrogate_reference": item["surrogate_reference"].get(r)}
                if rel is not None:
                    bl = surrogate[r]["by_level"][lf.label]
                    prev = bl["validation_max_rel_error"]
                    bl["validation_max_rel_error"] = rounded(max(abs(rel), prev or 0.0))
            out.append(entry)
    return out


def compare(spec: StudySpec, plan: list[PlannedCase], rows: dict[str, FinishedCase],
            fits: list[LevelFit]) -> list[dict[str, Any]]:
    """The study's Table 3: each named comparison layout simulated, with the surrogate's
    prediction and the study's value beside it."""
    vn = spec.variable_names
    out: list[dict[str, Any]] = []
    for lf in fits:
        for e in plan:
            if e.role != "comparison" or e.level != lf.label:
                continue
            row = rows.get(e.key)
            item = next(c for c in spec.comparison if c["name"] == e.name)
            out.append({
                "name": e.name, "level": lf.label, **lf.level, **e.values, "key": e.key,
                "status": row.status if row else "pending",
                "history_file": row.history_file if row else None, "source": item["source"],
                "indicators": _indicators(row),
                "responses": {r: {"simulated": rounded(row.response(r)) if row else None,
                                  "surrogate": rounded(lf.predict(r, e.values, vn)[0]),
                                  "reference": item["reference"].get(r)}
                              for r in spec.responses}})
    return out


#: responses of a simulated case shown beside the compared layouts whether or not the study
#: models them (EN 14363 indicators; docs/study.md)
INDICATORS = ("max_Y_over_Q", "max_sum_Y_2m_kN", "sum_Y_limit_kN", "max_delta_Q_over_Q")


def _indicators(row: FinishedCase | None) -> dict[str, float | None]:
    """The running-safety indicators of a finished case (None where it lacks one: a case
    computed before railwear recorded the wheel unloading, or another evaluator)."""
    if row is None or not row.done:
        return {k: None for k in INDICATORS}
    return {k: rounded(row.response(k)) if isinstance(row.response(k), int | float) else None
            for k in INDICATORS}


def _problem(spec: StudySpec, lf: LevelFit) -> opt.SurrogateProblem:
    """The constrained problem of a level on its surrogates: minimise the objective subject to
    every constraint (a ``max_from`` limit is its own response's surrogate, or its constant)."""
    lo, hi = _bounds(spec)
    models = lf.models
    cons = []
    for c in spec.constraints:
        limit: float | KrigingModel = c.max if c.max is not None else models[c.max_from]
        if isinstance(limit, KrigingModel) and limit.constant is not None:
            limit = limit.constant
        cons.append((c.label or c.describe(), models[c.response], limit))
    return opt.SurrogateProblem(models[spec.objective], cons, lo, hi)


def optimise(spec: StudySpec, fits: list[LevelFit], checks: dict[str, Any],
             timings: dict[str, Any]) -> tuple[list[dict[str, Any]], list[LevelOptimum]]:
    """Per level: the optimal line (PSO of ``variable`` at each value of ``line_variable``,
    two design variables only) and the 2-D optimum (several swarms), both checked against a
    brute-force grid (``checks``)."""
    optimal_line: list[dict[str, Any]] = []
    optima: list[LevelOptimum] = []
    timings["optimal_line"] = 0.0
    timings["optimum_pso"] = 0.0
    for lf in fits:
        problem = _problem(spec, lf)
        if _two_d(spec):
            t0 = time.perf_counter()
            line, check = _optimal_line(spec, lf, problem)
            timings["optimal_line"] += time.perf_counter() - t0
            optimal_line += line
            checks["optimal_line"][lf.label] = check
        t0 = time.perf_counter()
        o = spec.optimisation
        po = opt.optimum(problem, pop_size=o["pop_size_2d"], n_gen=o["n_gen_2d"], seed=o["seed"],
                         swarms=o["swarms"], bruteforce_points=o["bruteforce_points_2d"])
        timings["optimum_pso"] += time.perf_counter() - t0
        optima.append(_level_optimum(spec, lf, po))
        checks["optimum"][lf.label] = {
            "rel_diff_vs_bruteforce": rounded(po["rel_diff"]), "agree": po["agree"],
            "pso_first_pass": rounded(po["first_pass_f"]), "pso_restarted": po["restarted"]}
    return optimal_line, optima


def _two_d(spec: StudySpec) -> bool:
    return len(spec.variable_names) == 2 and spec.optimisation["line_variable"] is not None


def _optimal_line(spec: StudySpec, lf: LevelFit, problem: opt.SurrogateProblem
                  ) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    o = spec.optimisation
    vn = spec.variable_names
    lo, hi = _bounds(spec)
    line_var, opt_var = o["line_variable"], o["variable"]
    il, iv = vn.index(line_var), vn.index(opt_var)
    line_vals = np.linspace(lo[il], hi[il], o["line_points"])
    line = opt.optimal_line(problem, il, iv, line_vals, pop_size=o["pop_size"],
                            n_gen=o["n_gen"], seed=o["seed"],
                            bruteforce_points=o["bruteforce_points"])
    worst = 0.0
    points = []
    for a in line:
        b = a["bruteforce"]
        if a["rel_diff"] is not None:
            worst = max(worst, abs(a["rel_diff"]))
        elif a["feasible"] != b["feasible"]:
            worst = float("inf")
        points.append({
            line_var: rounded(a["line"]), opt_var: rounded(a["x"]),
            spec.objective: rounded(a["f"]), "feasible": bool(a["feasible"]),
            "level": lf.label, **lf.level,
            "bruteforce": {opt_var: rounded(b["x"]), spec.objective: rounded(b["f"]),
                           "feasible": bool(b["feasible"])},
            "pso_restarted": bool(a["restarted"])})
    check = {"max_rel_diff_vs_bruteforce": rounded(worst) if np.isfinite(worst) else "inf",
             "agree": bool(all(a["agree"] for a in line)),
             "n_restarted": int(sum(a["restarted"] for a in line))}
    return points, check


def _level_optimum(spec: StudySpec, lf: LevelFit, po: dict[str, Any]) -> LevelOptimum:
    vn = spec.variable_names
    values = {k: float(v) for k, v in zip(vn, po["x"], strict=True)}
    bo = po["bruteforce"] or {"x": None, "f": None, "feasible": None}
    brute = ({k: rounded(float(v)) for k, v in zip(vn, bo["x"], strict=True)}
             if bo["x"] is not None else {})
    pred = {r: lf.predict(r, values, vn) for r in lf.models}
    return LevelOptimum(
        label=lf.label, level=dict(lf.level), values=values, objective=spec.objective,
        f=po["f"], feasible=bool(po["feasible"]),
        surrogate={r: rounded(p[0]) for r, p in pred.items()},
        surrogate_rmse={r: rounded(p[1]) for r, p in pred.items()},
        bruteforce={**brute, spec.objective: rounded(bo["f"]), "feasible": bo["feasible"]})


def pareto_fronts(spec: StudySpec, fits: list[LevelFit], optima: list[LevelOptimum],
                  checks: dict[str, Any], timings: dict[str, Any]) -> dict[str, Any]:
    """Per level, the Pareto fronts of the objective against Y/Q (``wear_vs_Y_over_Q``) and
    against sum-Y_2m / (10 + P0/3) (``wear_vs_sum_Y_ratio``): NSGA-II on the level's
    surrogates under every constraint of the study (:func:`_problem`; the traded one bounds
    the second objective, so every point is feasible), started with the level's optimum
    (:mod:`railwear.study.pareto`). Only fronts whose responses the study models; a skipped
    front is named in ``checks["pareto"]["notes"]``.

    Returns ``summary.json["pareto"]`` = {level: {front: [point, ...]}}, at most ``n_points``
    points per front, evenly spread along it and sorted by the objective; a point holds the
    design variables, the objective, the second objective (``max_Y_over_Q`` or
    ``sum_Y_ratio``) and ``surrogate_rmse`` of both. ``checks["pareto"]``: the settings, the
    notes and per level and front the front's size, the refinement's effect and the optimum's
    distance from the front (in the objectives' spread over the design space);
    ``timings["pareto"]`` the stage's time [s]."""
    t0 = time.perf_counter()
    p = spec.pareto
    info: dict[str, Any] = {"enabled": bool(p["enabled"]),
                            "settings": {k: p[k] for k in ("pop_size", "n_gen", "seed",
                                                           "n_points", "refine")},
                            "notes": [], "by_level": {}}
    out: dict[str, Any] = {}
    fronts = _modelled_fronts(spec, info["notes"]) if p["enabled"] else []
    if fronts:
        by_label = {o.label: o for o in optima}
        for lf in fits:
            out[lf.label], info["by_level"][lf.label] = _level_fronts(
                spec, lf, by_label.get(lf.label), fronts, info["notes"])
    if not p["enabled"]:
        info["notes"].append("not computed: [pareto] enabled = false")
    checks["pareto"] = info
    timings["pareto"] = time.perf_counter() - t0
    return out


def _modelled_fronts(spec: StudySpec, notes: list[str]) -> list[str]:
    """The fronts of :data:`railwear.study.pareto.FRONTS` whose responses the study models
    (the others named in ``notes``)."""
    out = []
    for name, (_, response, limit) in pa.FRONTS.items():
        missing = [r for r in (response, limit) if r is not None and r not in spec.responses]
        if missing:
            notes.append(f"{name}: not computed, {', '.join(missing)} not among "
                         "responses.names")
        elif response == spec.objective:
            notes.append(f"{name}: not computed, {response} is the objective")
        else:
            out.append(name)
    return out


def pareto_problem(spec: StudySpec, lf: LevelFit, front: str) -> pa.ParetoProblem:
    """The two-objective problem of ``front`` (a name of :data:`railwear.study.pareto.FRONTS`)
    on the surrogates of level ``lf``: the objective and response / limit under every
    constraint of :func:`_problem`; the limit is 1, the constant of a constant limit response
    (as :func:`_problem` takes a ``max_from`` limit) or its surrogate."""
    _, response, limit_name = pa.FRONTS[front]
    limit: float | KrigingModel = 1.0
    if limit_name is not None:
        m = lf.models[limit_name]
        limit = m.constant if m.constant is not None else m
    return pa.ParetoProblem(_problem(spec, lf), lf.models[response], limit)


def _level_fronts(spec: StudySpec, lf: LevelFit, lo_opt: LevelOptimum | None,
                  fronts: list[str], notes: list[str]
                  ) -> tuple[dict[str, list[dict[str, Any]]], dict[str, Any]]:
    """The fronts of one level: their points and their checks."""
    p = spec.pareto
    vn = spec.variable_names
    x_opt = (np.array([lo_opt.values[k] for k in vn], float)
             if lo_opt is not None and lo_opt.feasible else None)
    points: dict[str, list[dict[str, Any]]] = {}
    info: dict[str, Any] = {}
    for name in fronts:
        key = pa.FRONTS[name][0]
        problem = pareto_problem(spec, lf, name)
        r = pa.pareto_front(problem, pop_size=p["pop_size"], n_gen=p["n_gen"], seed=p["seed"],
                            x_start=x_opt, n_points=p["n_points"], refine=p["refine"])
        points[name] = [
            {**{k: rounded(float(v)) for k, v in zip(vn, x, strict=True)},
             spec.objective: rounded(float(f[0])), key: rounded(float(f[1])),
             "surrogate_rmse": {spec.objective: rounded(float(e[0])), key: rounded(float(e[1]))}}
            for x, f, e in zip(r["X"], r["F"], r["rmse"], strict=True)]
        dist = None
        if x_opt is not None and len(r["F"]):
            dist = rounded(pa.distance_to_front(problem.objectives(x_opt)[0], r["F"],
                                                r["scale"]))
        if not len(r["F"]):
            notes.append(f"level {lf.label}: {name}: NSGA-II found no feasible layout")
        info[name] = {"n_points": len(points[name]), "n_nondominated": r["n_nondominated"],
                      "n_feasible": r["n_feasible"], "n_evaluations": r["n_evaluations"],
                      "n_refined": r["n_refined"], "refine_gain": rounded(r["refine_gain"]),
                      "optimum_distance": dist}
    return points, info


def write_maps(spec: StudySpec, fits: list[LevelFit], optima: list[LevelOptimum],
               optimal_line: list[dict[str, Any]], out: Path, timings: dict[str, Any]
               ) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    """For two design variables: ``maps_<level>.npz`` (every response's surrogate mean and
    RMSE on a grid, the feasible set, the optimal line, region and optimum) and the optimal
    region of each level (objective within ``region_margin`` of the optimum, every
    constrained response within ``constraint_margin`` of its limit)."""
    maps_index: list[dict[str, Any]] = []
    regions: dict[str, Any] = {}
    timings["maps"] = 0.0
    if not _two_d(spec):
        return maps_index, regions
    vn = spec.variable_names
    lo, hi = _bounds(spec)
    o = spec.optimisation
    n = spec.surrogate["map_points"]
    for lf, lo_opt in zip(fits, optima, strict=True):
        t0 = time.perf_counter()
        problem = _problem(spec, lf)
        axes = grid_axes(lo, hi, n)
        a0, a1 = np.meshgrid(axes[0], axes[1])
        pts = np.column_stack([a0.ravel(), a1.ravel()])
        arrays: dict[str, np.ndarray] = {
            "axis0": axes[0], "axis1": axes[1],
            "train": np.array([[t.values[k] for k in vn] for t in lf.train])}
        for r, m in lf.models.items():
            arrays[f"mean__{r}"] = m.predict(pts).reshape(a0.shape)
            arrays[f"rmse__{r}"] = np.sqrt(m.mse(pts)).reshape(a0.shape)
        reg = opt.optimal_region(problem, lo_opt.f, margin=o["region_margin"],
                                 constraint_margin=o["constraint_margin"], n=n)
        arrays["region"] = reg["mask"]
        g = problem.g(pts)
        arrays["feasible"] = (np.all(g <= 0, axis=1) if g.shape[1]
                              else np.ones(len(pts), bool)).reshape(a0.shape)
        lv_line = [p for p in optimal_line if p["level"] == lf.label]
        arrays["line"] = np.array([[p[vn[0]], p[vn[1]]] for p in lv_line], float)
        arrays["line_feasible"] = np.array([p["feasible"] for p in lv_line], bool)
        arrays["optimum"] = np.array([lo_opt.values[k] for k in vn], float)
        fname = f"maps_{lf.index}.npz"
        atomic_write_bytes(out / fname, _npz_bytes(arrays))
        maps_index.append({"level": lf.label, "file": fname, "variables": vn})
        regions[lf.label] = {
            "fraction_of_design_space": rounded(reg["fraction"]),
            "box": None if reg["box"] is None else
            {vn[j]: [rounded(reg["box"][j][0]), rounded(reg["box"][j][1])] for j in range(2)},
            "objective_margin": reg["margin"], "constraint_margin": reg["constraint_margin"],
            "definition": f"{spec.objective} <= optimum + {reg['margin']:g} |optimum| and "
                          f"every constrained response <= (1 - {reg['constraint_margin']:g})"
                          " x its limit"}
        timings["maps"] += time.perf_counter() - t0
    return maps_index, regions


def _constraints_table(spec: StudySpec, limits_seen: dict[str, list[float]]
                       ) -> list[dict[str, Any]]:
    out = []
    for c in spec.constraints:
        item: dict[str, Any] = {"response": c.response, "label": c.label, "max": c.max,
                                "max_from": c.max_from}
        if c.max_from:
            seen = limits_seen.get(c.max_from, [])
            item["limit_from_cases"] = ({"min": rounded(min(seen)), "max": rounded(max(seen))}
                                        if seen else None)
        out.append(item)
    return out


def traffic_table(spec: StudySpec, optimum: dict[str, Any]) -> list[dict[str, Any]]:
    """``summary.json["traffic"]``: per member of a mixed-traffic study its tonnage share, its
    wear number at the study's optimum (re-simulated, or the surrogate's when it was not) and
    whether each of its limits (Y/Q, sum-Y with its own axle load, cant deficiency and excess)
    holds there."""
    from railwear.study.traffic import weights

    vals = optimum.get("simulated") or optimum.get("surrogate") or {}
    source = "simulated" if optimum.get("simulated") else "surrogate"
    w = weights(spec.traffic)
    out = []
    for m in spec.traffic:
        mine = [c for c in spec.constraints if c.response.endswith(f"@{m.name}")]
        checks = {}
        for c in mine:
            v = vals.get(c.response)
            lim = c.max if c.max is not None else vals.get(c.max_from)
            checks[c.response.split("@")[0]] = (None if v is None or lim is None
                                                else bool(v <= lim))
        out.append({"member": m.name, "vehicle": m.vehicle or full_case(spec.scenario)["vehicle"],
                    "speed_kmh": m.speed_kmh, "share": rounded(w[m.name]),
                    "optimum_wear_number_N": vals.get(f"wear_number_N@{m.name}"),
                    "limits_ok": all(v is True for v in checks.values()), "limits": checks,
                    "values_from": source})
    return out


def optimum_table(optima: list[LevelOptimum]) -> dict[str, Any]:
    """``summary.json["optimum"]``: the best level's optimum (feasible first, then the lowest
    objective), ``by_level`` every level's, then the best one's re-simulation keys."""
    if not optima:
        return {"by_level": {}}
    best = min(optima, key=LevelOptimum.sort_key)
    top = {k: v for k, v in best.to_dict().items() if k not in best.extra}
    top["by_level"] = {o.label: o.to_dict() for o in optima}
    top.update(best.extra)
    return top


def _same_case(item_case: dict[str, Any], e: PlannedCase) -> bool:
    for k, v in item_case.items():
        if k in e.values:
            if abs(float(v) - e.values[k]) > 1e-12:
                return False
        elif k in e.factor:
            if v != e.factor[k]:
                return False
    return True


def resimulate(spec: StudySpec, optima: list[LevelOptimum], store: CaseStore,
               entries: list[PlannedCase]) -> None:
    """Fill each level's optimum with its re-simulated responses (or the reason there are
    none) and the surrogate's relative error against them."""
    rows = store.finished(e.key for e in entries)
    by_label = {o.label: o for o in optima}
    for e in entries:
        lo_opt = by_label.get(e.level)
        if lo_opt is None:
            continue
        row = rows.get(e.key)
        lo_opt.extra["key"] = e.key
        lo_opt.extra["history_file"] = row.history_file if row else None
        if row is None or not row.done:
            lo_opt.simulated = None
            lo_opt.extra["simulated_error"] = row.error if row else "not run"
            continue
        sim = {r: rounded(row.response(r)) for r in spec.responses}
        lo_opt.simulated = sim
        lo_opt.extra["indicators"] = _indicators(row)
        lo_opt.extra["surrogate_vs_simulated_rel"] = {
            r: rounded((lo_opt.surrogate[r] - sim[r]) / abs(sim[r]))
            if sim.get(r) not in (None, 0) else None for r in spec.responses}


def _npz_bytes(arrays: dict[str, np.ndarray]) -> bytes:
    import io

    buf = io.BytesIO()
    np.savez_compressed(buf, **arrays)
    return buf.getvalue()


def _provenance(spec: StudySpec) -> dict[str, Any]:
    import pymoo
    import scipy
    import smt

    from railwear.provenance import plain, scenario_hash

    base = provenance(None, seed=spec.seed)
    # the base scenario of every case (the design variables and factors at the scenario's own
    # values): what the study studied, echoed for the report's header, and its own hash (the
    # study hash covers the whole study file)
    scenario = full_case(spec.scenario)
    return {
        **base, "railwear_version": __version__, "python": platform.python_version(),
        "scenario": plain(scenario), "scenario_hash": scenario_hash(scenario),
        "study_hash": spec.study_hash(), "evaluator": spec.evaluator.identity(),
        "seeds": {"study": spec.seed, "sampling": spec.sampling["seed"],
                  "optimisation": spec.optimisation["seed"], "smt_krg": KRIGING_SEED},
        "libraries": {"smt": smt.__version__, "pymoo": pymoo.__version__,
                      "scipy": scipy.__version__, "numpy": np.__version__},
        "cases": "every case is keyed in cases.sqlite by the hash of its full scenario, the "
                 "evaluator and railwear's version; plan.json maps roles to keys",
    }


def read_summary(folder: str | Path) -> dict[str, Any]:
    """``summary.json`` of a study folder as its JSON document (keys: docs/study.md)."""
    from railwear.study.folder_data import check_summary, read_json_table

    p = Path(folder) / SUMMARY_NAME
    if not p.is_file():
        raise InputError(f"study folder {str(folder)!r}: no {SUMMARY_NAME}; run "
                         "'railwear study run STUDY.toml --out DIR' first")
    return check_summary(read_json_table(p, f"{p}"), f"{p}")


def load_summary(folder: str | Path) -> StudySummary:
    """``summary.json`` of a study folder as a :class:`StudySummary`."""
    return StudySummary.from_dict(read_summary(folder))


def _read_spec(folder: str | Path):
    """The study specification recorded in ``folder``'s study.json."""
    from railwear.study.folder_data import read_json_table
    from railwear.study.studyfile import study_from_dict

    p = Path(folder) / STUDY_NAME
    if not p.is_file():
        raise InputError(f"study folder {str(folder)!r}: no {STUDY_NAME} (not a study folder)")
    meta = read_json_table(p, str(p))
    if not isinstance(meta.get("study"), dict):
        raise InputError(f"{p}: study is not a table (not written by railwear)")
    base_dir = meta.get("base_dir", ".")
    if not isinstance(base_dir, str):
        raise InputError(f"{p}: base_dir is not a path")
    return study_from_dict(meta["study"], base_dir=base_dir, quick=bool(meta.get("quick")))


def _identity_differences(a: dict[str, Any], b: dict[str, Any], prefix: str = "") -> list[str]:
    """The keys (dotted) whose values differ between two evaluator identities."""
    out = []
    for k in sorted(set(a) | set(b)):
        va, vb = a.get(k), b.get(k)
        if isinstance(va, dict) and isinstance(vb, dict):
            out += _identity_differences(va, vb, f"{prefix}{k}.")
        elif va != vb:
            out.append(f"{prefix}{k}")
    return out


def _input_hashes_by_field(plan: list[PlannedCase]) -> dict[str, set[str]]:
    """{input field: the content hashes its planned cases read}."""
    out: dict[str, set[str]] = {}
    for e in plan:
        for k, v in e.inputs.items():
            out.setdefault(k, set()).add(v["sha256"])
    return out


def study_differences(folder: str | Path, against: str | Path) -> list[str]:
    """What makes the study in ``against`` another problem than the one in ``folder``, beyond
    the design variables: a different evaluator identity (its name, options, traffic members)
    or input files of different content (the vehicle, track, profiles, a member's vehicle), as
    one phrase each (issue 21 item 1)."""
    mine, other = _read_spec(folder), _read_spec(against)
    out = [f"evaluator {k}" for k in _identity_differences(mine.evaluator.identity(),
                                                           other.evaluator.identity())]
    a = _input_hashes_by_field(read_planned_cases(folder))
    b = _input_hashes_by_field(read_planned_cases(against))
    for k in sorted(set(a) | set(b)):
        if a.get(k) != b.get(k):
            out.append(f"input file {k} (" + ("absent" if k not in a else "content differs")
                       + (" in " + str(against) if k not in b else "") + ")")
    return out


def crosscheck(folder: str | Path, against: str | Path,
               responses: list[str] | None = None, *, force: bool = False) -> dict[str, Any]:
    """The surrogates of the study in ``folder``, refitted from its finished sample cases,
    against every finished sample case of the study in ``against`` (e.g. an adaptive study
    against the full grid of the same scenario): per factor level and response the number of
    layouts, the largest and the RMS relative error (surrogate - simulated) / |simulated|, and
    the best layout of ``against`` beside the surrogate's value there. Only layouts of the same
    factor levels and inside the design space count; a case of ``against`` whose scenario
    differs from the study's (other than the design variables and factors) is refused, since
    its responses belong to another problem, and so is a study with another evaluator identity
    or input files of other content (:func:`study_differences`), unless ``force``: the result
    then lists them under ``differences``."""
    diffs = study_differences(folder, against)
    if diffs and not force:
        raise InputError(f"crosscheck: {against} is another problem: it differs in "
                         f"{'; '.join(diffs[:6])} (--force compares anyway)")
    spec = _read_spec(folder)
    plan = read_planned_cases(folder)
    with CaseStore(folder, readonly=True) as st:
        rows = st.finished(e.key for e in plan)
    fits, _ = fit(spec, plan, rows, {}, {})
    other = read_planned_cases(against)
    with CaseStore(against, readonly=True) as st:
        orows = st.finished(e.key for e in other)
    vn = spec.variable_names
    out: dict[str, Any] = {"study": spec.name, "against": str(against), "by_level": {},
                           "differences": diffs}
    for lf in fits:
        cases = [(e, orows[e.key]) for e in other if e.role == "sample" and e.level == lf.label
                 and e.key in orows and orows[e.key].done]
        for e, _ in cases:
            mine = full_case({**spec.scenario, **e.factor, **e.values})
            diff = [k for k, v in mine.items() if e.case.get(k) != v]
            if diff:
                raise InputError(f"crosscheck: {against} case {e.key} differs from the study "
                                 f"in {', '.join(diff[:5])}; its responses are another "
                                 "problem's")
        lvl: dict[str, Any] = {}
        for r in responses or [spec.objective]:
            pts = [(e.values, row.response(r)) for e, row in cases
                   if row.response(r) is not None and r in lf.models]
            if not pts:
                continue
            x = np.array([[v[k] for k in vn] for v, _ in pts])
            y = np.array([w for _, w in pts], float)
            rel = (lf.models[r].predict(x) - y) / np.abs(y)
            i = int(np.argmin(y))
            lvl[r] = {"n_layouts": len(y), "max_abs_rel_error": rounded(float(np.max(
                np.abs(rel)))), "rms_rel_error": rounded(float(np.sqrt(np.mean(rel ** 2)))),
                "best_simulated": {**{k: rounded(float(x[i, j])) for j, k in enumerate(vn)},
                                   r: rounded(float(y[i])),
                                   "surrogate": rounded(float(lf.models[r].predict(
                                       x[i:i + 1])[0]))},
                "n_fit_points": len(lf.models[r].y)}
        out["by_level"][lf.label] = lvl
    return out
