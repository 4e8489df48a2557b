"""Evaluators: one case (a dict of scenario values) in, one dict of responses out.

An evaluator is a small picklable object (it travels to worker processes and Dask workers) with

- ``name`` and ``responses`` (the response names it can return),
- ``inputs``: the case keys it reads (``None`` = any scenario field),
- ``__call__(case, want_history=False) -> dict``: the responses as floats; it **raises** on
  failure (the runner records the message and the sweep goes on). When ``want_history`` is true
  and the evaluator has one, the key ``"_patch_history"`` carries the leading wheelset's
  contact-patch history (used only for the wear distribution of the report, never modelled).

Evaluators provided:

- ``branin`` and ``branin-constrained``: the analytic Branin function mapped onto the layout
  variables (superelevation, gauge), with known minima; used to test the whole chain before and
  independently of the vehicle simulation.
- ``simulation``: :func:`railwear.dynamics.simulate` on
  :meth:`railwear.scenario.Scenario.from_dict`.
- ``csv``: responses imported from a CSV file of another simulator's results (e.g. SIMPACK).
"""

from __future__ import annotations

import csv
import math
import os
import time
from pathlib import Path
from typing import Any

from railwear.conventions import STEEL_SHEAR_MODULUS_PA as _STEEL_G
from railwear.errors import InputError, require_range

#: Response names of the vehicle simulation (flattened ``SimulationResult.summary()``).
SIMULATION_RESPONSES: tuple[str, ...] = (
    "wear_inner_tread_N",
    "wear_outer_tread_N",
    "wear_outer_flange_N",
    "wear_number_N",
    "max_Y_over_Q",
    "max_sum_Y_2m_kN",
    "sum_Y_limit_kN",
    "equilibrium_superelevation_m",
    "max_delta_Q_over_Q",
)
#: Rail wear numbers of the simulation (every wheelset, per vehicle passage; docs/study.md), and
#: the wheel's plus the rail's total: responses a study may model and minimise.
RAIL_RESPONSES: tuple[str, ...] = (
    "rail_wear_outer_gauge_corner_N",
    "rail_wear_outer_crown_N",
    "rail_wear_inner_crown_N",
    "rail_wear_number_N",
    "wheel_and_rail_wear_number_N",
)
#: ``summary()["wear_number_N"][zone]`` -> flattened response name.
_WEAR_ZONES = {
    "inner_tread": "wear_inner_tread_N",
    "outer_tread": "wear_outer_tread_N",
    "outer_flange": "wear_outer_flange_N",
    "total": "wear_number_N",
}
#: ``summary()["rail_wear_number_N"][zone]`` -> flattened response name.
_RAIL_ZONES = {
    "outer_gauge_corner": "rail_wear_outer_gauge_corner_N",
    "outer_crown": "rail_wear_outer_crown_N",
    "inner_crown": "rail_wear_inner_crown_N",
    "total": "rail_wear_number_N",
}

class Evaluator:
    """Base class: holds validated options; subclasses implement :meth:`__call__`."""

    name: str = ""
    responses: tuple[str, ...] = ()
    inputs: tuple[str, ...] | None = None
    option_defaults: dict[str, Any] = {}

    def __init__(self, options: dict[str, Any] | None = None, base_dir: str | Path = ".") -> None:
        options = dict(options or {})
        unknown = [k for k in options if k not in self.option_defaults]
        if unknown:
            raise InputError(
                f"evaluator.{unknown[0]}: unknown option for evaluator {self.name!r}; "
                f"valid options are {', '.join(self.option_defaults) or '(none)'}"
            )
        self.options = {**self.option_defaults, **options}
        self.base_dir = str(base_dir)
        self._check_options()

    def _check_options(self) -> None:
        """Validate ``self.options`` (override)."""

    def check_available(self) -> None:
        """Raise :class:`InputError` if the evaluator cannot run in this installation."""

    def identity(self) -> dict[str, Any]:
        """What, besides the case, decides the numbers (part of the case hash)."""
        return {"evaluator": self.name, "options": self.options}

    def case_inputs(self, case: dict[str, Any]) -> dict[str, dict[str, str]]:
        """{name: {"path", "sha256"}} of every file the evaluator reads for ``case`` (part of
        the case hash, and what ``study status`` checks for staleness): by default the
        scenario's own files (:meth:`railwear.scenario.Scenario.input_hashes`)."""
        from railwear.scenario import Scenario

        return Scenario.from_dict(case).input_hashes()

    def check_inputs(self, cases: list[dict[str, Any]]) -> None:
        """Validate, before the first case runs, every parameter file the ``cases`` read;
        raise :class:`InputError` naming the file (override; by default nothing to check)."""

    def __call__(self, case: dict[str, Any], want_history: bool = False) -> dict[str, Any]:
        raise NotImplementedError


# --------------------------------------------------------------------------- analytic problems
def branin(x1: float, x2: float) -> float:
    """Branin-Hoo function.

    f = a (x2 - b x1^2 + c x1 - r)^2 + s (1 - t) cos(x1) + s, with a = 1, b = 5.1/(4 pi^2),
    c = 5/pi, r = 6, s = 10, t = 1/(8 pi), on x1 in [-5, 10], x2 in [0, 15].
    Global minimum 0.397887 at (-pi, 12.275), (pi, 2.275), (9.42478, 2.475)
    ([Branin], docs/references.md; https://www.sfu.ca/~ssurjano/branin.html).
    """
    b = 5.1 / (4.0 * math.pi**2)
    c = 5.0 / math.pi
    t = 1.0 / (8.0 * math.pi)
    return (x2 - b * x1**2 + c * x1 - 6.0) ** 2 + 10.0 * (1.0 - t) * math.cos(x1) + 10.0


#: Branin's three global minimisers (x1, x2) and value ([Branin], docs/references.md).
BRANIN_MINIMA: tuple[tuple[float, float], ...] = (
    (-math.pi, 12.275),
    (math.pi, 2.275),
    (9.42478, 2.475),
)
BRANIN_MIN_VALUE = 0.397887
#: Constrained variant (x1 >= 0, x2 >= 5): optimum on the active bound x2 = 5 at x1 = 9.863244,
#: f = 5.844424 (computed with scipy's bounded scalar minimiser on x2 = 5 and confirmed by a
#: 2001 x 2001 grid over the feasible box; df/dx2 = +4.26 there, so the bound is active).
BRANIN_CONSTRAINED_OPTIMUM = (9.863244, 5.0, 5.844424)


class BraninEvaluator(Evaluator):
    """Branin on the layout domain.

    x1 = -5 + 15 (S - S_lo)/(S_hi - S_lo), x2 = 15 (G - G_lo)/(G_hi - G_lo).

    Response ``wear_number_N`` = branin(x1, x2) + ``factor_offset_N[level]`` (an offset per level
    of the factor ``factor`` lets the discrete-factor path be tested with a known answer).
    Options: ``superelevation_range_m``, ``gauge_range_m`` (the domain mapped onto Branin's box),
    ``factor`` and ``factor_offset_N``, ``delay_s`` (sleep per case, to test resuming a slow
    sweep) and ``fail_cases`` (cases, given by some of their values, that raise: to test failure
    recording). These are test hooks of an analytic problem, documented as such.
    """

    name = "branin"
    responses = ("wear_number_N",)
    inputs = ("superelevation_m", "gauge_m")
    option_defaults: dict[str, Any] = {
        "superelevation_range_m": [0.040, 0.120],
        "gauge_range_m": [1.440, 1.460],
        "factor": "rail_inclination",
        "factor_offset_N": {},
        "delay_s": 0.0,
        "fail_cases": [],
    }

    def _check_options(self) -> None:
        for key in ("superelevation_range_m", "gauge_range_m"):
            r = self.options[key]
            if not (isinstance(r, list | tuple) and len(r) == 2):
                raise InputError(f"evaluator.{key}: expected [min, max], got {r!r}")
            lo = float(r[0])
            hi = float(r[1])
            if not hi > lo:
                raise InputError(f"evaluator.{key}: min {lo:g} must be below max {hi:g}")
        require_range("evaluator.delay_s", self.options["delay_s"], 0.0, 60.0, "s")
        if not isinstance(self.options["factor_offset_N"], dict):
            raise InputError("evaluator.factor_offset_N: expected a table {level = offset}")
        if not isinstance(self.options["fail_cases"], list):
            raise InputError("evaluator.fail_cases: expected a list of tables")

    def to_branin(self, superelevation_m: float, gauge_m: float) -> tuple[float, float]:
        """Layout variables -> Branin's (x1, x2)."""
        s_lo, s_hi = map(float, self.options["superelevation_range_m"])
        g_lo, g_hi = map(float, self.options["gauge_range_m"])
        return (-5.0 + 15.0 * (superelevation_m - s_lo) / (s_hi - s_lo),
                15.0 * (gauge_m - g_lo) / (g_hi - g_lo))

    def from_branin(self, x1: float, x2: float) -> tuple[float, float]:
        """Branin's (x1, x2) -> (superelevation_m, gauge_m)."""
        s_lo, s_hi = map(float, self.options["superelevation_range_m"])
        g_lo, g_hi = map(float, self.options["gauge_range_m"])
        return (s_lo + (x1 + 5.0) / 15.0 * (s_hi - s_lo), g_lo + x2 / 15.0 * (g_hi - g_lo))

    def _maybe_fail(self, case: dict[str, Any]) -> None:
        for pattern in self.options["fail_cases"]:
            if all(_same(case.get(k), v) for k, v in pattern.items()):
                raise RuntimeError(f"analytic test failure requested for case {pattern}")

    def __call__(self, case: dict[str, Any], want_history: bool = False) -> dict[str, Any]:
        if self.options["delay_s"]:
            time.sleep(float(self.options["delay_s"]))
        self._maybe_fail(case)
        x1, x2 = self.to_branin(float(case["superelevation_m"]), float(case["gauge_m"]))
        level = str(case.get(self.options["factor"], ""))
        offset = float(self.options["factor_offset_N"].get(level, 0.0))
        return {"wear_number_N": branin(x1, x2) + offset}


class ConstrainedBraninEvaluator(BraninEvaluator):
    """Branin with two safety-like constraints whose limits mirror the study's.

    ``max_Y_over_Q`` = 0.8 - 0.04 x1 (so Y/Q <= 0.8 <=> x1 >= 0);
    ``sum_Y_limit_kN`` = 10 + P0/3 with P0 = ``axle_load_kN`` (study eq. 13; 194.7 kN gives the
    study's 74.9 kN); ``max_sum_Y_2m_kN`` = limit + 3 (5 - x2) (so sum-Y <= limit <=> x2 >= 5).
    Known constrained optimum :data:`BRANIN_CONSTRAINED_OPTIMUM` (x2 = 5 active).
    """

    name = "branin-constrained"
    responses = ("wear_number_N", "max_Y_over_Q", "max_sum_Y_2m_kN", "sum_Y_limit_kN")
    option_defaults = {**BraninEvaluator.option_defaults, "axle_load_kN": 194.7}

    def _check_options(self) -> None:
        super()._check_options()
        require_range("evaluator.axle_load_kN", self.options["axle_load_kN"], 1.0, 1000.0, "kN")

    def __call__(self, case: dict[str, Any], want_history: bool = False) -> dict[str, Any]:
        out = super().__call__(case, want_history)
        x1, x2 = self.to_branin(float(case["superelevation_m"]), float(case["gauge_m"]))
        limit = 10.0 + float(self.options["axle_load_kN"]) / 3.0
        out["max_Y_over_Q"] = 0.8 - 0.04 * x1
        out["sum_Y_limit_kN"] = limit
        out["max_sum_Y_2m_kN"] = limit + 3.0 * (5.0 - x2)
        return out


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, int | float) and isinstance(b, int | float):
        return math.isclose(float(a), float(b), rel_tol=1e-9, abs_tol=1e-12)
    return a == b


# --------------------------------------------------------------------------- vehicle simulation
def flatten_summary(summary: dict[str, Any]) -> dict[str, float]:
    """Flatten ``SimulationResult.summary()`` into the study's response names.

    ``{"wear_number_N": {"inner_tread", "outer_tread", "outer_flange", "total"}, "max_Y_over_Q",
    "max_sum_Y_2m_kN", "sum_Y_limit_kN", ...}`` -> ``wear_inner_tread_N``, ...,
    ``wear_number_N`` (= total); ``{"rail_wear_number_N": {"outer_gauge_corner", "outer_crown",
    "inner_crown", "total"}}`` -> ``rail_wear_outer_gauge_corner_N``, ...,
    ``rail_wear_number_N`` (= total) and ``wheel_and_rail_wear_number_N`` (the wheel's total
    plus the rail's); and the scalar entries as they are.
    """
    out: dict[str, float] = {}
    for table, zones in (("wear_number_N", _WEAR_ZONES), ("rail_wear_number_N", _RAIL_ZONES)):
        part = summary.get(table, {})
        for zone, name in zones.items():
            if zone in part:
                out[name] = float(part[zone])
    if "wear_number_N" in out and "rail_wear_number_N" in out:
        out["wheel_and_rail_wear_number_N"] = out["wear_number_N"] + out["rail_wear_number_N"]
    for key, value in summary.items():
        if key in ("wear_number_N", "rail_wear_number_N", "provenance"):
            continue
        if isinstance(value, int | float) and not isinstance(value, bool):
            out[key] = float(value)
    return out


class SimulationEvaluator(Evaluator):
    """The vehicle-track simulation: ``simulate(Scenario.from_dict(case)).summary()``, flattened
    by :func:`flatten_summary`. Raises ``RuntimeError`` when the summary says ``derailed`` (a
    diverged run's numbers must not enter the surrogate)."""

    name = "simulation"
    responses = SIMULATION_RESPONSES + RAIL_RESPONSES
    inputs = None
    option_defaults: dict[str, Any] = {}

    def check_inputs(self, cases: list[dict[str, Any]]) -> None:
        """Every distinct vehicle and track file of the cases loaded and assembled once (its
        ranges, structure and static preloads, issue 21 item 2), so that a broken file stops
        the study before its first case instead of failing every case."""
        from railwear.scenario import Scenario
        from railwear.vehicle.parameters import load_track, load_vehicle

        seen: set[tuple[str, str]] = set()
        for case in cases:
            sc = Scenario.from_dict(case)
            for kind, name in (("vehicle", sc.vehicle), ("track", sc.track)):
                if (kind, name) in seen or (kind == "track" and name == "rigid"):
                    continue
                seen.add((kind, name))
                try:
                    if kind == "vehicle":
                        load_vehicle(name).model()
                    else:
                        load_track(name)
                except InputError as exc:
                    raise InputError(f"{kind} {name!r}: {exc}") from None

    def __call__(self, case: dict[str, Any], want_history: bool = False) -> dict[str, Any]:
        from railwear.dynamics.simulate import simulate
        from railwear.scenario import Scenario

        scenario = Scenario.from_dict(case)
        result = simulate(scenario)
        summary = result.summary()
        if summary.get("derailed"):
            raise RuntimeError(
                f"the simulation derailed or diverged after {summary.get('simulated_s', 0):g} s "
                "simulated; its responses are not used")
        out: dict[str, Any] = flatten_summary(summary)
        if want_history:
            hist = patch_history(result, scenario)
            if hist is not None:
                out["_patch_history"] = hist
        return out


#: Shear modulus of wheel and rail steel [Pa] for the wear distribution when the vehicle's
#: Poisson ratio is unknown: railwear.conventions' G = E / (2 (1 + nu)), the simulation's own
#: value (railwear 0.1 used 8.0e10 here while the simulation used 8.2e10).
STEEL_SHEAR_MODULUS_PA = _STEEL_G

def patch_history(result: Any, scenario: Any) -> dict[str, Any] | None:
    """The leading wheelset's contact-patch history of a ``SimulationResult`` as plain data.

    Reads ``result.patches`` (dict of (n, slots) arrays: ``normal_N``, ``wheel_s_m``,
    ``angle_rad``, ``a_m``, ``b_m``, ``xi``, ``eta``, ``phi_per_m``, ...; left slots first, then
    right), ``result.x_m`` and ``result.measured_m``, restricted to the measured zone; adds the
    friction coefficient, the vehicle's Poisson ratio and wheel radius and the steel shear
    modulus (:data:`STEEL_SHEAR_MODULUS_PA`). None when the result has no patch history.
    """
    import numpy as np

    patches = getattr(result, "patches", None)
    x = getattr(result, "x_m", None)
    if not isinstance(patches, dict) or x is None:
        return None
    x = np.asarray(x, float)
    lo, hi = getattr(result, "measured_m", (x[0], x[-1]))
    inside = (x >= lo) & (x <= hi)
    hist: dict[str, Any] = {
        "x_m": x[inside],
        "patches": {k: np.asarray(v)[inside] for k, v in patches.items()},
        "measured_m": (float(lo), float(hi)),
        "outer_side": getattr(result, "outer_side", ""),
        "friction_coefficient": float(scenario.friction_coefficient),
        "g_pa": STEEL_SHEAR_MODULUS_PA,  # replaced below by the vehicle's nu
    }
    try:
        from railwear.vehicle.parameters import load_vehicle

        veh = load_vehicle(scenario.vehicle)
        hist["nu"] = float(veh.contact_poisson_ratio)
        from railwear.conventions import shear_modulus_pa

        hist["g_pa"] = shear_modulus_pa(hist["nu"])
        hist["wheel_radius_m"] = float(veh.wheel_radius_m)
    except Exception:  # noqa: BLE001 - the report then says which constants are missing
        pass
    return hist


# --------------------------------------------------------------------------- CSV import
_CSV_CACHE: dict[tuple[str, float], list[dict[str, str]]] = {}


class CsvEvaluator(Evaluator):
    """Responses looked up in a CSV of another simulator's results (for example SIMPACK).

    Options: ``path`` (CSV with a header row; relative to the study file), ``columns`` (optional
    {study name = CSV column} for names that differ), ``responses`` (which response columns it
    provides), ``keys`` (case keys matched against the CSV: the design variables and factors,
    filled in by the study), ``rel_tol`` of the match. Values must already be in the study's SI
    units. A case absent from the CSV raises (it is recorded as failed).
    """

    name = "csv"
    inputs = None
    option_defaults: dict[str, Any] = {
        "path": "",
        "columns": {},
        "responses": list(SIMULATION_RESPONSES),
        "keys": [],
        "rel_tol": 1e-6,
    }

    def _check_options(self) -> None:
        if not self.options["path"]:
            raise InputError("evaluator.path: the csv evaluator needs the path of the CSV file")
        p = Path(self.options["path"])
        if not p.is_absolute():
            p = Path(self.base_dir) / p
        self.options["path"] = str(p.resolve())
        if not p.is_file():
            raise InputError(f"evaluator.path: CSV file {str(p)!r} not found")
        self.responses = tuple(self.options["responses"])
        header = self._rows()[0].keys() if self._rows() else []
        for name in self.responses:
            col = self.options["columns"].get(name, name)
            if col not in header:
                raise InputError(
                    f"evaluator.responses: column {col!r} for response {name!r} is not in "
                    f"{str(p)!r} (columns: {', '.join(header)})"
                )

    def identity(self) -> dict[str, Any]:
        from railwear.provenance import file_sha256

        # the CSV's content, not its date: an edited file is a new set of cases
        return {**super().identity(), "sha256": file_sha256(self.options["path"])}

    def _rows(self) -> list[dict[str, str]]:
        p = self.options["path"]
        key = (p, os.path.getmtime(p))
        if key not in _CSV_CACHE:
            with open(p, newline="") as fh:
                _CSV_CACHE[key] = list(csv.DictReader(fh))
        return _CSV_CACHE[key]

    def __call__(self, case: dict[str, Any], want_history: bool = False) -> dict[str, Any]:
        cols = self.options["columns"]
        tol = float(self.options["rel_tol"])
        for row in self._rows():
            ok = True
            for k in self.options["keys"]:
                v = case[k]
                cell = row.get(cols.get(k, k))
                if cell is None:
                    ok = False
                    break
                if isinstance(v, int | float):
                    try:
                        ok = math.isclose(float(cell), float(v), rel_tol=tol, abs_tol=1e-12)
                    except ValueError:
                        ok = False
                else:
                    ok = cell.strip() == str(v)
                if not ok:
                    break
            if ok:
                return {name: float(row[cols.get(name, name)]) for name in self.responses}
        where = ", ".join(f"{k}={case[k]!r}" for k in self.options["keys"])
        raise LookupError(f"case {where} not found in {self.options['path']}")


EVALUATORS: dict[str, type[Evaluator]] = {
    "branin": BraninEvaluator,
    "branin-constrained": ConstrainedBraninEvaluator,
    "simulation": SimulationEvaluator,
    "csv": CsvEvaluator,
}


def make_evaluator(name: str, options: dict[str, Any] | None = None,
                   base_dir: str | Path = ".") -> Evaluator:
    """The evaluator called ``name`` with its options validated."""
    if name not in EVALUATORS:
        raise InputError(
            f"study.evaluator: {name!r} is not one of {', '.join(map(repr, EVALUATORS))}"
        )
    return EVALUATORS[name](options, base_dir)
