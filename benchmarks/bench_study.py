"""Benchmark of the layout-study pipeline (issue 5).

Figures:
- sweep overhead per case (store + scheduling), serial and 2 local processes, on a trivial
  analytic evaluator (its own cost is ~10 us, so the time per case is the overhead); goal <= 5 ms;
- Kriging fit time per response for 441 points (21 x 21 grid, study defaults); goal <= 3 s;
- optimal-line time: 41 gauges, PSO per gauge with brute-force check, two constraints, on
  441-point surrogates; goal <= 2 s;
- projected time of the full paper study (its distinct cases + 2 re-simulated optima) on
  2 cores from the measured per-run time of the simulator (or from --per-run-s when given).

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
from railwear.study.evaluators import ConstrainedBraninEvaluator
from railwear.study.runners import ProcessRunner, SerialRunner
from railwear.study.sampling import full_grid, scale
from railwear.study.store import CaseStore, case_key
from railwear.study.studyfile import full_case
from railwear.study.surrogate import KrigingModel

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def paper_runs() -> int:
    """Distinct cases of examples/paper_375m.toml (2 x 441 + 8 + 2, less the normal track that
    lies on the grid) plus the two re-simulated optima."""
    from railwear.study.pipeline import build_plan
    from railwear.study.studyfile import load_study

    return len({e.key for e in build_plan(load_study(EXAMPLES / "paper_375m.toml"))}) + 2


def bench_sweep(n: int, runner_name: str) -> tuple[float, float]:
    """(steady-state seconds per case, start-up seconds) of a sweep of ``n`` trivial cases.

    Each result is written to a real case store as the pipeline does; the per-case figure is
    the time between the first and the last stored result divided by n - 1 (store + IPC +
    scheduling), the start-up is the time to the first result (pool / forkserver start)."""
    ev = ConstrainedBraninEvaluator()
    rng = np.random.default_rng(1)
    cases = {}
    for s, g in zip(rng.uniform(0.04, 0.12, n), rng.uniform(1.44, 1.46, n), strict=True):
        case = full_case({"superelevation_m": float(s), "gauge_m": float(g)})
        cases[case_key(case, ev.identity())] = case
    runner = SerialRunner(ev) if runner_name == "serial" else ProcessRunner(ev, 2)
    stamps: list[float] = []
    with tempfile.TemporaryDirectory() as d, CaseStore(Path(d)) as store:
        run_id = store.start_run("bench")

        def on_result(key: str, res: dict) -> None:
            store.record(key, res["status"], cases[key], res["responses"], res["error"],
                         res["wall_s"], run_id)
            stamps.append(time.perf_counter())

        t0 = time.perf_counter()
        runner.run([(k, c, False) for k, c in cases.items()], on_result)
        assert store.status_of(cases)["done"] == n
    return (stamps[-1] - stamps[0]) / (n - 1), stamps[0] - t0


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
        per, start = bench_sweep(n, name)
        res[f"sweep_overhead_ms_per_case_{name}"] = round(1e3 * per, 3)
        res[f"sweep_startup_s_{name}"] = round(start, 3)
        print(f"sweep overhead per case ({name}, {n} cases): {1e3 * per:.2f} ms "
              f"(goal <= 5 ms); start-up {start:.2f} s")

    lo = np.array([0.040, 1.440])
    hi = np.array([0.120, 1.460])
    x = scale(full_grid([21, 21]), lo, hi)
    ys = branin_like_responses(x)
    models = {}
    fit = {}
    fit_min = {}
    reps = 2 if args.quick else 3
    for r, y in ys.items():
        times = []
        for _ in range(reps):  # the machine is shared: median and best of repeated fits
            m = KrigingModel.fit(r, x, y, lo, hi)
            times.append(m.fit_s)
        models[r] = m
        fit[r] = round(float(np.median(times)), 3)
        fit_min[r] = round(min(times), 3)
        kind = "constant model" if m.constant is not None else "SMT KRG, Cobyla, n_start 2"
        print(f"fit {r} on 441 points: median {fit[r]:.2f} s, best {fit_min[r]:.2f} s of {reps}"
              f" ({kind}) (goal <= 3 s)")
    res["fit_s_441_median"] = fit
    res["fit_s_441_best"] = fit_min
    res["fit_s_441_max_kriging"] = max(fit[r] for r in fit if models[r].constant is None)
    res["load_average_1min"] = round(os.getloadavg()[0], 2)

    problem = opt.SurrogateProblem(
        models["wear_number_N"],
        [("Y/Q", models["max_Y_over_Q"], 0.8),
         ("sum-Y", models["max_sum_Y_2m_kN"], models["sum_Y_limit_kN"].constant)], lo, hi)
    t0 = time.perf_counter()
    line = opt.optimal_line(problem, 1, 0, np.linspace(1.440, 1.460, 41), pop_size=15,
                            n_gen=20, seed=1, bruteforce_points=1001)
    t_line = time.perf_counter() - t0
    res["optimal_line_s_41_gauges"] = round(t_line, 3)
    res["optimal_line_agree"] = all(e["agree"] for e in line)
    print(f"optimal line, 41 gauges (PSO 15 x 20 + 1001-point check each): {t_line:.2f} s "
          f"(goal <= 2 s); PSO agrees with brute force: {res['optimal_line_agree']}")
    t0 = time.perf_counter()
    o = opt.optimum(problem, pop_size=40, n_gen=60, seed=1, swarms=4, bruteforce_points=401)
    res["optimum_2d_s"] = round(time.perf_counter() - t0, 3)
    print(f"2-D optimum (4 swarms 40 x 60 + 401^2 check): {res['optimum_2d_s']:.2f} s; "
          f"agree: {o['agree']}")

    per_run = args.per_run_s
    source = "--per-run-s"
    if args.per_run_s is None:  # measure one simulation (the simulator is part of railwear)
        from railwear.dynamics.simulate import simulate
        from railwear.scenario import Scenario

        length = 200.0 if args.quick else 1000.0
        t0 = time.perf_counter()
        summ = simulate(Scenario(curve_length_m=length)).summary()
        t_one = time.perf_counter() - t0
        if summ.get("derailed"):
            print(f"note: the simulator reports a derailed run after {summ.get('simulated_s')} s"
                  " simulated; its time is not representative")
            res["simulator_derailed"] = True
        per_run = t_one * (1000.0 / length) if args.quick else t_one
        source = f"measured ({length:g} m curve{', scaled to 1 km' if args.quick else ''})"
    if per_run is not None:
        n_runs = paper_runs()
        proj = n_runs * per_run / 2.0
        res["per_run_s"] = round(per_run, 3)
        res["paper_projected_h_2_cores"] = round(proj / 3600.0, 3)
        res["paper_runs"] = n_runs
        print(f"paper study: {n_runs} runs x {per_run:.1f} s / 2 cores = {proj / 3600:.2f} h"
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
