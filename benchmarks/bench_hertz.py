"""Per-call time of the compiled Hertz kernels (railwear.contact.hertz).

Calls ``hertz_kernel_fn`` and ``hertz_kernel_approach`` from a compiled loop over N contact
patches with curvature ratios B/A spread over [1e-3, 1e3], so the figure is the kernel's own
cost without Python call overhead, and prints the time per call. Last line: JSON.

    python benchmarks/bench_hertz.py [--quick]
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np
from numba import njit

from railwear.contact.hertz import hertz_kernel_approach, hertz_kernel_fn


@njit(cache=True)
def _loop_fn(a_curv, b_curv, fn, e_star):
    acc = 0.0
    for i in range(a_curv.size):
        a, b, d, p0 = hertz_kernel_fn(a_curv[i], b_curv[i], fn[i], e_star)
        acc += a + b + d + 1e-12 * p0
    return acc


@njit(cache=True)
def _loop_approach(a_curv, b_curv, delta, e_star):
    acc = 0.0
    for i in range(a_curv.size):
        a, b, f, p0 = hertz_kernel_approach(a_curv[i], b_curv[i], delta[i], e_star)
        acc += a + b + 1e-9 * f + 1e-12 * p0
    return acc


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer calls (CI smoke run)")
    args = ap.parse_args()
    n = 20_000 if args.quick else 1_000_000
    rng = np.random.default_rng(1)
    a_curv = rng.uniform(0.5, 5.0, n)
    b_curv = a_curv * 10.0 ** rng.uniform(-3.0, 3.0, n)
    fn = rng.uniform(1e3, 1.5e5, n)
    delta = rng.uniform(1e-6, 2e-4, n)
    e_star = 82e9 / (1 - 0.28)
    t0 = time.perf_counter()
    _loop_fn(a_curv[:10], b_curv[:10], fn[:10], e_star)
    _loop_approach(a_curv[:10], b_curv[:10], delta[:10], e_star)
    t_compile = time.perf_counter() - t0
    reps = 3
    best_fn = best_ap = float("inf")
    for _ in range(reps):
        t0 = time.perf_counter()
        _loop_fn(a_curv, b_curv, fn, e_star)
        best_fn = min(best_fn, time.perf_counter() - t0)
        t0 = time.perf_counter()
        _loop_approach(a_curv, b_curv, delta, e_star)
        best_ap = min(best_ap, time.perf_counter() - t0)
    us_fn = best_fn / n * 1e6
    us_ap = best_ap / n * 1e6
    print(f"calls per run: {n}  (B/A log-uniform in [1e-3, 1e3]); compile/load {t_compile:.2f} s")
    print(f"hertz_kernel_fn       : {us_fn:.3f} us per call (best of {reps})")
    print(f"hertz_kernel_approach : {us_ap:.3f} us per call (best of {reps})")
    print(json.dumps({"benchmark": "hertz_kernel", "calls": n, "us_per_call_fn": round(us_fn, 4),
                      "us_per_call_approach": round(us_ap, 4),
                      "compile_s": round(t_compile, 3)}))


if __name__ == "__main__":
    main()
