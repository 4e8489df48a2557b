"""The study file (TOML): scenario, design variables, discrete factors, responses, sampling plan,
constraints, surrogate and optimiser settings, validation and comparison cases.

Layout (every table optional except ``[study]`` and ``[variables]``)::

    [study]        name, evaluator ("simulation" | "branin" | "branin-constrained" | "csv"), seed
    [evaluator]    options of the evaluator (see railwear.study.evaluators)
    [scenario]     the fixed scenario values (railwear.scenario.Scenario fields)
    [variables.NAME]  min, max, levels (levels: for the grid plan)   NAME: a numeric Scenario field
    [factors]      NAME = [level, ...]   discrete factors (e.g. rail_inclination = ["1:40", "1:20"])
    [responses]    names = [...], objective = "wear_number_N"
    [sampling]     plan = "grid" | "uniform" | "lhs" | "list" | "adaptive", n, seed,
                   points = [{...}, ...]; adaptive: n_start, batch, max_points, criterion,
                   stop_loo_rel, stop_ei_rel, candidates, min_distance
    [[constraints]] response, and max = number or max_from = "RESPONSE" (a limit per case)
    [surrogate]    hyper_opt, n_start, map_points, eval_noise
    [optimisation] line_variable, variable, line_points, pop_size, n_gen (PSO per line point),
                   pop_size_2d, n_gen_2d, swarms (the 2-D optimum), bruteforce_points,
                   bruteforce_points_2d, region_margin, constraint_margin, seed
    [pareto]       enabled, pop_size, n_gen, seed, n_points (NSGA-II fronts of the objective
                   against Y/Q and against sum-Y / (10 + P0/3), railwear.study.pareto)
    [[validation]] case = {...}, reference = {...}, surrogate_reference = {...}, source
    [[comparison]] name, case = {...}, reference = {...}, source
    [quick]        a partial study file deep-merged over this one by ``--quick``

Every malformed entry raises :class:`railwear.errors.InputError` naming the key. Every key of
every table is declared in :mod:`railwear.study.options` (type, default, range, help;
docs/study.md has their table) and read through that declaration; this module adds the checks
that relate keys to each other, one reader per table.
"""

from __future__ import annotations

import copy
import itertools
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from railwear.errors import InputError, require_finite, require_range
from railwear.provenance import scenario_hash
from railwear.scenario import Scenario
from railwear.study.evaluators import Evaluator, make_evaluator
from railwear.study.options import (
    CONSTRAINT_OPTIONS,
    PARETO_OPTIONS,
    SAMPLING_OPTIONS,
    SECTION_OPTIONS,
    SURROGATE_OPTIONS,
    TRAFFIC_OPTIONS,
    VARIABLE_OPTIONS,
    check_keys,
    read_options,
)
from railwear.study.traffic import (
    PER_MEMBER,
    SAFETY,
    WEIGHTED,
    TrafficEvaluator,
    TrafficMember,
    check_members,
    expand_constraints,
)

#: The tables of a study file and their keys (from the declarations of
#: :mod:`railwear.study.options`; an empty tuple: no fixed keys).
SECTIONS: dict[str, tuple[str, ...]] = {
    "study": (), "evaluator": (), "scenario": (), "variables": (), "factors": (),
    "responses": (), "sampling": (), "constraints": (), "surrogate": (), "optimisation": (),
    "pareto": (), "traffic": (), "validation": (), "comparison": (), "quick": (),
} | {k: tuple(o.name for o in v) for k, v in SECTION_OPTIONS.items() if k in
     ("study", "responses", "sampling", "constraints", "surrogate", "optimisation", "pareto",
      "traffic",
      "validation", "comparison")}
VARIABLE_KEYS = tuple(o.name for o in VARIABLE_OPTIONS)
PLANS = SAMPLING_OPTIONS[0].choices
#: the adaptive plan's settings (railwear.study.adaptive.AdaptiveSettings)
ADAPTIVE_KEYS = ("n_start", "batch", "max_points", "criterion", "stop_loo_rel", "stop_ei_rel",
                 "candidates", "min_distance")
HYPER_OPTS = SURROGATE_OPTIONS[0].choices


def scenario_fields() -> tuple[str, ...]:
    """Valid scenario keys: the fields of :class:`railwear.scenario.Scenario`."""
    return Scenario.field_names()


def full_case(values: dict[str, Any]) -> dict[str, Any]:
    """The full scenario of a case: Scenario's defaults filled in and validated (InputError on an
    impossible layout)."""
    return Scenario.from_dict(dict(values)).to_dict()


@dataclass(frozen=True)
class Variable:
    """A continuous design variable: a numeric scenario field with its range [m or as named]."""

    name: str
    lo: float
    hi: float
    levels: int | None = None
    label: str = ""


@dataclass(frozen=True)
class Constraint:
    """response <= max (fixed) or response <= the case's own ``max_from`` response."""

    response: str
    max: float | None = None
    max_from: str | None = None
    label: str = ""

    def describe(self) -> str:
        lim = f"{self.max:g}" if self.max is not None else self.max_from
        return f"{self.response} <= {lim}"


def default_pareto() -> dict[str, Any]:
    """The ``[pareto]`` settings of a study file without that table (seed None: the study's
    seed, filled in by :class:`StudySpec`)."""
    return read_options("pareto", {}, PARETO_OPTIONS)


@dataclass
class StudySpec:
    """A validated study. ``raw`` is the resolved dict (after ``--quick``) that was validated."""

    name: str
    evaluator_name: str
    evaluator_options: dict[str, Any]
    seed: int
    scenario: dict[str, Any]
    variables: list[Variable]
    factors: dict[str, list[Any]]
    responses: list[str]
    objective: str
    sampling: dict[str, Any]
    constraints: list[Constraint]
    surrogate: dict[str, Any]
    optimisation: dict[str, Any]
    validation: list[dict[str, Any]]
    comparison: list[dict[str, Any]]
    raw: dict[str, Any]
    base_dir: str = "."
    quick: bool = False
    description: str = ""
    _evaluator: Evaluator | None = field(default=None, repr=False)
    #: ``[pareto]`` (railwear.study.pareto); absent keys take their declared defaults and an
    #: absent seed the study's seed
    pareto: dict[str, Any] = field(default_factory=default_pareto)
    #: ``[[traffic]]`` members (railwear.study.traffic); empty: one vehicle at one speed
    traffic: list[Any] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.pareto = {**default_pareto(), **self.pareto}
        if self.pareto["seed"] is None:
            self.pareto["seed"] = self.seed

    @property
    def evaluator(self) -> Evaluator:
        if self._evaluator is None:
            self._evaluator = make_evaluator(self.evaluator_name, self.evaluator_options,
                                             self.base_dir)
        return self._evaluator

    @property
    def variable_names(self) -> list[str]:
        return [v.name for v in self.variables]

    def factor_levels(self) -> list[dict[str, Any]]:
        """Every combination of the discrete factors ([{}] when there are none)."""
        if not self.factors:
            return [{}]
        names = list(self.factors)
        return [dict(zip(names, combo, strict=True))
                for combo in itertools.product(*(self.factors[n] for n in names))]

    def study_hash(self) -> str:
        return scenario_hash({"study": self.raw, "evaluator": self.evaluator.identity()})


def level_label(level: dict[str, Any]) -> str:
    """Label of a factor level: ``"1:40"`` for one factor, ``"a=1,b=2"`` for several, ``"all"``."""
    if not level:
        return "all"
    if len(level) == 1:
        return str(next(iter(level.values())))
    return ",".join(f"{k}={v}" for k, v in level.items())


def deep_merge(base: dict[str, Any], over: dict[str, Any]) -> dict[str, Any]:
    """``base`` with ``over`` merged in (tables recursively, everything else replaced)."""
    out = copy.deepcopy(base)
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = deep_merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def load_study(path: str | Path, *, quick: bool = False) -> StudySpec:
    """Read and validate a study file (``quick``: apply its ``[quick]`` table)."""
    p = Path(path)
    try:
        with p.open("rb") as fh:
            data = tomllib.load(fh)
    except FileNotFoundError:
        raise InputError(f"study file: {str(p)!r} not found") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise InputError(f"study file {str(p)!r}: not valid TOML ({exc})") from None
    except IsADirectoryError:
        raise InputError(f"study file: {str(p)!r} is a folder, not a file") from None
    except OSError as exc:
        raise InputError(f"study file {str(p)!r}: cannot be read ({exc.strerror or exc})"
                         ) from None
    return study_from_dict(data, base_dir=p.resolve().parent, quick=quick)


def loads_study(text: str, *, base_dir: str | Path = ".", quick: bool = False) -> StudySpec:
    """Validate a study given as TOML text."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"study file: not valid TOML ({exc})") from None
    return study_from_dict(data, base_dir=base_dir, quick=quick)


def _table(data: dict[str, Any], name: str) -> dict[str, Any]:
    t = data.get(name, {})
    if not isinstance(t, dict):
        raise InputError(f"{name}: expected a table, got {type(t).__name__}")
    return t


def _read(data: dict[str, Any], name: str, defaults: dict[str, Any] | None = None
          ) -> dict[str, Any]:
    """Table ``name`` of the study file read through its declared options."""
    return read_options(name, _table(data, name), SECTION_OPTIONS[name], defaults, strict=True)


def _int(name: str, value: Any, lo: int, hi: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int | float) or (
        isinstance(value, float) and not value.is_integer()
    ):
        raise InputError(f"{name}: expected an integer, got {value!r}")
    return int(require_range(name, value, lo, hi))


def study_from_dict(data: dict[str, Any], *, base_dir: str | Path = ".",
                    quick: bool = False) -> StudySpec:
    """Validate a parsed study file (see the module docstring for the layout; every key's
    declaration is in :mod:`railwear.study.options`)."""
    data = _resolve_quick(data, quick)
    raw = copy.deepcopy(data)
    st = _read(data, "study")
    scen = _read_scenario(data, base_dir)
    variables = _read_variables(data)
    vnames = [v.name for v in variables]
    factors = _read_factors(data, vnames)
    ev, evaluator_options = _read_evaluator(data, st["evaluator"], vnames, factors, base_dir)
    responses, objective = _read_responses(data, ev)
    constraints = _read_constraints(data, responses)
    members = _read_traffic(data, st["evaluator"], base_dir)
    if members:
        ev, responses, objective, constraints = _traffic_study(ev, members, responses,
                                                               objective, constraints)
    spec = StudySpec(
        name=st["name"], evaluator_name=st["evaluator"], evaluator_options=evaluator_options,
        seed=st["seed"], scenario=scen, variables=variables, factors=factors,
        responses=responses, objective=objective,
        sampling=_read_sampling(data, variables, st["seed"]),
        constraints=constraints,
        surrogate=_read(data, "surrogate"), optimisation=_read_optimisation(data, vnames,
                                                                            st["seed"]),
        validation=_case_list(data, "validation", variables, factors, responses),
        comparison=_case_list(data, "comparison", variables, factors, responses),
        raw=raw, base_dir=str(base_dir), quick=quick, description=st["description"],
        _evaluator=ev, pareto=_read_pareto(data, st["seed"]), traffic=members,
    )
    _published_for(st, scen, spec.validation + spec.comparison)
    names = [c["name"] for c in spec.comparison]
    if len(set(names)) != len(names):
        raise InputError(f"comparison: repeated name in {names}")
    # every planned layout must be a valid scenario (e.g. the cant ramp rules at the range ends)
    runs = [{}] + [{"speed_kmh": m.speed_kmh, **({"vehicle": m.vehicle} if m.vehicle else {})}
                   for m in members]
    for level in spec.factor_levels():
        for corner in itertools.product(*((v.lo, v.hi) for v in variables)):
            for run in runs:
                full_case({**spec.scenario, **level, **dict(zip(vnames, corner, strict=True)),
                           **run})
    return spec


def _published_for(st: dict[str, Any], scen: dict[str, Any], items: list[dict[str, Any]]
                   ) -> None:
    """Leave out the published reference values of ``items`` (validation and comparison
    cases) when the study declares the curve they were published for (``[study]
    published_radius_m`` / ``published_speed_kmh``) and its scenario is another: their
    ``source`` says so (issue 22: a copy of the paper's study file for another curve showed
    the paper's Table 3 beside it)."""
    pub = {"radius_m": st.get("published_radius_m"), "speed_kmh": st.get("published_speed_kmh")}
    here = {k: float(full_case(scen)[k]) for k in pub}
    differ = [k for k, v in pub.items() if v is not None and abs(v - here[k]) > 1e-9]
    if not differ:
        return
    what = ", ".join(f"{k} {pub[k]:g}" for k in pub if pub[k] is not None)
    this = ", ".join(f"{k} {here[k]:g}" for k in pub if pub[k] is not None)
    for item in items:
        item["reference"] = {}
        item["surrogate_reference"] = {}
        item["source"] = (f"{item['source']} (reference values left out: published for "
                          f"{what}, this study's curve has {this})")


def _read_traffic(data: dict[str, Any], evaluator: str, base_dir: str | Path
                  ) -> list[TrafficMember]:
    """``[[traffic]]``: the members (railwear.study.traffic); only with the simulation."""
    items = data.get("traffic", [])
    if not isinstance(items, list):
        raise InputError("traffic: expected an array of tables [[traffic]]")
    if items and evaluator != "simulation":
        raise InputError(f"traffic: mixed traffic needs the simulation evaluator (study."
                         f"evaluator is {evaluator!r})")
    members = []
    for i, item in enumerate(items):
        where = f"traffic[{i}]"
        if not isinstance(item, dict):
            raise InputError(f"{where}: expected a table")
        check_keys(where, item, TRAFFIC_OPTIONS)
        for k in ("name", "speed_kmh", "share"):
            if k not in item:
                raise InputError(f"{where}.{k}: required")
        v = read_options("traffic", item, TRAFFIC_OPTIONS, where=where)
        vehicle = v["vehicle"]
        if isinstance(vehicle, str) and not Path(vehicle).is_absolute():
            cand = Path(base_dir) / vehicle
            if cand.is_file():
                vehicle = str(cand.resolve())
        members.append(TrafficMember(v["name"], vehicle, v["speed_kmh"], v["share"],
                                     v["max_cant_deficiency_mm"], v["max_cant_excess_mm"]))
    check_members(members)
    return members


def _traffic_study(ev: Evaluator, members: list[TrafficMember], responses: list[str],
                   objective: str, constraints: list[Constraint]
                   ) -> tuple[Evaluator, list[str], str, list[Constraint]]:
    """A traffic study's evaluator, responses, objective and constraints
    (railwear.study.traffic): wear responses weighted over the members, safety responses and
    constraints per member, each member's cant limits added."""
    if objective not in WEIGHTED:
        raise InputError(f"responses.objective: {objective!r} is not a wear number, so it "
                         f"cannot be weighted over the traffic (one of {', '.join(WEIGHTED)})")
    other = [r for r in responses if r not in WEIGHTED and r not in SAFETY]
    if other:
        raise InputError(f"responses.names: {other[0]!r} has no meaning over mixed traffic "
                         "(it depends on the member); give the wear numbers and the safety "
                         "responses, which are kept per member")
    out = [r for r in responses if r in WEIGHTED]
    for m in members:
        for r in PER_MEMBER:
            if r in responses or r in ("wear_number_N", "cant_deficiency_mm", "cant_excess_mm"):
                out.append(f"{r}@{m.name}")
    return (TrafficEvaluator(ev, members), out, objective,
            expand_constraints(constraints, members, Constraint))


def _resolve_quick(data: Any, quick: bool) -> dict[str, Any]:
    """The study file's tables, with its ``[quick]`` table deep-merged over them when
    ``quick`` (and dropped otherwise); unknown top-level tables refused."""
    if not isinstance(data, dict):
        raise InputError("study file: expected a TOML document of tables")
    for k in data:
        if k not in SECTIONS:
            raise InputError(
                f"{k}: unknown key at the top of the study file; valid keys are "
                f"{', '.join(SECTIONS)}"
            )
    rest = {k: v for k, v in data.items() if k != "quick"}
    if not quick:
        return rest
    q = data.get("quick", {})
    if not isinstance(q, dict):
        raise InputError("quick: expected a table (a partial study file)")
    for k in q:
        if k not in SECTIONS or k == "quick":
            raise InputError(f"quick.{k}: unknown key; valid keys are "
                             f"{', '.join(s for s in SECTIONS if s != 'quick')}")
    return deep_merge(rest, q)


def _read_scenario(data: dict[str, Any], base_dir: str | Path) -> dict[str, Any]:
    """``[scenario]``: Scenario fields only; a relative file path (profile, vehicle, track,
    irregularities) is relative to the study file's folder, as in a scenario file."""
    fields = scenario_fields()
    scen = dict(_table(data, "scenario"))
    for k in scen:
        if k not in fields:
            raise InputError(f"scenario.{k}: unknown scenario key; valid keys are "
                             f"{', '.join(fields)}")
    for k in ("wheel", "rail", "vehicle", "track", "irregularities"):
        v = scen.get(k)
        if isinstance(v, str) and not Path(v).is_absolute():
            cand = Path(base_dir) / v
            if cand.is_file():
                scen[k] = str(cand.resolve())
    return scen


def _read_variables(data: dict[str, Any]) -> list[Variable]:
    """``[variables.NAME]``: at least one; NAME a scenario field; min < max."""
    vt = data.get("variables")
    if not isinstance(vt, dict) or not vt:
        raise InputError("variables: the study needs at least one design variable "
                         "([variables.NAME] with min and max)")
    fields = scenario_fields()
    variables: list[Variable] = []
    for vname, spec in vt.items():
        where = f"variables.{vname}"
        if vname not in fields:
            raise InputError(f"{where}: not a scenario field; valid keys are "
                             f"{', '.join(fields)}")
        if not isinstance(spec, dict):
            raise InputError(f"{where}: expected a table with min and max")
        check_keys(where, spec, VARIABLE_OPTIONS)
        if "min" not in spec or "max" not in spec:
            raise InputError(f"{where}: min and max are required")
        v = read_options("variables", spec, VARIABLE_OPTIONS, where=where)
        if not v["min"] < v["max"]:
            raise InputError(f"{where}: min {v['min']:g} must be below max {v['max']:g}")
        variables.append(Variable(vname, v["min"], v["max"], v["levels"], v["label"]))
    return variables


def _read_factors(data: dict[str, Any], vnames: list[str]) -> dict[str, list[Any]]:
    """``[factors]``: NAME = [level, ...], NAME a scenario field that is not a variable."""
    fields = scenario_fields()
    factors: dict[str, list[Any]] = {}
    for fname, levels in _table(data, "factors").items():
        if fname not in fields:
            raise InputError(f"factors.{fname}: not a scenario field; valid keys are "
                             f"{', '.join(fields)}")
        if fname in vnames:
            raise InputError(f"factors.{fname}: already a continuous design variable")
        if not isinstance(levels, list) or not levels:
            raise InputError(f"factors.{fname}: expected a non-empty list of levels")
        if len(set(map(str, levels))) != len(levels):
            raise InputError(f"factors.{fname}: repeated level in {levels!r}")
        factors[fname] = list(levels)
    return factors


def _read_evaluator(data: dict[str, Any], name: str, vnames: list[str],
                    factors: dict[str, list[Any]], base_dir: str | Path
                    ) -> tuple[Evaluator, dict[str, Any]]:
    """The evaluator with its ``[evaluator]`` options (checked by the evaluator); a CSV
    evaluator's keys default to the variables and factors."""
    options = dict(_table(data, "evaluator"))
    if name == "csv" and not options.get("keys"):
        options["keys"] = vnames + list(factors)
    ev = make_evaluator(name, options, base_dir)
    if ev.inputs is not None:
        for v in vnames:
            if v not in ev.inputs:
                raise InputError(f"variables.{v}: the {ev.name!r} evaluator reads only "
                                 f"{', '.join(ev.inputs)}")
    return ev, options


def _read_responses(data: dict[str, Any], ev: Evaluator) -> tuple[list[str], str]:
    """``[responses]``: names among the evaluator's responses, the objective among names."""
    rt = _read(data, "responses", {"names": list(ev.responses)})
    responses = rt["names"]
    if not responses:
        raise InputError("responses.names: expected a non-empty list of response names")
    for r in responses:
        if r not in ev.responses:
            raise InputError(f"responses.names: unknown response {r!r} for the {ev.name!r} "
                             f"evaluator; valid responses are {', '.join(ev.responses)}")
    objective = rt["objective"]
    if objective not in responses:
        raise InputError(f"responses.objective: {objective!r} is not among responses.names "
                         f"({', '.join(responses)})")
    return list(responses), objective


def _read_sampling(data: dict[str, Any], variables: list[Variable], seed: int
                   ) -> dict[str, Any]:
    """``[sampling]``: the plan and what it needs (levels, n or the points)."""
    sp = _read(data, "sampling", {"seed": seed})
    plan = sp["plan"]
    if plan != "adaptive":
        given = [k for k in ADAPTIVE_KEYS if k in _table(data, "sampling")]
        if given:
            raise InputError(f"sampling.{given[0]}: only the adaptive plan uses it (plan is "
                             f"{plan!r})")
    sampling: dict[str, Any] = {"plan": plan, "seed": sp["seed"]}
    if plan == "grid":
        for v in variables:
            if v.levels is None:
                raise InputError(f"variables.{v.name}.levels: required by the grid plan")
    elif plan in ("uniform", "lhs"):
        if sp["n"] is None:
            raise InputError(f"sampling.n: the {plan} plan needs the number of points n")
        sampling["n"] = sp["n"]
    elif plan == "adaptive":
        sampling.update({k: sp[k] for k in ADAPTIVE_KEYS})
        if sp["max_points"] < sp["n_start"]:
            raise InputError(f"sampling.max_points: {sp['max_points']} is below n_start "
                             f"({sp['n_start']}); the budget must hold the start design")
    else:
        pts = sp["points"]
        if not pts:
            raise InputError("sampling.points: the list plan needs a list of points "
                             "(tables of the design variables)")
        sampling["points"] = [_point(f"sampling.points[{i}]", pt, variables, {},
                                     require_all=True) for i, pt in enumerate(pts)]
    # keys of another plan are refused in one line (issue 21 item 5: an adaptive plan took
    # the grid's levels and the LHS's n without a word)
    raw_sp = _table(data, "sampling")
    if "n" in raw_sp and plan not in ("uniform", "lhs"):
        raise InputError(f"sampling.n: only the uniform and lhs plans use it (plan is {plan!r})")
    if "points" in raw_sp and plan != "list":
        raise InputError(f"sampling.points: only the list plan uses it (plan is {plan!r})")
    if plan != "grid":
        with_levels = [v.name for v in variables if v.levels is not None]
        if with_levels:
            raise InputError(f"variables.{with_levels[0]}.levels: only the grid plan uses it "
                             f"(plan is {plan!r})")
    return sampling


def _read_constraints(data: dict[str, Any], responses: list[str]) -> list[Constraint]:
    """``[[constraints]]``: a response among the responses, exactly one of max (positive) and
    max_from (a response)."""
    ct = data.get("constraints", [])
    if not isinstance(ct, list):
        raise InputError("constraints: expected an array of tables [[constraints]]")
    out: list[Constraint] = []
    for i, c in enumerate(ct):
        where = f"constraints[{i}]"
        if not isinstance(c, dict):
            raise InputError(f"{where}: expected a table")
        check_keys(where, c, CONSTRAINT_OPTIONS)
        if c.get("response") not in responses:
            raise InputError(f"{where}.response: unknown response {c.get('response')!r}; it "
                             f"must be one of responses.names ({', '.join(responses)})")
        if ("max" in c) == ("max_from" in c):
            raise InputError(f"{where}: give exactly one of max (a number) or max_from "
                             "(the response holding each case's limit)")
        if "max_from" in c and c["max_from"] not in responses:
            raise InputError(f"{where}.max_from: unknown response {c['max_from']!r}; it must "
                             f"be one of responses.names ({', '.join(responses)})")
        v = read_options("constraints", c, CONSTRAINT_OPTIONS, where=where)
        if v["max"] is not None and v["max"] <= 0:
            raise InputError(f"{where}.max: {v['max']:g} must be positive (limits are "
                             "normalised as response / limit - 1)")
        out.append(Constraint(v["response"], v["max"], v["max_from"], v["label"]))
    return out


def _read_optimisation(data: dict[str, Any], vnames: list[str], seed: int) -> dict[str, Any]:
    """``[optimisation]``; with two design variables the line variable and the optimised one
    are the two of them (defaults gauge_m and superelevation_m where they are variables)."""
    default_line = vnames[1] if len(vnames) == 2 else None
    defaults = {"seed": seed,
                "line_variable": "gauge_m" if "gauge_m" in vnames else default_line,
                "variable": "superelevation_m" if "superelevation_m" in vnames else vnames[0]}
    o = _read(data, "optimisation", defaults)
    line_var, opt_var = o["line_variable"], o["variable"]
    if len(vnames) == 2:
        if line_var not in vnames:
            raise InputError(f"optimisation.line_variable: {line_var!r} is not a design "
                             f"variable ({', '.join(vnames)})")
        if opt_var not in vnames or opt_var == line_var:
            raise InputError(f"optimisation.variable: {opt_var!r} must be the other design "
                             f"variable than {line_var!r} ({', '.join(vnames)})")
    else:
        o["line_variable"] = None
        o["variable"] = None
    return {"line_variable": o["line_variable"], "variable": o["variable"],
            **{k: v for k, v in o.items() if k not in ("line_variable", "variable")}}


def _read_pareto(data: dict[str, Any], seed: int) -> dict[str, Any]:
    """``[pareto]``: the NSGA-II settings of the fronts of wear against safety (seed: the
    study's by default); which fronts exist follows from the responses (pipeline)."""
    return _read(data, "pareto", {"seed": seed})


def _point(where: str, pt: Any, variables: list[Variable], factors: dict[str, list[Any]],
           *, require_all: bool) -> dict[str, Any]:
    if not isinstance(pt, dict):
        raise InputError(f"{where}: expected a table of design-variable values")
    out: dict[str, Any] = {}
    for v in variables:
        if v.name not in pt:
            if require_all:
                raise InputError(f"{where}: missing design variable {v.name!r}")
            continue
        x = require_range(f"{where}.{v.name}", pt[v.name], v.lo, v.hi,
                          hint="outside the design space of the surrogate")
        out[v.name] = x
    for k, val in pt.items():
        if k in out:
            continue
        if k in factors:
            if val not in factors[k]:
                raise InputError(f"{where}.{k}: {val!r} is not one of the levels "
                                 f"{factors[k]!r} of factor {k!r}")
            out[k] = val
        elif k in scenario_fields():
            out[k] = val
        else:
            raise InputError(f"{where}.{k}: unknown key (not a design variable, factor or "
                             "scenario field)")
    return out


def _case_list(data: dict[str, Any], section: str, variables: list[Variable],
               factors: dict[str, list[Any]], responses: list[str]) -> list[dict[str, Any]]:
    """``[[validation]]`` / ``[[comparison]]``: each case a full design point (every factor
    unless it has one level), its references keyed by responses."""
    items = data.get(section, [])
    if not isinstance(items, list):
        raise InputError(f"{section}: expected an array of tables [[{section}]]")
    out = []
    for i, item in enumerate(items):
        where = f"{section}[{i}]"
        if not isinstance(item, dict):
            raise InputError(f"{where}: expected a table")
        check_keys(where, item, SECTION_OPTIONS[section])
        case = _point(f"{where}.case", item.get("case", {}), variables, factors,
                      require_all=True)
        for f, levels in factors.items():
            if f not in case:
                if len(levels) == 1:
                    case[f] = levels[0]
                else:
                    raise InputError(f"{where}.case: missing factor {f!r} (levels {levels!r})")
        v = read_options(section, {k: x for k, x in item.items() if k != "case"},
                         SECTION_OPTIONS[section], where=where)
        entry = {"case": case, "reference": _references(f"{where}.reference", v["reference"],
                                                        responses),
                 "surrogate_reference": _references(f"{where}.surrogate_reference",
                                                    v.get("surrogate_reference") or {},
                                                    responses),
                 "source": v["source"]}
        if section == "comparison":
            entry["name"] = v["name"] if v["name"] is not None else f"case {i + 1}"
        out.append(entry)
    return out


def _references(where: str, ref: dict[str, Any], responses: list[str]) -> dict[str, float]:
    out = {}
    for r, val in ref.items():
        if r not in responses:
            raise InputError(f"{where}.{r}: unknown response; valid responses "
                             f"are {', '.join(responses)}")
        out[r] = require_finite(f"{where}.{r}", val)
    return out


def is_number(x: Any) -> bool:
    return isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(float(x))
