"""Wear against running safety: Pareto fronts on the study's surrogates with pymoo's NSGA-II.

Problem (per factor level, on the level's Kriging models)::

    minimise    ( f(x), s(x) )            f: the study's objective (the wear number);
                                          s: a safety indicator, Y/Q (``max_Y_over_Q``) or
                                          sum-Y_2m / (10 + P0/3) (``max_sum_Y_2m_kN`` over
                                          ``sum_Y_limit_kN``, EN 14363)
    subject to  c_k(x) / L_k(x) - 1 <= 0  every constraint of the study (the same normalised
                                          constraints as the single-objective optimum,
                                          :class:`railwear.study.optimise.SurrogateProblem`),
                                          the traded one included: it bounds s, so every
                                          front point is a feasible layout
                lo <= x <= hi

NSGA-II: Deb, Pratap, Agarwal & Meyarivan (2002), "A fast and elitist multiobjective genetic
algorithm: NSGA-II", IEEE Trans. Evolutionary Computation 6(2):182-197 [Deb2002] (fast
non-dominated sorting, crowding distance, elitist (mu + lambda) survival, and constrained
domination: a feasible point dominates an infeasible one, two infeasible ones compare by their
total violation), as implemented by pymoo [pymoo] (``pymoo.algorithms.moo.nsga2.NSGA2``, SBX
crossover and polynomial mutation, its defaults). docs/references.md.

- :func:`pareto_front`: NSGA-II on a :class:`ParetoProblem`; the initial population is a seeded
  Latin hypercube with, when given, the level's single-objective optimum in it (the front's
  minimum-objective end is then at least as good as the PSO optimum: NSGA-II keeps the
  extremes of the first front); the front is the feasible, non-dominated part of the final
  population (feasibility and the objectives re-evaluated on the surrogates, differences
  below :data:`RESOLUTION` of an objective's spread ignored), thinned to points evenly spread
  along it, each refined by its epsilon-constraint problem (minimise f with s capped at its
  value; SciPy SLSQP, deterministic), sorted by ``f``.
- :func:`nondominated`: the non-dominated mask of a set of two-objective points.
- :func:`spread`: ``n`` points evenly spread along a front (arc length in objectives
  normalised by their ranges).
- :func:`distance_to_front`: the normalised distance of a point from a front (polyline).

Randomness only through the explicit seed: same seed, same front.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from railwear.study.optimise import SurrogateProblem

#: Resolution of the front, relative to each objective's spread over the initial population
#: (a Latin hypercube of the design space): differences below it are round-off of the
#: surrogates, not trade-offs (:func:`nondominated`).
RESOLUTION = 1e-7

__all__ = ["FRONTS", "RESOLUTION", "ParetoProblem", "pareto_front", "nondominated", "spread",
           "distance_to_front"]

#: The fronts: name -> (key of the second objective in the summary, its response, the
#: response holding its limit or None). The second objective is response / limit.
FRONTS: dict[str, tuple[str, str, str | None]] = {
    "wear_vs_Y_over_Q": ("max_Y_over_Q", "max_Y_over_Q", None),
    "wear_vs_sum_Y_ratio": ("sum_Y_ratio", "max_sum_Y_2m_kN", "sum_Y_limit_kN"),
}


def _value(limit: Any, x: np.ndarray) -> np.ndarray:
    return limit.predict(x) if hasattr(limit, "predict") else np.full(len(x), float(limit))


def _rmse(model: Any, x: np.ndarray) -> np.ndarray:
    """sqrt of the Kriging MSE (zero for a model without one, e.g. a number)."""
    if not hasattr(model, "mse"):
        return np.zeros(len(x))
    return np.sqrt(np.maximum(model.mse(x), 0.0))


@dataclass
class ParetoProblem:
    """The two objectives ``f`` (``base.objective``) and ``s = second / limit`` under the
    constraints of ``base``. ``limit`` is a number (1 for Y/Q) or a model (a per-layout limit,
    e.g. the Kriging model of ``sum_Y_limit_kN``); any object with ``predict(x)`` serves as a
    model, as in :class:`SurrogateProblem`."""

    base: SurrogateProblem
    second: Any
    limit: Any = 1.0

    @property
    def lo(self) -> np.ndarray:
        return self.base.lo

    @property
    def hi(self) -> np.ndarray:
        return self.base.hi

    def objectives(self, x: np.ndarray) -> np.ndarray:
        """(f, s) at the points ``x``, shape (n, 2)."""
        x = np.atleast_2d(x)
        return np.column_stack([self.base.f(x), self.second.predict(x) / _value(self.limit, x)])

    def rmse(self, x: np.ndarray) -> np.ndarray:
        """Surrogate RMSE of (f, s), shape (n, 2); that of s = c / L by first-order propagation
        with c and L independent: sqrt((rmse_c / L)^2 + (c rmse_L / L^2)^2) (exact, rmse_c / L,
        for a constant limit)."""
        x = np.atleast_2d(x)
        lim = _value(self.limit, x)
        c = self.second.predict(x)
        r_s = np.hypot(_rmse(self.second, x) / lim, c * _rmse(self.limit, x) / lim**2)
        return np.column_stack([_rmse(self.base.objective, x), r_s])

    def feasible(self, x: np.ndarray) -> np.ndarray:
        return self.base.violation(np.atleast_2d(x)) <= 0.0


def _sweep(a: np.ndarray, b: np.ndarray, tol: float) -> np.ndarray:
    """Sorted by (a, b), a point is kept when its b is more than ``tol`` below every b before
    it."""
    keep = np.zeros(len(a), bool)
    best = np.inf
    for i in np.lexsort((b, a)):
        if b[i] < best - tol:
            keep[i] = True
            best = b[i]
    return keep


def nondominated(F: np.ndarray, tol: tuple[float, float] = (0.0, 0.0)) -> np.ndarray:
    """Mask of the points of ``F`` (n, 2) that no other point dominates (<= in both, < in one);
    of identical points only the first is kept. O(n log n).

    ``tol`` (per objective): a point is kept only if it improves the second objective by more
    than ``tol[1]`` on every point with a lower first objective, and the first by more than
    ``tol[0]`` on every point with a lower second one. On surrogates this drops the flat
    branches that round-off makes "non-dominated": a Y/Q model of a response that does not
    depend on the gauge varies with it by 1e-9, and without a tolerance every gauge at the
    lowest Y/Q would be on the front, at any wear.
    """
    F = np.asarray(F, float)
    if len(F) == 0:
        return np.zeros(0, bool)
    return _sweep(F[:, 0], F[:, 1], tol[1]) & _sweep(F[:, 1], F[:, 0], tol[0])


def _scales(F: np.ndarray) -> np.ndarray:
    r = np.ptp(F, axis=0)
    return np.where(r > 0, r, 1.0)


def spread(F: np.ndarray, n: int) -> np.ndarray:
    """Indices of at most ``n`` points of the front ``F`` (sorted by its first objective),
    evenly spread by arc length in objectives normalised by their ranges; both ends kept."""
    m = len(F)
    if m <= n:
        return np.arange(m)
    d = np.diff(np.asarray(F, float) / _scales(F), axis=0)
    cum = np.concatenate([[0.0], np.cumsum(np.hypot(d[:, 0], d[:, 1]))])
    targets = np.linspace(0.0, cum[-1], n)
    idx = np.unique(np.abs(cum[None, :] - targets[:, None]).argmin(axis=1))
    return idx


def distance_to_front(p: np.ndarray, F: np.ndarray, scale: np.ndarray | None = None) -> float:
    """Distance of the point ``p`` (f, s) from the front ``F`` (sorted by f) taken as a
    polyline, in objectives divided by ``scale`` (default: the front's ranges)."""
    F = np.asarray(F, float)
    if len(F) == 0:
        return float("inf")
    sc = _scales(F) if scale is None else np.asarray(scale, float)
    q = np.asarray(p, float) / sc
    A = F / sc
    if len(A) == 1:
        return float(np.hypot(*(q - A[0])))
    a, b = A[:-1], A[1:]
    ab = b - a
    t = np.clip(np.sum((q - a) * ab, axis=1) / np.maximum(np.sum(ab * ab, axis=1), 1e-300),
                0.0, 1.0)
    near = a + t[:, None] * ab
    return float(np.min(np.hypot(*(q - near).T)))


def _initial_population(problem: ParetoProblem, pop_size: int, seed: int,
                        x_start: np.ndarray | None) -> np.ndarray:
    """``pop_size`` seeded Latin-hypercube points in the box, the first replaced by
    ``x_start`` when given."""
    from scipy.stats import qmc

    lo, hi = problem.lo, problem.hi
    X = lo + qmc.LatinHypercube(len(lo), rng=np.random.default_rng(seed)).random(pop_size) * (
        hi - lo)
    if x_start is not None:
        X[0] = np.clip(np.asarray(x_start, float), lo, hi)
    return X


def _nsga2(problem: ParetoProblem, pop_size: int, n_gen: int, seed: int,
           x_start: np.ndarray | None) -> dict[str, Any]:
    """pymoo's NSGA-II; the feasible, non-dominated points of its final population sorted by
    the first objective, the objectives' spread over the initial population and the counts."""
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.problem import Problem
    from pymoo.optimize import minimize

    n_con = len(problem.base.constraints)

    class _P(Problem):
        def __init__(self) -> None:
            super().__init__(n_var=len(problem.lo), n_obj=2, n_ieq_constr=n_con,
                             xl=problem.lo, xu=problem.hi)

        def _evaluate(self, x: np.ndarray, out: dict, *args: Any, **kwargs: Any) -> None:
            x = np.atleast_2d(x)
            out["F"] = problem.objectives(x)
            if n_con:
                out["G"] = problem.base.g(x)

    x0 = _initial_population(problem, pop_size, seed, x_start)
    scale = _scales(problem.objectives(x0))
    res = minimize(_P(), NSGA2(pop_size=pop_size, sampling=x0), ("n_gen", n_gen),
                   seed=int(seed), verbose=False)
    X = np.atleast_2d(res.pop.get("X"))
    X = X[problem.feasible(X)]
    n_feasible = len(X)
    F = problem.objectives(X) if len(X) else np.empty((0, 2))
    X, F = _front_of(X, F, scale)
    return {"X": X, "F": F, "scale": scale, "n_feasible": n_feasible,
            "n_evaluations": int(res.algorithm.evaluator.n_eval)}


def _front_of(X: np.ndarray, F: np.ndarray, scale: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The non-dominated points (at the resolution :data:`RESOLUTION` x ``scale``), sorted by
    the first objective."""
    tol = RESOLUTION * scale
    keep = nondominated(F, (float(tol[0]), float(tol[1])))
    X, F = X[keep], F[keep]
    order = np.lexsort((F[:, 1], F[:, 0]))
    return X[order], F[order]


#: Margin of the normalised constraints in the local refinement (:func:`_refine`), so that the
#: refined point is feasible despite the local solver's tolerance.
REFINE_MARGIN = 1e-9
#: Finite-difference step of the refinement in the unit box: well above the surrogates'
#: round-off (a constraint that does not depend on a variable varies with it by ~1e-9, which
#: a step of 1.5e-8, SciPy's default, turns into gradients of order 0.1 that stop SLSQP early).
REFINE_STEP = 1e-6


def _slsqp(problem: ParetoProblem, x0: np.ndarray, k: int, cap: float, scale: np.ndarray
           ) -> np.ndarray:
    """SciPy's SLSQP (deterministic) from ``x0``: minimise objective ``k`` subject to the other
    <= ``cap`` (none when infinite) and the study's constraints (with :data:`REFINE_MARGIN`),
    in the unit box with the objectives divided by their spread ``scale``."""
    from scipy.optimize import minimize

    lo, span = problem.lo, problem.hi - problem.lo
    j = 1 - k

    def x_of(u: np.ndarray) -> np.ndarray:
        return (lo + np.clip(u, 0.0, 1.0) * span)[None, :]

    def cons(u: np.ndarray) -> np.ndarray:
        x = x_of(u)
        c = [] if not np.isfinite(cap) else [(cap - problem.objectives(x)[0, j]) / scale[j]]
        if problem.base.constraints:
            c += list(-problem.base.g(x)[0] - REFINE_MARGIN)
        return np.array(c)

    constraints = ([{"type": "ineq", "fun": cons}]
                   if np.isfinite(cap) or problem.base.constraints else [])
    r = minimize(lambda u: problem.objectives(x_of(u))[0, k] / scale[k], (x0 - lo) / span,
                 method="SLSQP", bounds=[(0.0, 1.0)] * len(lo), constraints=constraints,
                 options={"maxiter": 200, "ftol": 1e-10, "eps": REFINE_STEP})
    return x_of(r.x)[0]


def _refine(problem: ParetoProblem, starts: np.ndarray, f0: np.ndarray, scale: np.ndarray
            ) -> np.ndarray | None:
    """The epsilon-constraint problem of a front point with objectives ``f0``: minimise f
    subject to s <= s0 and the study's constraints (:func:`_slsqp`) from each layout of
    ``starts``. Returns the best result that is feasible, not worse in s (at the front's
    resolution) and better in f, or None.

    The cap on s has a slack of half the resolution: at a bound of the design space where s
    depends on one variable only (sum-Y on the gauge), a cap met with equality makes the
    bound and the cap one degenerate active set, and SLSQP stops at its start."""
    tol = RESOLUTION * scale
    best, best_f = None, f0[0] - tol[0]
    for x0 in starts:
        x = _slsqp(problem, x0, 0, f0[1] + 0.5 * tol[1], scale)
        f = problem.objectives(x)[0]
        if problem.feasible(x)[0] and f[1] <= f0[1] + tol[1] and f[0] < best_f:
            best, best_f = x, f[0]
    return best


def _lowest_s(problem: ParetoProblem, x0: np.ndarray, f0: np.ndarray, scale: np.ndarray
              ) -> np.ndarray | None:
    """The front's lowest-s end pushed on: minimise s alone from it (the epsilon-constraint
    refinement cannot move that end, whose s no other point caps), then the lowest f at that
    s; None unless s falls by more than the resolution."""
    tol = RESOLUTION * scale
    x = _slsqp(problem, x0, 1, np.inf, scale)
    f = problem.objectives(x)[0]
    if not (problem.feasible(x[None, :])[0] and f[1] < f0[1] - tol[1]):
        return None
    better = _refine(problem, x[None, :], f, scale)
    return x if better is None else better


def _refined(problem: ParetoProblem, X: np.ndarray, F: np.ndarray, scale: np.ndarray
             ) -> np.ndarray:
    """Every point of the front (X, F sorted by f) refined by :func:`_refine` from its own
    layout and from those of its two neighbours (a neighbour may lie on another branch of the
    front in the design space, which a local solver from the point itself cannot reach); the
    lowest-s end also by :func:`_lowest_s`."""
    out = X.copy()
    for i in range(len(X)):
        starts = X[max(0, i - 1):i + 2]
        starts = np.vstack([X[i], starts[~np.all(starts == X[i], axis=1)]])
        x = _refine(problem, starts, F[i], scale)
        if x is not None:
            out[i] = x
    end = _lowest_s(problem, out[-1], problem.objectives(out[-1])[0], scale)
    if end is not None:
        out = np.vstack([out, end])
    return out


def pareto_front(problem: ParetoProblem, *, pop_size: int = 40, n_gen: int = 100,
                 seed: int = 1, x_start: np.ndarray | None = None, n_points: int | None = None,
                 refine: bool = True) -> dict[str, Any]:
    """The Pareto front of ``problem``: NSGA-II (pymoo), the feasible non-dominated points of
    its final population, at most ``n_points`` of them evenly spread along the front
    (:func:`spread`), each refined (``refine``) by its epsilon-constraint problem
    (:func:`_refined`; NSGA-II approaches a constraint boundary slowly once its population is
    all on the first front, and crowding then prefers spread to convergence), sorted by the
    first objective.

    Returns {"X" (m, d), "F" (m, 2), "rmse" (m, 2), "scale" (the spread of f and s over the
    initial population, a Latin hypercube of the design space), "n_nondominated" (front
    points NSGA-II found), "n_feasible" (feasible points of its final population),
    "n_evaluations", "n_refined" (points the refinement improved), "refine_gain" (its largest
    decrease of f, over the spread of f)}; m = 0 when NSGA-II found no feasible layout.
    """
    r = _nsga2(problem, pop_size, n_gen, seed, x_start)
    X, F, scale = r["X"], r["F"], r["scale"]
    n_nd = len(X)
    if n_points is not None:
        idx = spread(F, n_points)
        X, F = X[idx], F[idx]
    n_refined, gain = 0, 0.0
    if refine and len(X):
        Xr = _refined(problem, X, F, scale)
        Fr = problem.objectives(Xr)
        n_refined = int(np.sum(np.any(Xr[:len(X)] != X, axis=1))) + len(Xr) - len(X)
        gain = float(np.max((F[:, 0] - Fr[:len(X), 0]) / scale[0]))
        X, F = _front_of(Xr, Fr, scale)
        if n_points is not None and len(X) > n_points:  # the lowest-s end was pushed on
            idx = spread(F, n_points)
            X, F = X[idx], F[idx]
    return {"X": X, "F": F, "rmse": problem.rmse(X) if len(X) else np.empty((0, 2)),
            "scale": scale, "n_nondominated": n_nd, "n_feasible": r["n_feasible"],
            "n_evaluations": r["n_evaluations"], "n_refined": n_refined, "refine_gain": gain}
