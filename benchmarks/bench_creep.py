"""Speed of the compiled creep-force kernels and of the wear distribution.

Per-patch call times are measured inside a compiled loop (no Python dispatch), on a set of
patches with varying creepage (from full adhesion to full sliding), so that they are the cost a
numba vehicle right-hand side pays per contact patch. The vectorised entries
(``railwear.contact.wear.creep_forces_many``) are timed from Python over 10 000 patches.
Also prints the grid convergence of FASTSIM/FaStrip (20x20 vs 40x40 and vs 200x200), and FaStrip
against FASTSIM at the simulation's 10 x 10 grid on the spread of :func:`sim_spread` (all, with
spin, without spin; best of 5 x 1e5 calls; key ``fastrip_vs_fastsim_10x10``).

Usage: python benchmarks/bench_creep.py [--quick]; last line JSON.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np
from numba import njit

from railwear.contact.fastrip import fastrip_forces
from railwear.contact.fastsim import fastsim_forces
from railwear.contact.kalker import linear_forces
from railwear.contact.polach import polach_forces
from railwear.contact.wear import creep_forces_many, wear_distribution

G, NU, MU = 8.0e10, 0.28, 0.3


def patch_set(n: int, seed: int = 7):
    rng = np.random.default_rng(seed)
    a = rng.uniform(2e-3, 8e-3, n)
    b = rng.uniform(2e-3, 8e-3, n)
    fn = rng.uniform(2e4, 9e4, n)
    xi = rng.uniform(-8e-3, 8e-3, n)
    eta = rng.uniform(-8e-3, 8e-3, n)
    phi = rng.uniform(-2.0, 2.0, n)
    return a, b, fn, xi, eta, phi


@njit
def _loop_linear(a, b, fn, xi, eta, phi, reps):
    acc = 0.0
    for _ in range(reps):
        for k in range(a.shape[0]):
            fx, fy, mz = linear_forces(a[k], b[k], G, NU, xi[k], eta[k], phi[k])
            acc += fx + fy + mz
    return acc


@njit
def _loop_polach(a, b, fn, xi, eta, phi, reps):
    acc = 0.0
    for _ in range(reps):
        for k in range(a.shape[0]):
            fx, fy, mz = polach_forces(a[k], b[k], fn[k], G, NU, MU, xi[k], eta[k], phi[k])
            acc += fx + fy + mz
    return acc


@njit
def _loop_fastsim(a, b, fn, xi, eta, phi, reps, nx, ny, elliptic):
    acc = 0.0
    for _ in range(reps):
        for k in range(a.shape[0]):
            fx, fy, mz = fastsim_forces(a[k], b[k], fn[k], G, NU, MU, xi[k], eta[k], phi[k],
                                        nx, ny, elliptic)
            acc += fx + fy + mz
    return acc


@njit
def _loop_fastrip(a, b, fn, xi, eta, phi, reps, nx, ny):
    acc = 0.0
    for _ in range(reps):
        for k in range(a.shape[0]):
            fx, fy, mz = fastrip_forces(a[k], b[k], fn[k], G, NU, MU, xi[k], eta[k], phi[k],
                                        nx, ny)
            acc += fx + fy + mz
    return acc


def sim_spread(n: int, seed: int = 19):
    """Patches over the simulation's range: semi-axes 1.5-9 mm, Fn 20-100 kN, creepage magnitudes
    log-uniform in 1e-5..3e-2 in each direction with random signs (spin as phi sqrt(ab)), every
    other patch without spin, some with xi or eta zero (full adhesion to full sliding)."""
    rng = np.random.default_rng(seed)
    a = rng.uniform(1.5e-3, 9e-3, n)
    b = rng.uniform(1.5e-3, 9e-3, n)
    fn = rng.uniform(2e4, 1e5, n)
    xi, eta, sp = rng.choice([-1.0, 1.0], (3, n)) * 10 ** rng.uniform(-5, np.log10(3e-2), (3, n))
    phi = sp / np.sqrt(a * b)
    phi[::2] = 0.0
    xi[1::7] = 0.0
    eta[3::11] = 0.0
    return a, b, fn, xi, eta, phi


def fastrip_vs_fastsim_10x10(reps: int) -> dict:
    """Per-call FaStrip and FASTSIM (parabolic bound) at 10 x 10 on the spread (1000 patches x
    reps calls, best of 5), for all patches and the spin / no-spin halves, and their ratio."""
    p = sim_spread(1000)
    _loop_fastrip(*p, 1, 10, 10)
    _loop_fastsim(*p, 1, 10, 10, False)
    out = {}
    for name, sl in (("all", slice(None)), ("spin", slice(1, None, 2)),
                     ("no_spin", slice(0, None, 2))):
        q = tuple(np.ascontiguousarray(v[sl]) for v in p)
        n_calls = q[0].size * reps
        t_fr = per_call_us(_loop_fastrip, (*q, reps, 10, 10), n_calls)
        t_fs = per_call_us(_loop_fastsim, (*q, reps, 10, 10, False), n_calls)
        out[name] = {"fastrip_us": t_fr, "fastsim_us": t_fs, "ratio": t_fr / t_fs}
    return out


def per_call_us(fn, args, n_calls, repeats=5):
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn(*args)
        best = min(best, time.perf_counter() - t0)
    return best / n_calls * 1e6


def grid_convergence():
    """Relative change of |F| from 20x20 to 40x40 and error of 20x20 vs 200x200."""
    cases = {
        "adhesion xi=1e-4": (1e-4, 0.0, 0.0),
        "partial xi=1e-3 eta=5e-4 phi=0.3": (1e-3, 5e-4, 0.3),
        "partial spin phi=2": (0.0, 0.0, 2.0),
        "near sliding xi=4e-3 eta=-3e-3": (4e-3, -3e-3, 0.0),
    }
    a, b, fn = 6e-3, 4e-3, 8e4
    rows = []
    for name, (xi, eta, phi) in cases.items():
        for meth in ("fastsim", "fastsim-elliptic", "fastrip"):
            out = {}
            for n in (20, 40, 200):
                fx, fy, mz = creep_forces_many(meth, a, b, fn, G, NU, MU, xi, eta, phi, nx=n, ny=n)
                out[n] = (float(fx[0]), float(fy[0]), float(mz[0]))
            f = {n: np.hypot(out[n][0], out[n][1]) for n in out}
            rows.append({
                "case": name, "method": meth, "F20_N": f[20], "F40_N": f[40], "F200_N": f[200],
                "change_20_40_pct": 100 * (f[40] - f[20]) / f[40],
                "err_20_vs_200_pct": 100 * (f[20] - f[200]) / f[200],
            })
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repetitions")
    args = ap.parse_args(argv)
    n = 1000
    reps = 2 if args.quick else 20
    a, b, fn, xi, eta, phi = patch_set(n)
    common = (a, b, fn, xi, eta, phi)
    # compile
    _loop_linear(*common, 1)
    _loop_polach(*common, 1)
    _loop_fastsim(*common, 1, 20, 20, False)
    _loop_fastsim(*common, 1, 20, 20, True)
    _loop_fastrip(*common, 1, 20, 20)
    res = {
        "linear_us": per_call_us(_loop_linear, (*common, reps * 10), n * reps * 10),
        "polach_us": per_call_us(_loop_polach, (*common, reps * 10), n * reps * 10),
        "fastsim_20x20_us": per_call_us(_loop_fastsim, (*common, reps, 20, 20, False), n * reps),
        "fastsim_elliptic_20x20_us": per_call_us(_loop_fastsim, (*common, reps, 20, 20, True),
                                                 n * reps),
        "fastrip_20x20_us": per_call_us(_loop_fastrip, (*common, reps, 20, 20), n * reps),
        "fastrip_10x10_us": per_call_us(_loop_fastrip, (*common, reps, 10, 10), n * reps),
    }
    for k, v in res.items():
        print(f"{k:28s} {v:8.3f} us per patch (compiled loop)")
    nv = 10_000
    a, b, fn, xi, eta, phi = patch_set(nv, seed=11)
    for meth in ("linear", "polach", "fastsim", "fastsim-elliptic", "fastrip"):
        creep_forces_many(meth, a[:10], b[:10], fn[:10], G, NU, MU, xi[:10], eta[:10], phi[:10])
        best = np.inf
        for _ in range(2 if args.quick else 5):
            t0 = time.perf_counter()
            creep_forces_many(meth, a, b, fn, G, NU, MU, xi, eta, phi)
            best = min(best, time.perf_counter() - t0)
        res[f"many10k_{meth}_ms"] = best * 1e3
        print(f"vectorised 10 000 patches {meth:18s} {best * 1e3:8.2f} ms (incl. validation)")
    m = 1000 if args.quick else 10_000
    edges = np.linspace(-0.07, 0.06, 261)
    rng = np.random.default_rng(3)
    sargs = (rng.uniform(-0.03, 0.03, m), rng.uniform(0.0, 1.2, m), a[:m], b[:m], fn[:m],
             xi[:m], eta[:m], phi[:m], MU, 0.1)
    wear_distribution(edges, *(v[:5] if np.ndim(v) else v for v in sargs), g_pa=G, nu=NU,
                      wheel_radius_m=0.46)
    t0 = time.perf_counter()
    wear_distribution(edges, *sargs, g_pa=G, nu=NU, wheel_radius_m=0.46)
    res["wear_distribution_fastrip_us_per_patch"] = (time.perf_counter() - t0) / m * 1e6
    print(f"wear distribution (FaStrip 20x20 + USFD + binning): "
          f"{res['wear_distribution_fastrip_us_per_patch']:.2f} us per patch ({m} patches)")
    cmp10 = fastrip_vs_fastsim_10x10(10 if args.quick else 100)
    print("FaStrip vs FASTSIM at 10 x 10 (spread of sim_spread, per call, compiled loop):")
    for name, r in cmp10.items():
        print(f"  {name:8s} FaStrip {r['fastrip_us']:6.3f} us  FASTSIM {r['fastsim_us']:6.3f} us  "
              f"ratio {r['ratio']:5.2f}")
    res["fastrip_vs_fastsim_10x10"] = cmp10
    rows = grid_convergence()
    print("grid convergence |F| (a=6 mm, b=4 mm, Fn=80 kN, mu=0.3, G=80 GPa, nu=0.28):")
    for r in rows:
        print(f"  {r['method']:17s} {r['case']:34s} F20={r['F20_N']:10.2f} N  "
              f"20->40: {r['change_20_40_pct']:+7.3f} %  "
              f"20 vs 200: {r['err_20_vs_200_pct']:+7.3f} %")
    res["grid_convergence"] = rows
    print(json.dumps(res))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
