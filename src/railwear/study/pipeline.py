"""The study chain: plan -> resumable sweep -> Kriging -> validation -> PSO -> summary.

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
  ``optimal_line``, ``optimum``, ``timings_s``) plus validation, comparison, region, checks and
  provenance. Apart from ``timings_s`` and ``runner`` it depends only on the study and the
  finished cases, so an interrupted and resumed study ends with the same summary.
"""

from __future__ import annotations

import json
import platform
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from railwear import __version__
from railwear.errors import InputError
from railwear.provenance import provenance
from railwear.study import optimise as opt
from railwear.study.history import HISTORY_SUFFIX
from railwear.study.progress import Progress
from railwear.study.runners import make_runner
from railwear.study.sampling import design_points
from railwear.study.store import CaseStore, atomic_write_bytes, atomic_write_text, case_key
from railwear.study.store import write_plan as _write_plan
from railwear.study.studyfile import StudySpec, full_case, level_label
from railwear.study.surrogate import KrigingModel, grid_axes

SUMMARY_NAME = "summary.json"
STUDY_NAME = "study.json"
HISTORY_ROLES = ("comparison", "optimum")


# --------------------------------------------------------------------------- planning
def _entry(spec: StudySpec, role: str, level: dict[str, Any], values: dict[str, Any],
           name: str = "") -> dict[str, Any]:
    case = full_case({**spec.scenario, **level, **values})
    inputs = case_inputs(case)
    return {"key": case_key(case, spec.evaluator.identity(), inputs), "role": role,
            "level": level_label(level), "factor": dict(level),
            "values": {k: values[k] for k in spec.variable_names if k in values},
            "name": name, "case": case, "inputs": inputs}


def case_inputs(case: dict[str, Any]) -> dict[str, dict[str, str]]:
    """The content hashes of the files a case reads (:meth:`Scenario.input_hashes`)."""
    from railwear.scenario import Scenario

    return Scenario.from_dict(case).input_hashes()


def stale_entries(plan: list[dict[str, Any]]) -> list[tuple[dict[str, Any], list[str]]]:
    """Planned cases whose input files changed (or vanished) since they were planned: each
    with the changed fields ("vehicle (path)", ...). Their stored results belong to the old
    inputs; the next run computes them anew."""
    from railwear.provenance import file_sha256

    seen: dict[str, str | None] = {}
    out = []
    for e in plan:
        changed = []
        for field_, ref in (e.get("inputs") or {}).items():
            path = ref["path"]
            if path not in seen:
                try:
                    seen[path] = file_sha256(path)
                except OSError:
                    seen[path] = None
            if seen[path] != ref["sha256"]:
                changed.append(f"{field_} ({path})")
        if changed:
            out.append((e, changed))
    return out


def build_plan(spec: StudySpec) -> list[dict[str, Any]]:
    """Every case of the study: the sampling plan for each factor level, then the validation
    and comparison cases. Deterministic order."""
    vn = spec.variable_names
    lo = [v.lo for v in spec.variables]
    hi = [v.hi for v in spec.variables]
    s = spec.sampling
    pts = None
    if s["plan"] == "list":
        pts = [[p[k] for k in vn] for p in s["points"]]
    x = design_points(s["plan"], lo=lo, hi=hi, levels=[v.levels for v in spec.variables],
                      n=s.get("n"), seed=s["seed"], points=pts)
    plan: list[dict[str, Any]] = []
    for level in spec.factor_levels():
        for row in x:
            plan.append(_entry(spec, "sample", level, dict(zip(vn, map(float, row), strict=True))))
    for role, items in (("validation", spec.validation), ("comparison", spec.comparison)):
        for item in items:
            c = dict(item["case"])
            level = {f: c.pop(f) for f in spec.factors}
            plan.append(_entry(spec, role, level, c, item.get("name", "")))
    return plan


# --------------------------------------------------------------------------- sweep
def sweep(store: CaseStore, entries: list[dict[str, Any]], runner: Any, run_id: str,
          out: Path, *, progress: bool = True, retry_failed: bool = False) -> dict[str, Any]:
    """Run every planned case that is not in the store; each result is stored as it finishes."""
    cases: dict[str, dict[str, Any]] = {}
    want: dict[str, bool] = {}
    for e in entries:
        cases.setdefault(e["key"], e["case"])
        want[e["key"]] = want.get(e["key"], False) or e["role"] in HISTORY_ROLES
    stored = {k: r["status"] for k, r in store.rows(cases).items()}
    todo = [(k, cases[k], want[k]) for k in cases
            if k not in stored or (retry_failed and stored[k] == "failed")]
    bar = Progress(len(cases), len(cases) - len(todo), enabled=progress)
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


# --------------------------------------------------------------------------- analysis helpers
def _fit_level(spec: StudySpec, rows: list[dict[str, Any]], lo: np.ndarray, hi: np.ndarray
               ) -> tuple[dict[str, KrigingModel], dict[str, float]]:
    vn = spec.variable_names
    models: dict[str, KrigingModel] = {}
    times: dict[str, float] = {}
    for r in spec.responses:
        good = [row for row in rows if r in row["responses"]]
        x = np.array([[row["values"][k] for k in vn] for row in good], float)
        y = np.array([row["responses"][r] for row in good], float)
        m = KrigingModel.fit(r, x, y, lo, hi, hyper_opt=spec.surrogate["hyper_opt"],
                             n_start=spec.surrogate["n_start"], seed=41,
                             eval_noise=spec.surrogate["eval_noise"])
        models[r] = m
        times[r] = m.fit_s
    return models, times


def _problem(spec: StudySpec, models: dict[str, KrigingModel], lo: np.ndarray,
             hi: np.ndarray) -> opt.SurrogateProblem:
    cons = []
    for c in spec.constraints:
        limit: float | KrigingModel = c.max if c.max is not None else models[c.max_from]
        if isinstance(limit, KrigingModel) and limit.constant is not None:
            limit = limit.constant
        cons.append((c.label or c.describe(), models[c.response], limit))
    return opt.SurrogateProblem(models[spec.objective], cons, lo, hi)


def _values(spec: StudySpec, x: Any) -> dict[str, float]:
    return {k: float(v) for k, v in zip(spec.variable_names, x, strict=True)}


def _r(x: float | None, nd: int = 12) -> float | None:
    """Round for the summary (stable text, no spurious last-digit noise)."""
    return None if x is None else float(f"{x:.{nd}g}")


# --------------------------------------------------------------------------- main entry
def run_study(spec: StudySpec, out: str | Path, *, workers: int | None = None,
              scheduler: str | None = None, runner: Any = None, progress: bool = True,
              retry_failed: bool = False, command: str = "") -> dict[str, Any]:
    """Run (or resume) the study into folder ``out`` and return the summary (also written to
    ``out/summary.json``)."""
    t_all = time.perf_counter()
    out = Path(out)
    ev = spec.evaluator
    ev.check_available()
    plan = build_plan(spec)
    runner = runner or make_runner(ev, workers=workers, scheduler=scheduler)
    if hasattr(runner, "check"):
        runner.check()  # e.g. an unreachable Dask scheduler, before anything is written
    # the store first: a locked, damaged or read-only folder stops here, before the study's
    # files are rewritten
    with CaseStore(out, lock=True) as store:
        return _run_locked(spec, out, plan, runner, store, t_all, progress, retry_failed,
                           command)


def _run_locked(spec: StudySpec, out: Path, plan: list[dict[str, Any]], runner: Any,
                store: CaseStore, t_all: float, progress: bool, retry_failed: bool,
                command: str) -> dict[str, Any]:
    ev = spec.evaluator
    prev = out / STUDY_NAME
    if prev.is_file():
        try:
            old = json.loads(prev.read_text())
        except ValueError:
            old = {}
        if old.get("study_hash") not in (None, spec.study_hash()):
            print(f"note: {out} held another study ({old.get('name')!r}, hash "
                  f"{old.get('study_hash')}); finished cases identical to this study's are "
                  "reused, the others stay in the store unused", file=sys.stderr)
    atomic_write_text(out / STUDY_NAME, json.dumps(
        {"name": spec.name, "study_hash": spec.study_hash(), "quick": spec.quick,
         "base_dir": spec.base_dir, "evaluator": ev.identity(), "study": spec.raw},
        indent=1, default=str))
    _write_plan(out, plan)
    timings: dict[str, Any] = {}
    # the store is open (and locked) for the whole run
    run_id = store.start_run(command)
    sw = sweep(store, plan, runner, run_id, out, progress=progress,
               retry_failed=retry_failed)
    timings["sweep"] = sw["wall_s"]
    timings["cases_computed"] = sw["n_computed"]
    summary, extra = analyse(spec, plan, store, out, timings)
    # re-simulate the optimum of every factor level
    t0 = time.perf_counter()
    if extra["optima"] and getattr(ev, "name", "") != "csv":
        opt_entries = [_entry(spec, "optimum", lv, vals, f"optimum {level_label(lv)}")
                       for lv, vals in extra["optima"]]
        plan = plan + opt_entries
        _write_plan(out, plan)
        sw2 = sweep(store, opt_entries, runner, run_id, out, progress=False,
                    retry_failed=retry_failed)
        timings["cases_computed"] += sw2["n_computed"]
        _fill_resimulation(spec, summary, store, opt_entries)
    elif extra["optima"]:
        summary["optimum"]["simulated_note"] = ("not re-simulated: the responses were "
                                                "imported from a CSV file")
    timings["resimulation"] = time.perf_counter() - t0
    keys = list(dict.fromkeys(e["key"] for e in plan))
    st = store.status_of(keys)
    summary["n_cases"] = len(keys)
    summary["n_failed"] = st["failed"]
    summary["n_done"] = st["done"]
    summary["n_pending"] = st["pending"]
    timings["total"] = time.perf_counter() - t_all
    summary["timings_s"] = timings
    summary["runner"] = runner.describe()
    ordered = {k: summary[k] for k in ("n_cases", "n_failed", "n_done", "n_pending",
                                       "surrogate", "optimal_line", "optimum")}
    ordered.update({k: v for k, v in summary.items() if k not in ordered})
    atomic_write_text(out / SUMMARY_NAME, json.dumps(ordered, indent=1, default=str))
    return ordered


def analyse(spec: StudySpec, plan: list[dict[str, Any]], store: CaseStore, out: Path,
            timings: dict[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """Fit, validate, optimise from the finished cases; write the maps; build the summary."""
    vn = spec.variable_names
    lo = np.array([v.lo for v in spec.variables])
    hi = np.array([v.hi for v in spec.variables])
    rows = store.rows(e["key"] for e in plan)
    o = spec.optimisation
    line_var, opt_var = o["line_variable"], o["variable"]
    two_d = len(vn) == 2 and line_var is not None
    surrogate: dict[str, Any] = {r: {"loo_rmse": None, "validation_max_rel_error": None,
                                     "by_level": {}} for r in spec.responses}
    optimal_line: list[dict[str, Any]] = []
    optimum_by_level: dict[str, Any] = {}
    regions: dict[str, Any] = {}
    checks: dict[str, Any] = {"agreement_rel": opt.AGREEMENT_REL, "optimal_line": {},
                              "optimum": {}}
    validation_out: list[dict[str, Any]] = []
    comparison_out: list[dict[str, Any]] = []
    maps_index: list[dict[str, Any]] = []
    failed = [{"key": e["key"], "role": e["role"], "level": e["level"], "values": e["values"],
               "error": rows[e["key"]]["error"]}
              for e in plan if e["key"] in rows and rows[e["key"]]["status"] == "failed"]
    limits_seen: dict[str, list[float]] = {}
    optima: list[tuple[dict[str, Any], dict[str, float]]] = []
    fit_t: dict[str, dict[str, float]] = {}
    t_line = t_opt = t_maps = 0.0
    models_by_level: dict[str, dict[str, KrigingModel]] = {}

    for li, level in enumerate(spec.factor_levels()):
        label = level_label(level)
        train = []
        for e in plan:
            if e["role"] == "sample" and e["level"] == label:
                r = rows.get(e["key"])
                if r is not None and r["status"] == "done":
                    train.append({"values": e["values"], "responses": r["responses"]})
        for c in spec.constraints:
            if c.max_from:
                limits_seen.setdefault(c.max_from, []).extend(
                    t["responses"][c.max_from] for t in train if c.max_from in t["responses"])
        if len(train) < 2:
            surrogate_note = f"level {label}: only {len(train)} finished sample cases"
            checks.setdefault("notes", []).append(surrogate_note)
            continue
        models, ft = _fit_level(spec, train, lo, hi)
        models_by_level[label] = models
        fit_t[label] = ft
        for r, m in models.items():
            rng = float(np.ptp(m.y))
            surrogate[r]["by_level"][label] = {
                "n_points": int(len(m.y)), "loo_rmse": _r(m.loo_rmse()),
                "loo_nrmse": _r(m.loo_rmse() / rng) if rng > 0 else 0.0,
                "theta": None if m.theta is None else [_r(t) for t in m.theta],
                "noise": _r(m.noise),
                "constant": _r(m.constant), "validation_max_rel_error": None}
        # validation table (study Table 2)
        for e in plan:
            if e["role"] != "validation" or e["level"] != label:
                continue
            x = np.array([[e["values"][k] for k in vn]])
            row = rows.get(e["key"])
            item = next(v for v in spec.validation if _same_case(v["case"], e, spec))
            entry: dict[str, Any] = {"level": label, **dict(level), **e["values"],
                                     "key": e["key"],
                                     "status": row["status"] if row else "pending",
                                     "source": item["source"], "responses": {}}
            for r, m in models.items():
                pred = float(m.predict(x)[0])
                sim = row["responses"].get(r) if row and row["responses"] else None
                rel = None if sim is None or sim == 0 else (pred - sim) / abs(sim)
                entry["responses"][r] = {
                    "surrogate": _r(pred), "simulated": _r(sim), "rel_error": _r(rel),
                    "rmse": _r(float(np.sqrt(m.mse(x)[0]))),
                    "reference": item["reference"].get(r),
                    "surrogate_reference": item["surrogate_reference"].get(r)}
                if rel is not None:
                    bl = surrogate[r]["by_level"][label]
                    prev = bl["validation_max_rel_error"]
                    bl["validation_max_rel_error"] = _r(max(abs(rel), prev or 0.0))
            validation_out.append(entry)
        # comparison table (study Table 3): surrogate predictions beside the simulation
        for e in plan:
            if e["role"] != "comparison" or e["level"] != label:
                continue
            row = rows.get(e["key"])
            item = next(c for c in spec.comparison if c["name"] == e["name"])
            x = np.array([[e["values"][k] for k in vn]])
            comparison_out.append({
                "name": e["name"], "level": label, **dict(level), **e["values"],
                "key": e["key"], "status": row["status"] if row else "pending",
                "history_file": row["history_file"] if row else None,
                "source": item["source"],
                "responses": {r: {"simulated": _r((row["responses"] or {}).get(r))
                                  if row else None,
                                  "surrogate": _r(float(models[r].predict(x)[0])),
                                  "reference": item["reference"].get(r)}
                              for r in spec.responses}})
        problem = _problem(spec, models, lo, hi)
        seed = o["seed"]
        lvl_opt: dict[str, Any] = {}
        if two_d:
            il, iv = vn.index(line_var), vn.index(opt_var)
            line_vals = np.linspace(lo[il], hi[il], o["line_points"])
            t0 = time.perf_counter()
            line = opt.optimal_line(problem, il, iv, line_vals, pop_size=o["pop_size"],
                                    n_gen=o["n_gen"], seed=seed,
                                    bruteforce_points=o["bruteforce_points"])
            t_line += time.perf_counter() - t0
            worst = 0.0
            for a in line:
                b = a["bruteforce"]
                if a["rel_diff"] is not None:
                    worst = max(worst, abs(a["rel_diff"]))
                elif a["feasible"] != b["feasible"]:
                    worst = float("inf")
                optimal_line.append({
                    line_var: _r(a["line"]), opt_var: _r(a["x"]), spec.objective: _r(a["f"]),
                    "feasible": bool(a["feasible"]), "level": label, **dict(level),
                    "bruteforce": {opt_var: _r(b["x"]), spec.objective: _r(b["f"]),
                                   "feasible": bool(b["feasible"])},
                    "pso_restarted": bool(a["restarted"])})
            checks["optimal_line"][label] = {
                "max_rel_diff_vs_bruteforce": _r(worst) if np.isfinite(worst) else "inf",
                "agree": bool(all(a["agree"] for a in line)),
                "n_restarted": int(sum(a["restarted"] for a in line))}
        t0 = time.perf_counter()
        po = opt.optimum(problem, pop_size=o["pop_size_2d"], n_gen=o["n_gen_2d"], seed=seed,
                         swarms=o["swarms"], bruteforce_points=o["bruteforce_points_2d"])
        t_opt += time.perf_counter() - t0
        bo = po["bruteforce"] or {"x": None, "f": None, "feasible": None}
        x_opt = np.array([po["x"]])
        lvl_opt = {
            "level": label, **dict(level), **{k: _r(v) for k, v in _values(spec, po["x"]).items()},
            spec.objective: _r(po["f"]), "feasible": bool(po["feasible"]),
            "surrogate": {r: _r(float(m.predict(x_opt)[0])) for r, m in models.items()},
            "surrogate_rmse": {r: _r(float(np.sqrt(m.mse(x_opt)[0])))
                               for r, m in models.items()},
            "bruteforce": {**({k: _r(v) for k, v in _values(spec, bo["x"]).items()}
                              if bo["x"] is not None else {}),
                           spec.objective: _r(bo["f"]), "feasible": bo["feasible"]},
            "simulated": None}
        checks["optimum"][label] = {
            "rel_diff_vs_bruteforce": _r(po["rel_diff"]), "agree": po["agree"],
            "pso_first_pass": _r(po["first_pass_f"]), "pso_restarted": po["restarted"]}
        optimum_by_level[label] = lvl_opt
        optima.append((level, _values(spec, po["x"])))
        # maps, region
        if two_d:
            t0 = time.perf_counter()
            n = spec.surrogate["map_points"]
            axes = grid_axes(lo, hi, n)
            a0, a1 = np.meshgrid(axes[0], axes[1])
            pts = np.column_stack([a0.ravel(), a1.ravel()])
            arrays: dict[str, np.ndarray] = {"axis0": axes[0], "axis1": axes[1],
                                             "train": np.array([[t["values"][k] for k in vn]
                                                                for t in train])}
            for r, m in models.items():
                arrays[f"mean__{r}"] = m.predict(pts).reshape(a0.shape)
                arrays[f"rmse__{r}"] = np.sqrt(m.mse(pts)).reshape(a0.shape)
            reg = opt.optimal_region(problem, po["f"],
                                     margin=o["region_margin"],
                                     constraint_margin=o["constraint_margin"], n=n)
            arrays["region"] = reg["mask"]
            g = problem.g(pts)
            arrays["feasible"] = (np.all(g <= 0, axis=1) if g.shape[1]
                                  else np.ones(len(pts), bool)).reshape(a0.shape)
            lv_line = [p for p in optimal_line if p["level"] == label]
            arrays["line"] = np.array([[p[vn[0]], p[vn[1]]] for p in lv_line], float)
            arrays["line_feasible"] = np.array([p["feasible"] for p in lv_line], bool)
            arrays["optimum"] = np.array(po["x"], float)
            fname = f"maps_{li}.npz"
            buf = _npz_bytes(arrays)
            atomic_write_bytes(out / fname, buf)
            maps_index.append({"level": label, "file": fname, "variables": vn})
            regions[label] = {
                "fraction_of_design_space": _r(reg["fraction"]),
                "box": None if reg["box"] is None else
                {vn[j]: [_r(reg["box"][j][0]), _r(reg["box"][j][1])] for j in range(2)},
                "objective_margin": reg["margin"], "constraint_margin": reg["constraint_margin"],
                "definition": f"{spec.objective} <= optimum + {reg['margin']:g} |optimum| and "
                              f"every constrained response <= (1 - {reg['constraint_margin']:g})"
                              " x its limit"}
            t_maps += time.perf_counter() - t0

    for r in spec.responses:
        bl = surrogate[r]["by_level"]
        loos = [v["loo_rmse"] for v in bl.values() if v["loo_rmse"] is not None]
        vals = [v["validation_max_rel_error"] for v in bl.values()
                if v["validation_max_rel_error"] is not None]
        surrogate[r]["loo_rmse"] = max(loos) if loos else None
        surrogate[r]["validation_max_rel_error"] = max(vals) if vals else None

    best = None
    for v in optimum_by_level.values():
        key = (not v["feasible"], v[spec.objective])
        if best is None or key < best[0]:
            best = (key, v)
    optimum = dict(best[1]) if best else {}
    optimum["by_level"] = optimum_by_level
    timings["fit"] = fit_t
    timings["fit_max_per_response"] = max((t for d in fit_t.values() for t in d.values()),
                                          default=0.0)
    timings["optimal_line"] = t_line
    timings["optimum_pso"] = t_opt
    timings["maps"] = t_maps

    constraints_out = []
    for c in spec.constraints:
        item = {"response": c.response, "label": c.label, "max": c.max, "max_from": c.max_from}
        if c.max_from:
            seen = limits_seen.get(c.max_from, [])
            item["limit_from_cases"] = ({"min": _r(min(seen)), "max": _r(max(seen))}
                                        if seen else None)
        constraints_out.append(item)

    summary: dict[str, Any] = {
        "study": spec.name, "quick": spec.quick, "objective": spec.objective,
        "variables": [{"name": v.name, "min": v.lo, "max": v.hi, "levels": v.levels}
                      for v in spec.variables],
        "factors": spec.factors, "responses": spec.responses,
        "sampling": {k: v for k, v in spec.sampling.items() if k != "points"},
        "constraints": constraints_out,
        "surrogate": surrogate, "optimal_line": optimal_line, "optimum": optimum,
        "optimal_region": regions, "validation": validation_out,
        "comparison": comparison_out, "failed_cases": failed, "checks": checks,
        "maps": maps_index,
        "optimisation": {k: v for k, v in o.items()},
        "provenance": _provenance(spec),
    }
    return summary, {"optima": optima, "models": models_by_level}


def _same_case(item_case: dict[str, Any], e: dict[str, Any], spec: StudySpec) -> bool:
    for k, v in item_case.items():
        if k in e["values"]:
            if abs(float(v) - e["values"][k]) > 1e-12:
                return False
        elif k in e["factor"]:
            if v != e["factor"][k]:
                return False
    return True


def _fill_resimulation(spec: StudySpec, summary: dict[str, Any], store: CaseStore,
                       entries: list[dict[str, Any]]) -> None:
    rows = store.rows(e["key"] for e in entries)
    byl = summary["optimum"]["by_level"]
    for e in entries:
        lv = byl.get(e["level"])
        row = rows.get(e["key"])
        if lv is None:
            continue
        lv["key"] = e["key"]
        lv["history_file"] = row["history_file"] if row else None
        if row is None or row["status"] != "done":
            lv["simulated"] = None
            lv["simulated_error"] = row["error"] if row else "not run"
            continue
        sim = {r: _r(row["responses"].get(r)) for r in spec.responses}
        lv["simulated"] = sim
        lv["surrogate_vs_simulated_rel"] = {
            r: _r((lv["surrogate"][r] - sim[r]) / abs(sim[r]))
            if sim.get(r) not in (None, 0) else None for r in spec.responses}
    level = summary["optimum"].get("level")
    if level in byl:
        for k in ("key", "history_file", "simulated", "simulated_error",
                  "surrogate_vs_simulated_rel"):
            if k in byl[level]:
                summary["optimum"][k] = byl[level][k]


def _npz_bytes(arrays: dict[str, np.ndarray]) -> bytes:
    import io

    buf = io.BytesIO()
    np.savez_compressed(buf, **arrays)
    return buf.getvalue()


def _provenance(spec: StudySpec) -> dict[str, Any]:
    import pymoo
    import scipy
    import smt

    base = provenance({"study": spec.raw, "evaluator": spec.evaluator.identity()},
                      seed=spec.seed)
    return {
        **base, "railwear_version": __version__, "python": platform.python_version(),
        "study_hash": spec.study_hash(), "evaluator": spec.evaluator.identity(),
        "seeds": {"study": spec.seed, "sampling": spec.sampling["seed"],
                  "optimisation": spec.optimisation["seed"], "smt_krg": 41},
        "libraries": {"smt": smt.__version__, "pymoo": pymoo.__version__,
                      "scipy": scipy.__version__, "numpy": np.__version__},
        "cases": "every case is keyed in cases.sqlite by the hash of its full scenario, the "
                 "evaluator and railwear's version; plan.json maps roles to keys",
    }


def read_summary(folder: str | Path) -> dict[str, Any]:
    p = Path(folder) / SUMMARY_NAME
    if not p.is_file():
        raise InputError(f"study folder {str(folder)!r}: no {SUMMARY_NAME}; run "
                         "'railwear study run STUDY.toml --out DIR' first")
    return json.loads(p.read_text())
