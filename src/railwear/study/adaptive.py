"""Adaptive sampling (``[sampling] plan = "adaptive"``): a seeded space-filling start, then
batches of infill points chosen on the Kriging models, until a stated accuracy or a budget.

Per factor level, from the level's finished sample cases only (so the next batch depends only
on finished cases, and a resumed study re-derives the same batches and finds their cases in
the store):

1. **Start**: ``n_start`` points of a Latin hypercube optimised for centred discrepancy
   (``scipy.stats.qmc``, seeded; :func:`railwear.study.sampling.latin_hypercube`).
2. **Fit** the Kriging model of every response (SMT KRG, :mod:`railwear.study.surrogate`).
3. **Stop** when the level has ``max_points`` sample cases (``budget``), or when the
   objective's leave-one-out RMSE relative to the mean |objective| is at most ``stop_loo_rel``
   *and* the largest expected feasible improvement relative to the best feasible prediction is
   at most ``stop_ei_rel`` (``converged``): the model is accurate where it is used and the
   optimum is no longer expected to move.
4. **Infill** ``batch`` points (one per worker of the run that the file plans for; the file
   fixes it so that the batches do not depend on the machine) chosen on a seeded Sobol pool of
   ``candidates`` points (``scipy.stats.qmc.Sobol``), each at least ``min_distance`` (in the
   unit box) from the finished and already chosen points:

   - ``error``: the largest predicted RMSE of the objective and of every constrained
     response, each over its data range (a global model: the held-out layouts);
   - ``ei``: the largest expected improvement of the objective (Jones, Schonlau & Welch 1998
     [Jones1998]: EI = (f_min - mu) Phi(z) + s phi(z), z = (f_min - mu) / s, s the RMSE, not
     the variance) times the probability that every constraint holds, each response normal
     with its Kriging mean and RMSE (the expected feasible improvement of Schonlau, Welch &
     Jones 1998 [Schonlau1998]; f_min the best feasible finished case);
   - ``mixed`` (default): the batch's first half by ``ei``, the rest by ``error``. The study's
     two targets are of both kinds: the held-out layouts (Table 2) need the model right
     everywhere, the optimum needs it right near the optimum; EI alone clusters points near
     the optimum and leaves the rest of the map to the start design, maximum error alone
     spends the budget on the corners.

Points are rounded to 1e-12 (as every plan's) so that a case's key does not depend on binary
noise.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.stats import norm, qmc

from railwear.study.sampling import latin_hypercube, scale, to_unit

__all__ = ["AdaptiveSettings", "start_points", "expected_improvement",
           "probability_feasible", "infill_points", "stop_reason", "CRITERIA"]

CRITERIA = ("mixed", "ei", "error")


@dataclass(frozen=True)
class AdaptiveSettings:
    """The adaptive plan's settings (``[sampling]`` of the study file, docs/study.md)."""

    n_start: int = 10
    batch: int = 2
    max_points: int = 60
    criterion: str = "mixed"
    stop_loo_rel: float = 0.005
    stop_ei_rel: float = 0.001
    candidates: int = 4096
    min_distance: float = 0.02
    seed: int = 1


def start_points(lo: np.ndarray, hi: np.ndarray, settings: AdaptiveSettings) -> np.ndarray:
    """The seeded space-filling start (n_start, d) in physical units."""
    u = latin_hypercube(settings.n_start, len(lo), settings.seed)
    return np.round(scale(u, lo, hi), 12)


def expected_improvement(mu: np.ndarray, sigma: np.ndarray, f_min: float) -> np.ndarray:
    """EI(x) = (f_min - mu) Phi(z) + sigma phi(z), z = (f_min - mu) / sigma [Jones1998];
    ``sigma`` the predicted standard deviation (RMSE); 0 where sigma = 0 and mu >= f_min."""
    mu = np.asarray(mu, float)
    s = np.asarray(sigma, float)
    d = f_min - mu
    out = np.maximum(d, 0.0)
    pos = s > 0.0
    z = d[pos] / s[pos]
    out[pos] = d[pos] * norm.cdf(z) + s[pos] * norm.pdf(z)
    return out


def probability_feasible(x: np.ndarray, constraints: list[tuple[Any, Any]]) -> np.ndarray:
    """P(every constraint holds) at ``x``: each constraint (model, limit) holds when the
    model's response is at most the limit (a number, or the mean of the limit's own model);
    the response is normal with the Kriging mean and RMSE, the constraints independent."""
    p = np.ones(len(x))
    for model, limit in constraints:
        lim = limit.predict(x) if hasattr(limit, "predict") else np.full(len(x), float(limit))
        mu = model.predict(x)
        s = np.sqrt(np.maximum(model.mse(x), 0.0))
        with np.errstate(divide="ignore", invalid="ignore"):
            z = np.where(s > 0, (lim - mu) / np.where(s > 0, s, 1.0), np.inf * np.sign(lim - mu))
        p *= np.where(np.isnan(z), 0.5, norm.cdf(z))
    return p


def _feasible_best(objective: Any, x_done: np.ndarray, y_done: np.ndarray,
                   constraints: list[tuple[Any, Any]]) -> float:
    """The best finished objective among the cases whose constraint responses (their models'
    data at the finished points, i.e. the simulated values) hold; all if none holds."""
    ok = probability_feasible(x_done, constraints) >= 0.5 if constraints else np.ones(
        len(x_done), bool)
    return float(np.min(y_done[ok])) if ok.any() else float(np.min(y_done))


def _pool(d: int, settings: AdaptiveSettings, iteration: int) -> np.ndarray:
    """Seeded Sobol candidates in the unit box (a new scramble per iteration)."""
    sob = qmc.Sobol(d, scramble=True, rng=np.random.default_rng([settings.seed, iteration]))
    m = int(np.ceil(np.log2(max(2, settings.candidates))))
    return sob.random_base2(m)


def _pick(score: np.ndarray, pool_u: np.ndarray, taken_u: np.ndarray, k: int,
          min_distance: float) -> list[int]:
    """Indices of the ``k`` best-scoring candidates, each at least ``min_distance`` from the
    taken points and from each other (greedy)."""
    chosen: list[int] = []
    taken = [t for t in taken_u]
    for i in np.argsort(-score, kind="stable"):
        if len(chosen) == k:
            break
        if not np.isfinite(score[i]):
            continue
        p = pool_u[i]
        if taken and min(float(np.max(np.abs(p - t))) for t in taken) < min_distance:
            continue
        chosen.append(int(i))
        taken.append(p)
    return chosen


def infill_points(objective: Any, constrained: list[Any], constraints: list[tuple[Any, Any]],
                  lo: np.ndarray, hi: np.ndarray, x_done: np.ndarray, y_done: np.ndarray,
                  settings: AdaptiveSettings, iteration: int
                  ) -> tuple[np.ndarray, dict[str, Any]]:
    """The next batch (k, d) in physical units and what chose it.

    ``objective`` the objective's model, ``constrained`` the models of the constrained
    responses (for the ``error`` criterion), ``constraints`` (model, limit) pairs (for the
    probability of feasibility), ``x_done``/``y_done`` the level's finished sample cases.
    """
    d = len(lo)
    pool_u = _pool(d, settings, iteration)
    pool = scale(pool_u, lo, hi)
    taken_u = to_unit(np.atleast_2d(x_done), lo, hi)
    n = settings.batch
    n_ei = {"ei": n, "error": 0, "mixed": (n + 1) // 2}[settings.criterion]
    def efi(u: np.ndarray) -> np.ndarray:
        xx = scale(np.atleast_2d(u), lo, hi)
        mu = objective.predict(xx)
        sd = np.sqrt(np.maximum(objective.mse(xx), 0.0))
        return expected_improvement(mu, sd, f_min) * probability_feasible(xx, constraints)

    f_min = _feasible_best(objective, x_done, y_done, constraints)
    ei = efi(pool_u)
    err = np.zeros(len(pool_u))
    for m in [objective, *constrained]:
        rng = float(np.ptp(m.y)) or 1.0
        err = np.maximum(err, np.sqrt(np.maximum(m.mse(pool), 0.0)) / rng)
    picked: list[np.ndarray] = []
    for i in (_pick(ei, pool_u, taken_u, n_ei, settings.min_distance) if n_ei else []):
        # polish the pool's best point on the criterion itself (bounded L-BFGS-B from it)
        picked.append(_polish(efi, pool_u[i], np.vstack([taken_u, *picked]) if picked
                              else taken_u, settings.min_distance))
    taken2 = np.vstack([taken_u, *picked]) if picked else taken_u
    for i in _pick(err, pool_u, taken2, n - len(picked), settings.min_distance):
        picked.append(pool_u[i])
    n_by_ei = min(n_ei, len(picked))
    ei_best = [float(np.max(ei))] if ei.size else [0.0]
    ei_best += [float(efi(p)[0]) for p in picked[:n_by_ei]]
    info = {"f_min": f_min, "max_ei": max(ei_best),
            "max_error_rel": float(np.max(err)) if err.size else 0.0,
            "by": ["ei"] * n_by_ei + ["error"] * (len(picked) - n_by_ei)}
    pts = scale(np.array(picked).reshape(-1, d), lo, hi)
    return np.round(pts, 12), info


def _polish(crit: Any, u0: np.ndarray, taken_u: np.ndarray, min_distance: float) -> np.ndarray:
    """A local maximum of ``crit`` from ``u0`` in the unit box (scipy L-BFGS-B, numerical
    gradient); ``u0`` itself if the polished point comes closer than ``min_distance`` to a
    taken point or is not better."""
    from scipy.optimize import minimize

    c0 = float(crit(u0)[0])
    if c0 <= 0.0:
        return u0
    res = minimize(lambda u: -float(crit(u)[0]) / c0, u0, method="L-BFGS-B",
                   bounds=[(0.0, 1.0)] * len(u0), options={"maxiter": 50})
    u = np.clip(res.x, 0.0, 1.0)
    if -res.fun * c0 <= c0:
        return u0
    if len(taken_u) and float(np.min(np.max(np.abs(taken_u - u), axis=1))) < min_distance:
        return u0
    return u


def stop_reason(objective: Any, n_points: int, info: dict[str, Any] | None,
                settings: AdaptiveSettings) -> str | None:
    """``budget``, ``converged`` or None (go on); ``info`` from :func:`infill_points` at the
    current fit (None before the first infill)."""
    if n_points >= settings.max_points:
        return "budget"
    if info is None:
        return None
    scale_y = float(np.mean(np.abs(objective.y))) or 1.0
    loo_rel = objective.loo_rmse() / scale_y
    ei_rel = info["max_ei"] / max(abs(info["f_min"]), 1e-12)
    if loo_rel <= settings.stop_loo_rel and ei_rel <= settings.stop_ei_rel:
        return "converged"
    return None
