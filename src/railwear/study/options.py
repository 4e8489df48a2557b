"""Study options declared once: name, type, default, allowed range and help, as SMT declares
its options (``OptionsDictionary.declare``). Every key of a study-file table is declared here
(:data:`SECTION_OPTIONS`); ``railwear.study.studyfile`` reads each table through
:func:`read_options` (unknown keys refused with the valid ones listed, each value checked with
the field and its range named) and adds only the checks that relate keys to each other (a
constraint's response among the responses, a design variable a scenario field, ...). The docs'
table is :func:`options_markdown` (a test holds docs/study.md to it), and a new option is one
line here.

Kinds: ``int``, ``float`` (finite, within ``lo``..``hi``), ``bool``, ``choice`` (one of
``choices``), ``str`` (a string), ``list`` (an array), ``table`` (a TOML table).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Any

from railwear.errors import InputError, require_choice, require_range

__all__ = ["Option", "SURROGATE_OPTIONS", "OPTIMISATION_OPTIONS", "PARETO_OPTIONS",
           "SECTION_OPTIONS",
           "check_option", "read_options", "check_keys", "options_markdown"]


@dataclass(frozen=True)
class Option:
    """One option: ``kind`` (module docstring); ``default`` (None: absent, or the caller
    supplies it, e.g. the study's seed; ``default_text`` says which in the docs); ``lo``/``hi``
    the closed range of a number (None: unbounded); ``choices`` of a choice; ``help`` one line
    for the docs."""

    name: str
    kind: str
    default: Any
    lo: float | None = None
    hi: float | None = None
    choices: tuple[str, ...] = ()
    help: str = ""
    default_text: str = ""


def check_option(section: str, opt: Option, value: Any) -> Any:
    """``value`` checked against ``opt``; InputError naming ``section.name`` and the range."""
    name = f"{section}.{opt.name}"
    if opt.kind == "bool":
        if not isinstance(value, bool):
            raise InputError(f"{name}: expected true or false, got {value!r}")
        return value
    if opt.kind == "choice":
        return require_choice(name, value, opt.choices)
    if opt.kind == "int":
        if isinstance(value, bool) or not isinstance(value, int | float) or (
                isinstance(value, float) and not value.is_integer()):
            raise InputError(f"{name}: expected an integer, got {value!r}")
        return int(require_range(name, value, opt.lo, opt.hi))
    if opt.kind == "float":
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise InputError(f"{name}: expected a finite number, got {value!r}")
        return float(require_range(name, value, opt.lo, opt.hi))
    if opt.kind == "str":
        if not isinstance(value, str):
            raise InputError(f"{name}: expected a string, got {value!r}")
        return value
    if opt.kind == "list":
        if not isinstance(value, list):
            raise InputError(f"{name}: expected an array, got {value!r}")
        return value
    if opt.kind == "table":
        if not isinstance(value, dict):
            raise InputError(f"{name}: expected a table, got {value!r}")
        return value
    raise ValueError(f"option {name}: unknown kind {opt.kind!r}")  # a declaration error


def check_keys(where: str, table: dict[str, Any], options: tuple[Option, ...],
               section: str = "") -> None:
    """Refuse a key of ``table`` (at ``where``) that ``options`` do not declare, listing the
    valid keys of ``[section]``."""
    names = [o.name for o in options]
    for k in table:
        if k not in names:
            raise InputError(f"{where}.{k}: unknown key; valid keys"
                             + (f" of [{section}]" if section else "")
                             + f" are {', '.join(names)}")


def read_options(section: str, table: dict[str, Any], options: tuple[Option, ...],
                 defaults: dict[str, Any] | None = None, *, strict: bool = False,
                 where: str = "") -> dict[str, Any]:
    """The declared ``options`` of a study-file ``section`` read from its ``table``: each value
    checked (messages name ``where.name``, ``where`` defaulting to ``section``), the absent ones
    set to their default (``defaults`` overrides a declaration's); ``strict``: an undeclared
    key is refused first."""
    where = where or section
    if strict:
        check_keys(where, table, options, section if where == section else "")
    over = defaults or {}
    out: dict[str, Any] = {}
    for opt in options:
        if opt.name in table:
            out[opt.name] = check_option(where, opt, table[opt.name])
        else:
            out[opt.name] = copy.deepcopy(over.get(opt.name, opt.default))
    return out


SEED_MAX = 2**63 - 1

#: The evaluators of railwear.study.evaluators (a test holds the two lists together).
EVALUATOR_NAMES = ("branin", "branin-constrained", "simulation", "csv")
#: Sampling plans of railwear.study.sampling.
PLANS = ("grid", "uniform", "lhs", "list", "adaptive")

#: [study]
STUDY_OPTIONS = (
    Option("name", "str", "study", help="name of the study (the report's title)"),
    Option("evaluator", "choice", "simulation", choices=EVALUATOR_NAMES,
           help="what computes a case's responses"),
    Option("seed", "int", 1, 0, SEED_MAX, help="the study's seed (sampling and PSO default)"),
    Option("description", "str", "", help="free text"),
    Option("published_radius_m", "float", None, 1.0, 1.0e6, default_text="none",
           help="the curve radius the [[validation]] and [[comparison]] reference values "
                "were published for [m]: when the scenario's differs, the references are left "
                "out of the summary and the report (a copied study file of another curve "
                "shows no paper values)"),
    Option("published_speed_kmh", "float", None, 1.0, 1000.0, default_text="none",
           help="the speed those reference values were published for [km/h] (as "
                "published_radius_m)"),
)

#: [variables.NAME]: a continuous design variable (NAME a numeric scenario field)
VARIABLE_OPTIONS = (
    Option("min", "float", None, default_text="required", help="lower bound of the range"),
    Option("max", "float", None, default_text="required",
           help="upper bound of the range (above min)"),
    Option("levels", "int", None, 2, 10000, default_text="none (required by the grid plan)",
           help="grid points along the variable"),
    Option("label", "str", "", help="axis label of the report's figures"),
)

#: [responses]
RESPONSE_OPTIONS = (
    Option("names", "list", None, default_text="every response of the evaluator",
           help="the modelled responses"),
    Option("objective", "str", "wear_number_N", help="the response minimised (one of names)"),
)

#: [sampling]: the same points for every factor level (railwear.study.sampling)
SAMPLING_OPTIONS = (
    Option("plan", "choice", "grid", choices=PLANS, help="sampling plan"),
    Option("n", "int", None, 2, 100000, default_text="none (required by uniform and lhs)",
           help="number of points of the uniform and lhs plans"),
    Option("seed", "int", None, 0, SEED_MAX, default_text="the study's seed",
           help="seed of the uniform and lhs plans"),
    Option("points", "list", None, default_text="none (required by the list plan)",
           help="the points of the list plan: tables of every design variable"),
    Option("n_start", "int", 10, 3, 1000,
           help="adaptive: points of the seeded Latin hypercube start, per factor level"),
    Option("batch", "int", 2, 1, 64,
           help="adaptive: infill points per level and batch (the file fixes it, not the run)"),
    Option("max_points", "int", 60, 3, 100000,
           help="adaptive: budget of sample cases per factor level"),
    Option("criterion", "choice", "mixed", choices=("mixed", "ei", "error"),
           help="adaptive infill: expected feasible improvement, largest error, or half each"),
    Option("stop_loo_rel", "float", 0.005, 0.0, 1.0,
           help="adaptive stop: objective's LOO RMSE / mean |objective| at most this ..."),
    Option("stop_ei_rel", "float", 0.001, 0.0, 1.0,
           help="... and the largest expected improvement / best objective at most this"),
    Option("candidates", "int", 4096, 64, 1048576,
           help="adaptive: Sobol candidate points per infill (rounded up to a power of 2)"),
    Option("min_distance", "float", 0.02, 0.0, 0.5,
           help="adaptive: least distance of a new point to the others (unit box, max norm)"),
)

#: [[constraints]]: response <= max, or <= the case's own max_from response
CONSTRAINT_OPTIONS = (
    Option("response", "str", None, default_text="required",
           help="the constrained response (one of responses.names)"),
    Option("max", "float", None, default_text="max or max_from",
           help="fixed limit (positive: limits are normalised as response / limit - 1)"),
    Option("max_from", "str", None, default_text="max or max_from",
           help="response holding each case's own limit (e.g. sum_Y_limit_kN)"),
    Option("label", "str", "", help="name of the constraint in the report"),
)

#: [surrogate]: the Kriging fit (railwear.study.surrogate, SMT KRG)
SURROGATE_OPTIONS = (
    Option("hyper_opt", "choice", "Cobyla", choices=("Cobyla", "TNC"),
           help="optimiser of the Kriging hyperparameters (SMT hyper_opt)"),
    Option("n_start", "int", 2, 1, 50, help="starts of the hyperparameter optimisation"),
    Option("map_points", "int", 41, 5, 501, help="grid points per axis of the surrogate maps"),
    Option("eval_noise", "bool", False, help="fit a noise (nugget) term (SMT eval_noise)"),
)

#: [optimisation]: the optimal line and the optimum (railwear.study.optimise, pymoo PSO);
#: line_variable and variable are checked against the design variables by the study file
OPTIMISATION_OPTIONS = (
    Option("line_variable", "str", None, default_text="gauge_m (or the second variable)",
           help="variable along the optimal line (two design variables)"),
    Option("variable", "str", None, default_text="superelevation_m (or the first variable)",
           help="variable optimised at each point of the line"),
    Option("line_points", "int", 41, 2, 2001, help="points of the optimal line"),
    Option("pop_size", "int", 15, 4, 1000, help="PSO swarm size per line point"),
    Option("n_gen", "int", 20, 2, 10000, help="PSO generations per line point"),
    Option("pop_size_2d", "int", 40, 4, 1000, help="PSO swarm size of the 2-D optimum"),
    Option("n_gen_2d", "int", 60, 2, 10000, help="PSO generations of the 2-D optimum"),
    Option("bruteforce_points", "int", 1001, 11, 10**6,
           help="points of the brute-force check along a line"),
    Option("bruteforce_points_2d", "int", 401, 11, 3001,
           help="points per axis of the 2-D brute-force check"),
    Option("region_margin", "float", 0.05, 0.0, 10.0,
           help="optimal region: wear <= optimum + margin abs(optimum)"),
    Option("constraint_margin", "float", 0.10, 0.0, 0.99,
           help="optimal region: every constrained response / limit <= 1 - margin"),
    Option("seed", "int", None, 0, SEED_MAX, default_text="the study's seed",
           help="PSO seed (default: the study's seed)"),
    Option("swarms", "int", 4, 1, 100, help="independent swarms of the 2-D optimum"),
)

#: [pareto]: the fronts of the objective against Y/Q and against sum-Y / (10 + P0/3) per
#: factor level (railwear.study.pareto, pymoo NSGA-II on the surrogates)
PARETO_OPTIONS = (
    Option("enabled", "bool", True, help="compute the Pareto fronts of wear against safety"),
    Option("pop_size", "int", 40, 4, 1000, help="NSGA-II population size"),
    Option("n_gen", "int", 100, 2, 10000, help="NSGA-II generations"),
    Option("seed", "int", None, 0, SEED_MAX, default_text="the study's seed",
           help="NSGA-II seed (default: the study's seed)"),
    Option("n_points", "int", 25, 2, 1000,
           help="front points kept (at most; evenly spread along the front)"),
    Option("refine", "bool", True,
           help="refine each kept point by its epsilon-constraint problem (SciPy SLSQP)"),
)

_CASE_LIST_OPTIONS = (
    Option("case", "table", None, default_text="required",
           help="every design variable and (with several levels) every factor"),
    Option("reference", "table", {}, default_text="none",
           help="published simulated values {response = value}"),
)

#: [[validation]]: held-out layouts (the study's Table 2)
VALIDATION_OPTIONS = (
    *_CASE_LIST_OPTIONS,
    Option("surrogate_reference", "table", {}, default_text="none",
           help="published surrogate values {response = value}"),
    Option("source", "str", "", help="where the references come from"),
)

#: [[comparison]]: named layouts simulated beside the optimum (the study's Table 3)
COMPARISON_OPTIONS = (
    Option("name", "str", None, default_text="case N", help="name of the layout (unique)"),
    *_CASE_LIST_OPTIONS,
    Option("source", "str", "", help="where the references come from"),
)

#: [[traffic]]: mixed traffic (railwear.study.traffic)
TRAFFIC_OPTIONS = (
    Option("name", "str", None, default_text="required", help="name of the member (no '@')"),
    Option("vehicle", "str", None, default_text="the scenario's",
           help="vehicle parameter set (bundled name or file), e.g. sgnss_y25_tare"),
    Option("speed_kmh", "float", None, 1.0, 200.0, default_text="required",
           help="the member's speed [km/h]"),
    Option("share", "float", None, 1e-9, 1e12, default_text="required",
           help="share of the annual tonnage (normalised over the members)"),
    Option("max_cant_deficiency_mm", "float", 150.0, 0.0, 300.0,
           help="cant deficiency limit [mm] (EN 13803 as commonly quoted, [L])"),
    Option("max_cant_excess_mm", "float", 110.0, 0.0, 300.0,
           help="cant excess limit [mm] (EN 13803 as commonly quoted, [L])"),
)

#: Every declared table of a study file; [evaluator] (checked by the evaluator), [scenario]
#: (the Scenario fields), [variables] (a table per variable), [factors] (NAME = [levels]) and
#: [quick] (a partial study file) have no fixed keys.
SECTION_OPTIONS: dict[str, tuple[Option, ...]] = {
    "study": STUDY_OPTIONS, "variables.NAME": VARIABLE_OPTIONS, "responses": RESPONSE_OPTIONS,
    "sampling": SAMPLING_OPTIONS, "constraints": CONSTRAINT_OPTIONS,
    "surrogate": SURROGATE_OPTIONS, "optimisation": OPTIMISATION_OPTIONS,
    "pareto": PARETO_OPTIONS, "traffic": TRAFFIC_OPTIONS, "validation": VALIDATION_OPTIONS,
    "comparison": COMPARISON_OPTIONS,
}


def _default_text(o: Option) -> str:
    if o.default_text:
        return o.default_text
    if o.kind == "bool":
        return "true" if o.default else "false"
    if o.kind in ("choice", "str"):
        return f'"{o.default}"'
    return f"{o.default:g}" if isinstance(o.default, int | float) else str(o.default)


def _allowed_text(o: Option) -> str:
    if o.kind in ("int", "float"):
        lo = "-inf" if o.lo is None else f"{o.lo:g}"
        hi = "inf" if o.hi is None else f"{o.hi:g}"
        return f"{lo} .. {hi}" if (o.lo, o.hi) != (None, None) else "finite"
    return {"bool": "true / false", "choice": ", ".join(o.choices), "str": "text",
            "list": "array", "table": "table"}[o.kind]


def options_markdown() -> str:
    """The Markdown table of every declared option (docs/study.md holds it verbatim)."""
    rows = ["| option | type | default | allowed | what it sets |", "|---|---|---|---|---|"]
    for section, opts in SECTION_OPTIONS.items():
        for o in opts:
            rows.append(f"| `{section}.{o.name}` | {o.kind} | {_default_text(o)} | "
                        f"{_allowed_text(o)} | {o.help} |")
    return "\n".join(rows)
