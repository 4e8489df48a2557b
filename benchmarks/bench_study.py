"""Benchmark of the layout-study pipeline (issue 5).

Figures:
- sweep overhead per case (store + scheduling), serial and 2 local processes, on a trivial
  analytic evaluator (its own cost is ~10 us, so the time per case is the overhead); goal <= 5 ms;
- Kriging fit time per response for 441 points (21 x 21 grid, study defaults); goal <= 3 s;
- optimal-line time: 41 gauges, PSO per gauge with brute-force check, two constraints, on
  441-point surrogates; goal <= 2 s;
- projected time of the full paper study (2 x 441 + 8 + 2 + 2 runs) on 2 cores from the
  measured per-run time of the simulator (or from --per-run-s when it is not available).

Prints the figures; the last line is JSON. ``--quick`` uses fewer sweep cases.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from railwear.study import optimise as opt
from railwear.study.evaluators import ConstrainedBraninEvaluator, simulator_available
from railwear.study.pipeline import sweep
from railwear.study.runners import ProcessRunner, SerialRunner
from railwear.study.sampling import full_grid, scale
from railwear.study.store import CaseStore, case_key
from railwear.study.studyfile import full_case
from railwear.study.surrogate import KrigingModel

PAPER_RUNS = 2 * 441 + 8 + 2 + 2


def bench_sweep(n: int, runner_name: str) -> float:
    ev = ConstrainedBraninEvaluator()
    rng = np.random.default_rng(1)
    entries = []
    for s, g in zip(rng.uniform(0.04, 0.12, n), rng.uniform(1.44, 1.46, n), strict=True):
        case = full_case({"superelevation_m": float(s), "gauge_m": float(g)})
        entries.append({"key": case_key(case, ev.identity()), "role": "sample", "case": case})
    runner = SerialRunner(ev) if runner_name == "serial" else ProcessRunner(ev, 2)
    with tempfile.TemporaryDirectory() as d:
        out = Path(d)
        with CaseStore(out) as store:
            run_id = store.start_run("bench")
            res = sweep(store, entries, runner, run_id, out, progress=False)
            assert store.status_of(e["key"] for e in entries)["done"] == n
    return res["wall_s"] / n


def branin_like_responses(x: np.ndarray) -> dict[str, np.ndarray]:
    ev = ConstrainedBraninEvaluator()
    out: dict[str, list[float]] = {}
    for s, g in x:
        for k, v in ev({"superelevation_m": s, "gauge_m": g}).items():
            out.setdefault(k, []).append(v)
    return {k: np.array(v) for k, v in out.items()}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer sweep cases")
    ap.add_argument("--per-run-s", type=float, default=None,
                    help="per-run simulation time [s] for the projection when the simulator "
                         "is not available")
    args = ap.parse_args(argv)
    res: dict[str, object] = {"cpu_count": os.cpu_count(), "quick": args.quick}

    n = 300 if args.quick else 2000
    for name in ("serial", "processes"):
        t = bench_sweep(n if name == "serial" else n // 2, name)
        res[f"sweep_overhead_ms_per_case_{name}"] = round(1e3 * t, 3)
        print(f"sweep overhead per case ({name}, {n if name == 'serial' else n // 2} cases): "
              f"{1e3 * t:.2f} ms (goal <= 5 ms)")

    lo = np.array([0.040, 1.440])
    hi = np.array([0.120, 1.460])
    x = scale(full_grid([21, 21]), lo, hi)
    ys = branin_like_responses(x)
    models = {}
    fit = {}
    for r, y in ys.items():
        m = KrigingModel.fit(r, x, y, lo, hi)
        models[r] = m
        fit[r] = round(m.fit_s, 3)
        kind = "constant model" if m.constant is not None else "SMT KRG, Cobyla, n_start 2"
        print(f"fit {r} on 441 points: {m.fit_s:.2f} s ({kind}) (goal <= 3 s)")
    res["fit_s_441"] = fit
    res["fit_s_441_max_kriging"] = max(fit[r] for r in fit if models[r].constant is None)

    problem = opt.SurrogateProblem(
        models["wear_number_N"],
        [("Y/Q", models["max_Y_over_Q"], 0.8),
         ("sum-Y", models["max_sum_Y_2m_kN"], models["sum_Y_limit_kN"].constant)], lo, hi)
    t0 = time.perf_counter()
    line = opt.optimal_line(problem, 1, 0, np.linspace(1.440, 1.460, 41), pop_size=20,
                            n_gen=40, seed=1, bruteforce_points=1001)
    t_line = time.perf_counter() - t0
    res["optimal_line_s_41_gauges"] = round(t_line, 3)
    res["optimal_line_agree"] = all(e["agree"] for e in line)
    print(f"optimal line, 41 gauges (PSO 20 x 40 + 1001-point check each): {t_line:.2f} s "
          f"(goal <= 2 s); PSO agrees with brute force: {res['optimal_line_agree']}")
    t0 = time.perf_counter()
    o = opt.optimum(problem, pop_size=40, n_gen=80, seed=1, swarms=4, bruteforce_points=401)
    res["optimum_2d_s"] = round(time.perf_counter() - t0, 3)
    print(f"2-D optimum (4 swarms 40 x 80 + 401^2 check): {res['optimum_2d_s']:.2f} s; "
          f"agree: {o['agree']}")

    per_run = args.per_run_s
    source = "--per-run-s"
    if simulator_available():
        from railwear.dynamics import simulate
        from railwear.scenario import Scenario

        length = 200.0 if args.quick else 1000.0
        t0 = time.perf_counter()
        simulate(Scenario(curve_length_m=length))
        t_one = time.perf_counter() - t0
        per_run = t_one * (1000.0 / length) if args.quick else t_one
        source = f"measured ({length:g} m curve{', scaled to 1 km' if args.quick else ''})"
    if per_run is not None:
        proj = PAPER_RUNS * per_run / 2.0
        res["per_run_s"] = round(per_run, 3)
        res["paper_projected_h_2_cores"] = round(proj / 3600.0, 3)
        print(f"paper study: {PAPER_RUNS} runs x {per_run:.1f} s / 2 cores = {proj / 3600:.2f} h"
              f" (per-run time {source})")
    else:
        res["per_run_s"] = None
        res["paper_projected_h_2_cores"] = None
        print("paper study projection: the vehicle simulator is not available in this version; "
              "pass --per-run-s to project")
    print(json.dumps(res))
    return 0


if __name__ == "__main__":
    sys.exit(main())
