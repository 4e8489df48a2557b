"""Constrained optimisation on the surrogate: pymoo PSO, brute-force check, optimal region.

Problem (study section "Optimization problem statement", eqs. 11-13)::

    minimise    f(x)                      (the objective response, e.g. total wear number)
    subject to  c_k(x) / L_k(x) - 1 <= 0  for each constraint (e.g. Y/Q <= 0.8,
                                          sum-Y_2m <= 10 + P0/3 kN taken from each case's
                                          ``sum_Y_limit_kN`` response)
                lo <= x <= hi

The constraints are normalised by their limits so that violations are commensurate
(surrogate-facts.md 2.3); pymoo's PSO handles them by its feasibility-first rule (a feasible
particle beats an infeasible one; two infeasible ones compare by total violation).

- :func:`optimal_line`: for each value of the line variable (the gauge) on a fine line, PSO over
  the other variable (superelevation): the study's Fig. 13.
- :func:`optimum`: PSO over the whole design space.
- :func:`brute_force_line`, :func:`brute_force_optimum`: the same problems on a dense grid of
  the same surrogate, to check PSO (agreement within 0.5 % in the objective).
- :func:`optimal_region`: the layouts within a margin of the optimum that meet every constraint
  with a margin.

Everything is seeded: same seed, same result.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from railwear.study.surrogate import KrigingModel

#: Relative agreement required between PSO and the brute-force grid (issue 5).
AGREEMENT_REL = 0.005


@dataclass
class SurrogateProblem:
    """Objective and normalised constraints evaluated on Kriging models.

    ``constraints``: list of (label, response model, limit) where limit is a number or the
    Kriging model of the limit response.
    """

    objective: KrigingModel
    constraints: list[tuple[str, KrigingModel, float | KrigingModel]]
    lo: np.ndarray
    hi: np.ndarray

    def f(self, x: np.ndarray) -> np.ndarray:
        return self.objective.predict(x)

    def g(self, x: np.ndarray) -> np.ndarray:
        """Normalised constraint values c/L - 1, shape (n, n_constraints); <= 0 is feasible."""
        x = np.atleast_2d(x)
        if not self.constraints:
            return np.zeros((x.shape[0], 0))
        cols = []
        for _, model, limit in self.constraints:
            lim = limit.predict(x) if isinstance(limit, KrigingModel) else np.full(len(x), limit)
            cols.append(model.predict(x) / lim - 1.0)
        return np.column_stack(cols)

    def violation(self, x: np.ndarray, margin: float = 0.0) -> np.ndarray:
        """Total violation sum max(0, g + margin)."""
        g = self.g(x)
        return np.sum(np.maximum(g + margin, 0.0), axis=1) if g.shape[1] else np.zeros(len(g))


def _pso(problem: SurrogateProblem, free: Sequence[int], fixed: dict[int, float], *,
         pop_size: int, n_gen: int, seed: int) -> tuple[np.ndarray, float, bool]:
    """pymoo PSO over the ``free`` coordinates; returns (x full, f, feasible)."""
    from pymoo.algorithms.soo.nonconvex.pso import PSO
    from pymoo.core.problem import Problem
    from pymoo.optimize import minimize

    d = len(problem.lo)
    free = list(free)
    n_con = len(problem.constraints)

    def full(xf: np.ndarray) -> np.ndarray:
        x = np.empty((xf.shape[0], d))
        x[:, free] = xf
        for i, v in fixed.items():
            x[:, i] = v
        return x

    class _P(Problem):
        def __init__(self) -> None:
            super().__init__(n_var=len(free), n_obj=1, n_ieq_constr=n_con,
                             xl=problem.lo[free], xu=problem.hi[free])

        def _evaluate(self, xf: np.ndarray, out: dict, *args: Any, **kwargs: Any) -> None:
            x = full(np.atleast_2d(xf))
            out["F"] = problem.f(x)[:, None]
            if n_con:
                out["G"] = problem.g(x)

    res = minimize(_P(), PSO(pop_size=pop_size), ("n_gen", n_gen), seed=int(seed),
                   verbose=False)
    if res.X is not None:
        xb = full(np.atleast_2d(res.X))
        return xb[0], float(problem.f(xb)[0]), True
    # no feasible particle: the least-violating one of the final population
    X = full(np.atleast_2d(res.pop.get("X")))
    v = problem.violation(X)
    i = int(np.argmin(v))
    return X[i], float(problem.f(X[i:i + 1])[0]), False


def _best_on(problem: SurrogateProblem, X: np.ndarray) -> tuple[np.ndarray, float, bool]:
    f = problem.f(X)
    v = problem.violation(X)
    ok = v <= 0.0
    if np.any(ok):
        i = int(np.flatnonzero(ok)[np.argmin(f[ok])])
        return X[i], float(f[i]), True
    i = int(np.argmin(v))
    return X[i], float(f[i]), False


def optimal_line(problem: SurrogateProblem, line_index: int, var_index: int,
                 line_values: np.ndarray, *, pop_size: int = 20, n_gen: int = 40,
                 seed: int = 1) -> list[dict[str, Any]]:
    """For each value of coordinate ``line_index``, PSO over coordinate ``var_index``.

    Returns [{"line": value, "x": optimum, "f": objective, "feasible": bool}].
    """
    out = []
    for v in line_values:
        x, f, feas = _pso(problem, [var_index], {line_index: float(v)}, pop_size=pop_size,
                          n_gen=n_gen, seed=seed)
        out.append({"line": float(v), "x": float(x[var_index]), "f": f, "feasible": feas})
    return out


def brute_force_line(problem: SurrogateProblem, line_index: int, var_index: int,
                     line_values: np.ndarray, n_points: int) -> list[dict[str, Any]]:
    """The line problem on ``n_points`` equally spaced values of the free coordinate."""
    grid = np.linspace(problem.lo[var_index], problem.hi[var_index], n_points)
    out = []
    for v in line_values:
        X = np.empty((n_points, 2))
        X[:, var_index] = grid
        X[:, line_index] = v
        x, f, feas = _best_on(problem, X)
        out.append({"line": float(v), "x": float(x[var_index]), "f": f, "feasible": feas})
    return out


def optimum(problem: SurrogateProblem, *, pop_size: int = 40, n_gen: int = 80, seed: int = 1
            ) -> dict[str, Any]:
    """PSO over the whole design space: {"x": [...], "f", "feasible"}."""
    x, f, feas = _pso(problem, range(len(problem.lo)), {}, pop_size=pop_size, n_gen=n_gen,
                      seed=seed)
    return {"x": x.tolist(), "f": f, "feasible": feas}


def brute_force_optimum(problem: SurrogateProblem, n_per_axis: int) -> dict[str, Any]:
    """The optimum on a dense grid of ``n_per_axis`` points per axis (d <= 3)."""
    d = len(problem.lo)
    if d > 3:
        return {"x": None, "f": None, "feasible": None, "note": "not computed for d > 3"}
    axes = [np.linspace(a, b, n_per_axis) for a, b in zip(problem.lo, problem.hi, strict=True)]
    mesh = np.meshgrid(*axes, indexing="ij")
    X = np.column_stack([m.ravel() for m in mesh])
    x, f, feas = _best_on(problem, X)
    return {"x": x.tolist(), "f": f, "feasible": feas}


def rel_diff(a: float, b: float) -> float:
    """(a - b) / |b| (with a floor of 1e-12 on |b|)."""
    return (a - b) / max(abs(b), 1e-12)


def optimal_region(problem: SurrogateProblem, f_opt: float, *, margin: float,
                   constraint_margin: float, n: int) -> dict[str, Any]:
    """Layouts with f <= f_opt + margin |f_opt| and every c/L <= 1 - constraint_margin.

    Evaluated on an n x n grid (2-D design spaces); returns the mask indexed [i_axis1, i_axis0],
    the axes, the fraction of the design space and the bounding box.
    """
    axes = [np.linspace(a, b, n) for a, b in zip(problem.lo, problem.hi, strict=True)]
    a0, a1 = np.meshgrid(axes[0], axes[1])
    X = np.column_stack([a0.ravel(), a1.ravel()])
    f = problem.f(X)
    ok = f <= f_opt + margin * abs(f_opt)
    g = problem.g(X)
    if g.shape[1]:
        ok &= np.all(g <= -constraint_margin, axis=1)
    mask = ok.reshape(a0.shape)
    box = None
    if np.any(mask):
        box = [[float(np.min(X[ok, j])), float(np.max(X[ok, j]))] for j in range(2)]
    return {"mask": mask, "axes": axes, "fraction": float(np.mean(mask)), "box": box,
            "margin": margin, "constraint_margin": constraint_margin}
