"""The study's records, typed: a planned case, a finished case, a factor level's fit and
optimum, and the summary.

They are what moves between the stages of :mod:`railwear.study.pipeline` (plan -> sweep ->
fit -> validate -> compare -> optimise -> Pareto fronts -> maps -> summary) in place of nested
dictionaries.
Each record that is written to a file converts to the file's JSON form (``to_dict``) and back
(``from_dict``) with the keys unchanged, so study folders written by earlier versions still
read:

- :class:`PlannedCase` is one entry of ``plan.json``;
- :class:`FinishedCase` is one row of ``cases.sqlite`` (:mod:`railwear.study.store`);
- :class:`LevelFit` holds the Kriging models of one factor level and their training points
  (in memory only; its statistics go into ``summary.json["surrogate"]``);
- :class:`LevelOptimum` is one entry of ``summary.json["optimum"]["by_level"]``;
- :class:`StudySummary` is ``summary.json``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["PlannedCase", "FinishedCase", "TrainingPoint", "LevelFit", "LevelOptimum",
           "StudySummary", "rounded"]

#: Roles of a planned case: the sampling plan, the held-out validation layouts (the study's
#: Table 2), the named comparison layouts (Table 3) and the re-simulated optima.
ROLES = ("sample", "validation", "comparison", "optimum")


def rounded(x: float | None, nd: int = 12) -> float | None:
    """``x`` rounded to ``nd`` significant digits for the summary (stable text, no spurious
    last-digit noise); None stays None."""
    return None if x is None else float(f"{x:.{nd}g}")


@dataclass(frozen=True)
class PlannedCase:
    """One planned case: ``key`` (hash of the full scenario, the evaluator and railwear's
    version: :func:`railwear.study.store.case_key`), ``role`` (one of :data:`ROLES`), the
    factor ``level`` label and its ``factor`` values, the design-variable ``values``, a
    ``name`` (comparison and optimum cases), the full scenario ``case`` and the content hashes
    of the files it reads (``inputs``: field -> {path, sha256})."""

    key: str
    role: str
    level: str
    factor: dict[str, Any]
    values: dict[str, float]
    name: str
    case: dict[str, Any]
    inputs: dict[str, dict[str, str]] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """The ``plan.json`` entry (keys in the file's order)."""
        return {"key": self.key, "role": self.role, "level": self.level,
                "factor": dict(self.factor), "values": dict(self.values), "name": self.name,
                "case": dict(self.case), "inputs": dict(self.inputs)}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> PlannedCase:
        """A ``plan.json`` entry; entries of older plans without ``factor``, ``name`` or
        ``inputs`` read with those empty."""
        return cls(key=str(d["key"]), role=str(d.get("role", "")), level=str(d.get("level", "")),
                   factor=dict(d.get("factor") or {}), values=dict(d.get("values") or {}),
                   name=str(d.get("name", "")), case=dict(d.get("case") or {}),
                   inputs=dict(d.get("inputs") or {}))

    @property
    def wants_history(self) -> bool:
        """Whether the case's contact-patch history is kept (comparison and optimum cases:
        the report's wear distribution)."""
        return self.role in ("comparison", "optimum")


@dataclass(frozen=True)
class FinishedCase:
    """One stored case: ``status`` "done" or "failed", its scenario, ``responses`` (None when
    failed), ``error`` (None when done), ``wall_s`` [s], the run that computed it, the time it
    finished (UTC), the railwear version and the history file (relative to the study folder,
    or None)."""

    key: str
    status: str
    case: dict[str, Any]
    responses: dict[str, Any] | None
    error: str | None
    wall_s: float | None
    run_id: str | None = None
    finished_utc: str | None = None
    railwear_version: str | None = None
    history_file: str | None = None

    @property
    def done(self) -> bool:
        return self.status == "done"

    def response(self, name: str) -> Any:
        """The response ``name``, or None when the case failed or lacks it."""
        return (self.responses or {}).get(name)

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> FinishedCase:
        names = [f.name for f in dataclasses.fields(cls)]
        return cls(**{k: d.get(k) for k in names})


@dataclass(frozen=True)
class TrainingPoint:
    """A finished sample case as the surrogate sees it: design-variable values and responses."""

    values: dict[str, float]
    responses: dict[str, Any]


@dataclass
class LevelFit:
    """The Kriging models of one factor level: ``index`` (its position among the levels, the
    ``maps_<index>.npz`` file), ``label`` and ``level`` (factor values), the training points
    and one :class:`railwear.study.surrogate.KrigingModel` per response with its fit time."""

    index: int
    label: str
    level: dict[str, Any]
    train: list[TrainingPoint]
    models: dict[str, Any]
    fit_s: dict[str, float]

    def predict(self, response: str, values: dict[str, float],
                names: list[str]) -> tuple[float, float]:
        """Surrogate mean and RMSE of ``response`` at the design point ``values``."""
        x = np.array([[values[k] for k in names]])
        m = self.models[response]
        return float(m.predict(x)[0]), float(np.sqrt(m.mse(x)[0]))

    def statistics(self, response: str) -> dict[str, Any]:
        """``summary.json["surrogate"][response]["by_level"][label]``: points, leave-one-out
        RMSE (absolute and over the data's range), theta, noise and constant (a constant
        response), with the validation error still to come."""
        m = self.models[response]
        rng = float(np.ptp(m.y))
        loo = m.loo_rmse()
        return {"n_points": int(len(m.y)), "loo_rmse": rounded(loo),
                "loo_nrmse": rounded(loo / rng) if rng > 0 else 0.0,
                "theta": None if m.theta is None else [rounded(t) for t in m.theta],
                "noise": rounded(m.noise), "constant": rounded(m.constant),
                "validation_max_rel_error": None}


@dataclass
class LevelOptimum:
    """The constrained optimum of one factor level on its surrogates (PSO, with the
    brute-force grid check), and after the re-simulation its simulated responses.

    ``values`` the design variables, ``objective`` / ``f`` the objective's name and surrogate
    value, ``surrogate`` and ``surrogate_rmse`` every response's mean and RMSE there,
    ``bruteforce`` the grid optimum ({variables..., objective, feasible}), ``simulated`` the
    re-simulated responses (None before), ``extra`` the re-simulation's key, history file,
    error and surrogate-vs-simulated errors."""

    label: str
    level: dict[str, Any]
    values: dict[str, float]
    objective: str
    f: float
    feasible: bool
    surrogate: dict[str, float | None]
    surrogate_rmse: dict[str, float | None]
    bruteforce: dict[str, Any]
    simulated: dict[str, float | None] | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """The ``summary.json["optimum"]["by_level"][label]`` entry (keys in the file's order)."""
        d: dict[str, Any] = {"level": self.label, **dict(self.level),
                             **{k: rounded(v) for k, v in self.values.items()},
                             self.objective: rounded(self.f), "feasible": bool(self.feasible),
                             "surrogate": dict(self.surrogate),
                             "surrogate_rmse": dict(self.surrogate_rmse),
                             "bruteforce": dict(self.bruteforce), "simulated": self.simulated}
        d.update(self.extra)
        return d

    def sort_key(self) -> tuple[bool, float]:
        """Feasible first, then the lowest objective: the study's optimum among the levels."""
        return (not self.feasible, self.f)


#: summary.json's keys in the file's order; the first seven are the interface every consumer
#: relies on (docs/study.md), the rest follow in the order of the analysis.
SUMMARY_KEYS = ("n_cases", "n_failed", "n_done", "n_pending", "surrogate", "optimal_line",
                "optimum", "study", "quick", "objective", "variables", "factors", "responses",
                "sampling", "constraints", "optimal_region", "pareto", "traffic", "validation",
                "comparison", "failed_cases", "checks", "maps", "optimisation", "provenance",
                "timings_s", "runner")


@dataclass
class StudySummary:
    """``summary.json``. The fields are its keys (:data:`SUMMARY_KEYS`, same names and order);
    the nested tables stay plain JSON data (their keys are documented in docs/study.md).
    Keys this version does not know (a newer file) are kept in ``extra`` and written back.
    ``pareto`` ({level: {front name: [points]}}, :mod:`railwear.study.pareto`) is empty in a
    summary written before railwear had the fronts, or with ``[pareto] enabled = false``."""

    study: str
    quick: bool
    objective: str
    variables: list[dict[str, Any]]
    factors: dict[str, list[Any]]
    responses: list[str]
    sampling: dict[str, Any]
    constraints: list[dict[str, Any]]
    surrogate: dict[str, Any]
    optimal_line: list[dict[str, Any]]
    optimum: dict[str, Any]
    optimal_region: dict[str, Any]
    validation: list[dict[str, Any]]
    comparison: list[dict[str, Any]]
    failed_cases: list[dict[str, Any]]
    checks: dict[str, Any]
    maps: list[dict[str, Any]]
    optimisation: dict[str, Any]
    provenance: dict[str, Any]
    n_cases: int = 0
    n_failed: int = 0
    n_done: int = 0
    n_pending: int = 0
    timings_s: dict[str, Any] = field(default_factory=dict)
    runner: Any = None
    pareto: dict[str, Any] = field(default_factory=dict)
    #: mixed traffic: per member its share, wear at the optimum and limits (empty otherwise)
    traffic: list[dict[str, Any]] = field(default_factory=list)
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def variable_names(self) -> list[str]:
        return [v["name"] for v in self.variables]

    def optimum_by_level(self) -> dict[str, dict[str, Any]]:
        return self.optimum.get("by_level", {})

    def to_dict(self) -> dict[str, Any]:
        """The ``summary.json`` document, keys in :data:`SUMMARY_KEYS` order."""
        d = {k: getattr(self, k) for k in SUMMARY_KEYS}
        d.update(self.extra)
        return d

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> StudySummary:
        """A ``summary.json`` document (of this or an earlier version: absent tables read as
        empty)."""
        empty: dict[str, Any] = {"study": "study", "quick": False, "objective": "wear_number_N",
                                 "variables": [], "factors": {}, "responses": [],
                                 "sampling": {}, "constraints": [], "surrogate": {},
                                 "optimal_line": [], "optimum": {}, "optimal_region": {},
                                 "validation": [], "comparison": [], "failed_cases": [],
                                 "checks": {}, "maps": [], "optimisation": {},
                                 "provenance": {}}
        known = {f.name for f in dataclasses.fields(cls)} - {"extra"}
        args = {k: d.get(k, v) for k, v in empty.items()}
        args.update({k: d[k] for k in known if k in d})
        return cls(**args, extra={k: v for k, v in d.items() if k not in known})
