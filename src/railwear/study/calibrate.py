"""Vehicle-model calibration against published results, with held-out targets (issue 8 item 5).

``railwear calibrate CAL.toml --out DIR [--quick] [--workers N]``. A calibration file names

- the base vehicle parameter set and the model that evaluates a parameter set
  (``model = "steady"``: the steady curving state with the friction released,
  :func:`railwear.dynamics.curving.steady_curving`, which reproduces the time-domain wear
  numbers on irregular track within about 1 % at a twentieth of the cost, docs/vehicle-track.md
  11.8; or ``"simulation"``: :func:`railwear.dynamics.simulate`);
- ``[[parameter]]``: the vehicle parameters to vary, each as ``section.key`` of the parameter
  file with ``bounds`` inside its physical range and the ``range_source`` of that range;
- ``[[target]]``: published results, each with its ``value``, ``source`` and ``role``:
  ``"fit"`` targets enter the misfit, ``"holdout"`` targets never do (they are computed for the
  final parameter set only). A target is a response of one scenario (``response``: a wear
  number, a zone's share of the total, the leading wheelset's attack angle, ...) or, with
  ``kind = "optimum"``, the value of a layout variable that minimises a response (e.g. Fig. 13's
  optimal superelevation at a given gauge), found from ``points`` evaluations over ``range``
  and the vertex of the parabola through the best three;
- the misfit: the weighted RMS of the fit targets' relative errors,
  J = sqrt(sum w_i ((m_i - t_i) / t_i)^2 / sum w_i).

The run reuses the study machinery (resumable case store, parallel runners, Latin hypercube,
SMT Kriging, pymoo PSO), in stages:

1. **screen**: the base set and each parameter alone at its two bounds, with ``screen.model``
   (default: the calibration's model; the steady model releases the friction elements and so
   cannot see friction coefficients: screen with ``"simulation"`` where they are varied); a
   parameter is kept when it moves some fit target by at least ``screen.keep_threshold`` of
   the target's value;
2. **sample**: a seeded Latin hypercube of ``sampling.n`` sets over the kept parameters (the
   others at their base values);
3. **surrogate and optimise**: a Kriging model of every fit target over the kept parameters,
   PSO on the predicted misfit, the predicted optimum evaluated (``optimise.infill`` rounds,
   refitting each time); the final set is the evaluated set with the lowest misfit;
4. **confirm**: the fit and held-out targets for the final set with the ``[confirm]`` model
   (e.g. the time-domain simulation with the reference creep model FASTSIM).

Every case is keyed by its content: the parameter values, the full scenario, the SHA-256 of the
base vehicle file and railwear's version, so a changed base file or target is a new case and a
rerun computes only what is missing. ``DIR`` receives ``cases.sqlite``, ``plan.json``,
``calibration.json`` (stages, kept parameters, fit table, misfits, runs and time spent,
provenance), ``fit_table.csv`` and the calibrated parameter file ``<name>.toml``, in which every
calibrated value carries ``calibrated = "<calibration file>, <date>"`` beside its original
source.
"""

from __future__ import annotations

import csv
import dataclasses
import hashlib
import io
import json
import math
import re
import sys
import tempfile
import time
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from railwear import __version__
from railwear.errors import InputError, require_range
from railwear.parameter_files import check_value
from railwear.provenance import provenance
from railwear.study.evaluators import Evaluator, flatten_summary
from railwear.study.options import SEED_MAX, Option, read_options
from railwear.study.runners import make_runner
from railwear.study.sampling import latin_hypercube, scale
from railwear.study.store import CaseStore, atomic_write_text, case_key, utc_now, write_plan

__all__ = ["CalibrationSpec", "load_calibration", "run_calibration", "CalibrationEvaluator",
           "MODELS", "RESPONSES"]

#: Models that evaluate a parameter set on one scenario.
MODELS = ("steady", "simulation")
#: Responses a target can name (``wear_share_*`` = zone / total; attack: the leading wheelset's
#: outward angle of attack; lateral: its lateral displacement; ``max_*`` only from the
#: simulation).
RESPONSES = ("wear_inner_tread_N", "wear_outer_tread_N", "wear_outer_flange_N", "wear_number_N",
             "wear_share_inner_tread", "wear_share_outer_tread", "wear_share_outer_flange",
             "leading_attack_outward_mrad", "leading_lateral_mm", "max_Y_over_Q",
             "max_sum_Y_2m_kN")
_ZONES = {"inner_tread": "wear_inner_tread_N", "outer_tread": "wear_outer_tread_N",
          "outer_flange": "wear_outer_flange_N", "total": "wear_number_N"}


# --------------------------------------------------------------------------- specification
@dataclass(frozen=True)
class Parameter:
    path: str  # "section.key" of the parameter file
    lo: float
    hi: float
    base: float
    range_source: str
    log: bool = False  # sampled and modelled in log(value) (a range of a decade or more)

    def to_model(self, v: float | np.ndarray) -> float | np.ndarray:
        """Value [unit of the key] -> the coordinate of sampling, Kriging and PSO."""
        return np.log(v) if self.log else v

    def from_model(self, u: float | np.ndarray) -> float | np.ndarray:
        return np.exp(u) if self.log else u


@dataclass(frozen=True)
class Target:
    name: str
    role: str  # "fit" | "holdout"
    response: str
    value: float
    source: str
    case: dict[str, Any]
    weight: float = 1.0
    kind: str = "response"  # "response" | "optimum"
    variable: str = ""
    range: tuple[float, float] = (0.0, 0.0)
    points: int = 0


@dataclass(frozen=True)
class CalibrationSpec:
    name: str
    path: str
    vehicle_file: str
    vehicle_sha256: str
    model: str
    scenario: dict[str, Any]
    parameters: list[Parameter]
    targets: list[Target]
    seed: int = 1
    keep_threshold: float = 0.02
    n_samples: int = 24
    infill: int = 2
    pop_size: int = 40
    n_gen: int = 60
    confirm_model: str = "simulation"
    confirm_scenario: dict[str, Any] = field(default_factory=dict)
    quick: bool = False
    screen_model: str = "steady"

    @property
    def fit_targets(self) -> list[Target]:
        return [t for t in self.targets if t.role == "fit"]

    @property
    def holdout_targets(self) -> list[Target]:
        return [t for t in self.targets if t.role == "holdout"]


def _sha256(path: Path) -> str:
    """The vehicle file's content hash, with the files it ``extends`` (a change of the base is
    a change of the vehicle)."""
    from railwear.scenario import input_file_sha256

    return input_file_sha256("vehicle", Path(path))


_EXTENDS_LINE = re.compile(r'^(\s*extends\s*=\s*)"([^"]*)"(.*)$', re.M)


def _anchored(text: str, vehicle_file: str) -> str:
    """A vehicle file's text to be written elsewhere (a variant, the calibrated file): a base
    it ``extends`` by a relative path is named by its absolute path, so it still resolves."""
    from railwear.conventions import BUNDLED_VEHICLES

    def fix(m: re.Match) -> str:
        name = m.group(2)
        if name in BUNDLED_VEHICLES or Path(name).is_absolute():
            return m.group(0)
        return f'{m.group(1)}{json.dumps(str((Path(vehicle_file).parent / name).resolve()))}' \
               f'{m.group(3)}'

    return _EXTENDS_LINE.sub(fix, text, count=1)


def _inherited(vehicle_file: str) -> dict:
    """The resolved entries of a vehicle file (those of the files it ``extends`` included):
    a calibrated value of an inherited entry is written into the variant with its source."""
    from railwear.vehicle.parameters import load_vehicle

    return dict(load_vehicle(vehicle_file).entries)


def _vehicle_path(name_or_path: str, base_dir: Path) -> Path:
    from railwear.parameter_files import data_path as _data_path
    from railwear.scenario import BUNDLED_VEHICLES

    if name_or_path in BUNDLED_VEHICLES:
        return _data_path(name_or_path, "vehicle")
    p = Path(name_or_path)
    if not p.is_absolute():
        p = base_dir / p
    if not p.is_file():
        raise InputError(f"calibration.vehicle: {name_or_path!r} is neither a bundled parameter "
                         f"set ({', '.join(BUNDLED_VEHICLES)}) nor a file")
    return p


def _table(d: Any, where: str) -> dict[str, Any]:
    if not isinstance(d, dict):
        raise InputError(f"{where}: expected a table")
    return d


def _unknown(d: dict[str, Any], allowed: set[str], where: str) -> None:
    extra = sorted(set(d) - allowed)
    if extra:
        raise InputError(f"{where}: unknown key(s) {', '.join(extra)}; valid keys are "
                         f"{', '.join(sorted(allowed))}")


def _num(d: dict[str, Any], key: str, where: str) -> float:
    v = d.get(key)
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        raise InputError(f"{where}.{key}: expected a finite number, got {v!r}")
    return float(v)


def _str(d: dict[str, Any], key: str, where: str) -> str:
    v = d.get(key)
    if not isinstance(v, str) or not v.strip():
        raise InputError(f"{where}.{key}: expected a non-empty string, got {v!r}")
    return v


def _merge_quick(raw: dict[str, Any]) -> dict[str, Any]:
    """Apply ``[quick]``: its tables override the same tables of the file, key by key."""
    quick = _table(raw.get("quick", {}), "quick")
    out = {k: v for k, v in raw.items() if k != "quick"}
    for sec, over in quick.items():
        if sec not in _SECTIONS or sec == "quick":
            raise InputError(f"quick.{sec}: unknown key; valid keys are "
                             f"{', '.join(sorted(_SECTIONS - {'quick'}))}")
        if sec == "target":
            over = _table(over, "quick.target")
            tg = [dict(t) for t in out.get("target", [])]
            for t in tg:
                if t.get("kind") == "optimum" and "optimum_points" in over:
                    t["points"] = over["optimum_points"]
            out["target"] = tg
            continue
        base = dict(_table(out.get(sec, {}), sec))
        base.update(_table(over, f"quick.{sec}"))
        out[sec] = base
    return out


def _either(d: dict[str, Any], key: str, where: str, default: str, other: str) -> str:
    """``d[key]`` as a string (``default`` if absent) that must be ``default`` or ``other``."""
    v = str(d.get(key, default))
    if v not in (default, other):
        raise InputError(f"{where}.{key}: {v!r} is not {default!r} or {other!r}")
    return v


# The scalar settings of the calibration file, declared once (name, kind, default, allowed
# range, help) and read through railwear.study.options, as the study file's are. A default of
# None is supplied by the caller.
_CALIBRATION_OPTIONS = (
    Option("model", "choice", "steady", choices=MODELS,
           help="model that evaluates a parameter set during the exploration"),
    Option("seed", "int", 1, 0, SEED_MAX,
           help="seed of the Latin hypercube, the Kriging fits and the PSO"),
)
_SCREEN_OPTIONS = (
    Option("keep_threshold", "float", 0.02, 0.0, 1.0,
           help="a parameter is kept when it moves some fit target by this share of its value"),
    Option("model", "choice", None, choices=MODELS,
           help="model of the screen (default: calibration.model)"),
)
_SAMPLING_OPTIONS = (
    Option("n", "int", 24, 2, 10000, help="Latin hypercube sets over the kept parameters"),
)
_OPTIMISE_OPTIONS = (
    Option("infill", "int", 2, 0, 50,
           help="rounds of Kriging fit, PSO and evaluation of the predicted optimum"),
    Option("pop_size", "int", 40, 4, 1000, help="PSO swarm size"),
    Option("n_gen", "int", 60, 1, 10000, help="PSO generations"),
)
_CONFIRM_OPTIONS = (
    Option("model", "choice", "simulation", choices=MODELS,
           help="model of the confirmation of the final and the base set"),
)
#: The top-level tables of a calibration file, and the keys of a [[parameter]] and a [[target]].
_SECTIONS = {"calibration", "scenario", "parameter", "target", "screen", "sampling", "optimise",
             "confirm", "quick"}
_PARAMETER_KEYS = {"path", "bounds", "range_source", "scale"}
_TARGET_KEYS = {"name", "role", "response", "value", "source", "case", "weight", "kind",
                "variable", "range", "points"}


def _read_section(raw: dict[str, Any], section: str, options: tuple[Option, ...],
                  defaults: dict[str, Any] | None = None, tables: tuple[str, ...] = ()
                  ) -> dict[str, Any]:
    """A settings table of the file (absent: every option at its default): no keys but the
    declared ``options`` and the sub-``tables``, each option read and checked."""
    table = _table(raw.get(section, {}), section)
    _unknown(table, {opt.name for opt in options} | set(tables), section)
    return read_options(section, table, options, defaults)


def _read_toml(p: Path) -> dict[str, Any]:
    """The calibration file's TOML; a missing or unreadable file is an InputError."""
    try:
        return tomllib.loads(p.read_text())
    except FileNotFoundError:
        raise InputError(f"calibration file {str(p)!r} not found") from None
    except (UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise InputError(f"calibration file {str(p)!r}: not valid TOML ({exc})") from None


def _read_calibration(raw: dict[str, Any], base_dir: Path) -> tuple[str, Path, dict[str, Any]]:
    """``[calibration]``: the name, the base vehicle file (a bundled set or a path relative to
    the calibration file) and the options ``model`` and ``seed``."""
    cal = _table(raw.get("calibration", {}), "calibration")
    _unknown(cal, {"name", "vehicle"} | {opt.name for opt in _CALIBRATION_OPTIONS},
             "calibration")
    name = _str(cal, "name", "calibration")
    if not all(c.isalnum() or c in "_-" for c in name):
        raise InputError(f"calibration.name: {name!r} may hold letters, digits, '_' and '-'")
    vfile = _vehicle_path(str(cal.get("vehicle", "sgnss_y25")), base_dir)
    return name, vfile, cal


def _read_scenario(raw: dict[str, Any]) -> dict[str, Any]:
    """``[scenario]``: the scenario fields every target shares (the vehicle excepted)."""
    from railwear.scenario import Scenario

    scen = dict(_table(raw.get("scenario", {}), "scenario"))
    if "vehicle" in scen:
        raise InputError("scenario.vehicle: the vehicle is calibration.vehicle (with the "
                         "parameters varied), not a scenario field here")
    Scenario.from_dict(scen)  # validates every field and value
    return scen


def _parameter_path(item: dict[str, Any], where: str, vfile: Path, entries: dict[str, Any],
                    seen: set[str]) -> str:
    """A [[parameter]]'s ``path``: ``section.key`` of an entry of the vehicle file, listed once
    (added to ``seen``)."""
    ppath = _str(item, "path", where)
    if ppath.count(".") != 1:
        raise InputError(f"{where}.path: {ppath!r} must be 'section.key'")
    if ppath.replace(".", "_") not in entries:
        raise InputError(f"{where}.path: {ppath!r} is not an entry of {vfile.name}")
    if ppath in seen:
        raise InputError(f"{where}.path: {ppath!r} is listed twice")
    seen.add(ppath)
    return ppath


def _bounds(item: dict[str, Any], where: str) -> tuple[float, float]:
    """A [[parameter]]'s ``bounds = [min, max]``: finite, 0 < min < max."""
    b = item.get("bounds")
    if not (isinstance(b, list) and len(b) == 2):
        raise InputError(f"{where}.bounds: expected [min, max]")
    lo, hi = (_num({"v": b[0]}, "v", f"{where}.bounds[0]"),
              _num({"v": b[1]}, "v", f"{where}.bounds[1]"))
    if not lo < hi:
        raise InputError(f"{where}.bounds: min {lo:g} must be below max {hi:g}")
    if lo <= 0.0:
        raise InputError(f"{where}.bounds: {lo:g} must be > 0 (parameter files hold "
                         "positive values)")
    return lo, hi


def _read_parameter(item: Any, where: str, vfile: Path, entries: dict[str, Any],
                    seen: set[str]) -> Parameter:
    """One [[parameter]]: its path, bounds, scale and the source of its range."""
    item = _table(item, where)
    _unknown(item, _PARAMETER_KEYS, where)
    ppath = _parameter_path(item, where, vfile, entries, seen)
    lo, hi = _bounds(item, where)
    # both bounds inside the range of the entry's unit (a _ratio in (0, 1], an angle in
    # (0, 1.4) rad, a mass in [1, 2e5] kg, ...: parameter_files.check_value)
    for label, v in (("bounds[0]", lo), ("bounds[1]", hi)):
        try:
            check_value(ppath.replace(".", "_"), v, frozenset())
        except InputError as exc:
            raise InputError(f"{where}.{label}: {exc}") from None
    scale_ = _either(item, "scale", where, "linear", "log")
    return Parameter(ppath, lo, hi, entries[ppath.replace(".", "_")].value,
                     _str(item, "range_source", where), scale_ == "log")


def _read_parameters(items: Any, vfile: Path, entries: dict[str, Any]) -> list[Parameter]:
    """Every [[parameter]] (at least one); ``entries`` are those of the vehicle file."""
    seen: set[str] = set()
    params = [_read_parameter(item, f"parameter[{i}]", vfile, entries, seen)
              for i, item in enumerate(items)]
    if not params:
        raise InputError("parameter: a calibration needs at least one [[parameter]]")
    return params


def _target_response(item: dict[str, Any], where: str, role: str, model: str) -> str:
    """A [[target]]'s ``response``: one of :data:`RESPONSES`, a ``max_*`` one fitted only with
    the simulation."""
    resp = _str(item, "response", where)
    if resp not in RESPONSES:
        raise InputError(f"{where}.response: {resp!r} is not one of {', '.join(RESPONSES)}")
    if resp.startswith("max_") and model == "steady" and role == "fit":
        raise InputError(f"{where}.response: {resp} needs model = 'simulation' (the steady "
                         "state has no time history)")
    return resp


def _optimum_fields(item: dict[str, Any], where: str, case: dict[str, Any]) -> dict[str, Any]:
    """The ``variable``, ``range`` and ``points`` of a ``kind = "optimum"`` target."""
    from railwear.scenario import Scenario

    var = _str(item, "variable", where)
    if var not in Scenario.field_names() or var in case:
        raise InputError(f"{where}.variable: {var!r} must be a scenario field that "
                         "the target's case does not fix")
    rg = item.get("range")
    if not (isinstance(rg, list) and len(rg) == 2
            and all(isinstance(v, int | float) and not isinstance(v, bool)
                    and math.isfinite(v) for v in rg) and rg[0] < rg[1]):
        raise InputError(f"{where}.range: expected [min, max] of two finite numbers with "
                         f"min < max, got {rg!r}")
    pts = int(_num(item, "points", where))
    require_range(f"{where}.points", pts, 3, 101)
    return {"variable": var, "range": (float(rg[0]), float(rg[1])), "points": pts}


#: the layout fields every target's case gives (issue 21 item 5)
LAYOUT_FIELDS = ("superelevation_m", "gauge_m", "rail_inclination")


def _check_target_value(resp: str, value: float, where: str) -> None:
    """A published value of ``resp`` with the sign and range it can have: wear numbers and the
    safety maxima > 0, a zone's share of the total in (0, 1]; the attack angle and lateral
    displacement any sign."""
    if resp.startswith("wear_share_"):
        require_range(where, value, 0.0, 1.0, lo_open=True)
    elif resp.endswith(("_N", "_kN")) or resp == "max_Y_over_Q":
        require_range(where, value, 0.0, None, lo_open=True)


def _read_target(item: Any, where: str, model: str, scen: dict[str, Any],
                 names: set[str]) -> Target:
    """One [[target]]: name (used once, added to ``names``), role, response, nonzero value,
    case (on top of ``scen``), weight, kind and, for an optimum, its variable and range."""
    from railwear.scenario import Scenario

    item = _table(item, where)
    _unknown(item, _TARGET_KEYS, where)
    tname = _str(item, "name", where)
    if tname in names:
        raise InputError(f"{where}.name: {tname!r} is used twice")
    names.add(tname)
    role = _either(item, "role", where, "fit", "holdout")
    resp = _target_response(item, where, role, model)
    value = _num(item, "value", where)
    if value == 0.0:
        raise InputError(f"{where}.value: 0 (the misfit uses relative errors)")
    kind = _either(item, "kind", where, "response", "optimum")
    if kind == "response":
        _check_target_value(resp, value, f"{where}.value")
    case = dict(_table(item.get("case", {}), f"{where}.case"))
    missing = [k for k in LAYOUT_FIELDS if k not in case
               and not (kind == "optimum" and item.get("variable") == k)]
    if missing:
        raise InputError(f"{where}.case: {', '.join(missing)} missing (a target names its "
                         "whole layout: superelevation_m, gauge_m and rail_inclination; the "
                         "scenario's defaults would silently stand in)")
    Scenario.from_dict({**scen, **case})
    weight = _num(item, "weight", where) if "weight" in item else 1.0
    require_range(f"{where}.weight", weight, 0.0, 1e6, lo_open=True)
    extra = _optimum_fields(item, where, case) if kind == "optimum" else {}
    if kind == "optimum" and not extra["range"][0] <= value <= extra["range"][1]:
        raise InputError(f"{where}.value: {value:g} is outside the target's range "
                         f"[{extra['range'][0]:g}, {extra['range'][1]:g}] of {extra['variable']}")
    return Target(tname, role, resp, value, _str(item, "source", where), case, weight, kind,
                  **extra)


def _read_targets(items: Any, model: str, scen: dict[str, Any]) -> list[Target]:
    """Every [[target]] (at least one with role = 'fit')."""
    names: set[str] = set()
    targets = [_read_target(item, f"target[{i}]", model, scen, names)
               for i, item in enumerate(items)]
    if not any(t.role == "fit" for t in targets):
        raise InputError("target: a calibration needs at least one target with role = 'fit'")
    return targets


def _read_confirm(raw: dict[str, Any], scen: dict[str, Any]) -> tuple[str, dict[str, Any]]:
    """``[confirm]``: the confirmation model and the scenario fields it changes."""
    from railwear.scenario import Scenario

    model = _read_section(raw, "confirm", _CONFIRM_OPTIONS, tables=("scenario",))["model"]
    cscen = dict(_table(raw.get("confirm", {}).get("scenario", {}), "confirm.scenario"))
    Scenario.from_dict({**scen, **cscen})
    return model, cscen


def load_calibration(path: str | Path, *, quick: bool = False) -> CalibrationSpec:
    """Read and validate a calibration file (module docstring); every bad entry is an
    :class:`InputError` naming it."""
    from railwear.vehicle.parameters import parameter_entries, resolved_vehicle_toml

    p = Path(path)
    raw = _read_toml(p)
    _unknown(raw, _SECTIONS, p.name)
    if quick:
        raw = _merge_quick(raw)
    name, vfile, cal = _read_calibration(raw, p.parent)
    # the vehicle's entries with those of the files it extends
    _, entries = parameter_entries(resolved_vehicle_toml(vfile)[0], vfile)
    calibration = read_options("calibration", cal, _CALIBRATION_OPTIONS)
    model = calibration["model"]
    scen = _read_scenario(raw)
    params = _read_parameters(raw.get("parameter", []), vfile, entries)
    targets = _read_targets(raw.get("target", []), model, scen)
    screen = _read_section(raw, "screen", _SCREEN_OPTIONS, {"model": model})
    sampling = _read_section(raw, "sampling", _SAMPLING_OPTIONS)
    optimise = _read_section(raw, "optimise", _OPTIMISE_OPTIONS)
    cmodel, cscen = _read_confirm(raw, scen)
    return CalibrationSpec(
        name, str(p), str(vfile), _sha256(vfile), model, scen, params, targets,
        seed=calibration["seed"], keep_threshold=screen["keep_threshold"],
        n_samples=sampling["n"], infill=optimise["infill"], pop_size=optimise["pop_size"],
        n_gen=optimise["n_gen"], confirm_model=cmodel, confirm_scenario=cscen, quick=quick,
        screen_model=screen["model"])


# --------------------------------------------------------------------------- evaluation
def _variant_file(base_file: str, base_sha: str, values: dict[str, float]) -> str:
    """A content-addressed parameter file with ``values`` applied (written once, reused)."""
    from railwear.vehicle.parameters import override_parameter_text

    text = Path(base_file).read_text()
    if _sha256(Path(base_file)) != base_sha:
        raise RuntimeError(f"the base vehicle file {base_file} changed since the calibration "
                           "was planned; rerun the calibration")
    out = _anchored(override_parameter_text(text, values, inherited=_inherited(base_file)),
                    base_file)
    h = hashlib.sha256(out.encode()).hexdigest()[:20]
    folder = Path(tempfile.gettempdir()) / f"railwear-variants-{__version__}"
    folder.mkdir(exist_ok=True)
    path = folder / f"vehicle_{h}.toml"
    if not path.is_file():
        tmp = path.with_suffix(f".{time.monotonic_ns()}.tmp")
        tmp.write_text(out)
        tmp.replace(path)
    return str(path)


def check_parameter_sets(spec: CalibrationSpec, base: dict[str, float]) -> None:
    """Before the first case (issue 21 item 2): the base vehicle file and its variant with each
    parameter at each of its bounds loaded and assembled (ranges, structure, static preloads),
    and the scenario's track file loaded; a set that fails is an :class:`InputError` naming the
    parameter and the bound."""
    from railwear.scenario import Scenario
    from railwear.vehicle.parameters import load_track, load_vehicle

    sets = [("the base set", dict(base))]
    for p in spec.parameters:
        for label, v in (("lower", p.lo), ("upper", p.hi)):
            sets.append((f"{p.path} at its {label} bound {v:g}", {**base, p.path: v}))
    for label, values in sets:
        try:
            load_vehicle(_variant_file(spec.vehicle_file, spec.vehicle_sha256, values)).model()
        except InputError as exc:
            raise InputError(f"calibration vehicle {spec.vehicle_file!r} with {label}: "
                             f"{exc}") from None
    for scen in (spec.scenario, {**spec.scenario, **spec.confirm_scenario}):
        track = Scenario.from_dict(dict(scen)).track
        if track != "rigid":
            load_track(track)


def _shares(out: dict[str, float]) -> None:
    tot = out.get("wear_number_N", 0.0)
    for zone in ("inner_tread", "outer_tread", "outer_flange"):
        out[f"wear_share_{zone}"] = out[_ZONES[zone]] / tot if tot > 0 else 0.0


class CalibrationEvaluator(Evaluator):
    """One parameter set on one scenario. Case: ``{"parameters": {path: value}, "scenario":
    {...}, "model": "steady" | "simulation", "vehicle_file": path, "vehicle_sha256": hex}``;
    responses :data:`RESPONSES` (the ``max_*`` ones from the simulation only)."""

    name = "calibration"
    responses = RESPONSES
    inputs = ("parameters", "scenario", "model", "vehicle_file", "vehicle_sha256")
    option_defaults: dict[str, Any] = {}

    def __call__(self, case: dict[str, Any], want_history: bool = False) -> dict[str, Any]:
        from railwear.scenario import Scenario

        vfile = _variant_file(case["vehicle_file"], case["vehicle_sha256"], case["parameters"])
        s = Scenario.from_dict({**case["scenario"], "vehicle": vfile})
        if case["model"] == "steady":
            from railwear.dynamics.curving import steady_curving

            r = steady_curving(s, friction="released")
            w = r.wear_numbers()
            out = {_ZONES[z]: float(w[z]) for z in _ZONES}
            lead = r.wheelsets()[0]
            out["leading_attack_outward_mrad"] = lead["attack_outward_mrad"]
            out["leading_lateral_mm"] = lead["lateral_mm"]
        else:
            from railwear.dynamics.simulate import simulate

            summary = simulate(s).summary()
            if summary.get("derailed"):
                raise RuntimeError("the simulation derailed or diverged; not used")
            flat = flatten_summary(summary)
            out = {k: flat[k] for k in ("wear_inner_tread_N", "wear_outer_tread_N",
                                        "wear_outer_flange_N", "wear_number_N",
                                        "max_Y_over_Q", "max_sum_Y_2m_kN")}
            lead = summary["leading_wheelset"]
            out["leading_attack_outward_mrad"] = lead["mean_attack_outward_mrad"]
            out["leading_lateral_mm"] = lead["mean_lateral_mm"]
        _shares(out)
        return out


# --------------------------------------------------------------------------- planning
def _target_cases(spec: CalibrationSpec, t: Target, scenario_extra: dict[str, Any]
                  ) -> list[dict[str, Any]]:
    base = {**spec.scenario, **scenario_extra, **t.case}
    if t.kind == "response":
        return [base]
    xs = np.round(np.linspace(t.range[0], t.range[1], t.points), 12)
    return [{**base, t.variable: float(x)} for x in xs]


def _full_scenario(d: dict[str, Any]) -> dict[str, Any]:
    from railwear.scenario import Scenario

    return Scenario.from_dict(d).to_dict() | {"vehicle": "<calibrated>"}


def _entries(spec: CalibrationSpec, stage: str, sets: list[dict[str, float]],
             targets: list[Target], model: str, scenario_extra: dict[str, Any] | None = None
             ) -> list[dict[str, Any]]:
    ev = CalibrationEvaluator()
    out = []
    for k, values in enumerate(sets):
        for t in targets:
            for c in _target_cases(spec, t, scenario_extra or {}):
                scen = _full_scenario(c)
                scen.pop("vehicle")
                case = {"parameters": {p: float(v) for p, v in values.items()},
                        "scenario": scen, "model": model, "vehicle_file": spec.vehicle_file,
                        "vehicle_sha256": spec.vehicle_sha256}
                # the other input files by content (profiles, track, irregularities)
                inputs = {k: v for k, v in _inputs_of(scen).items() if k != "vehicle"}
                out.append({"key": case_key(case, ev.identity(), inputs), "role": stage,
                            "set": k, "target": t.name, "case": case})
    return out


def _inputs_of(scen: dict[str, Any]) -> dict[str, Any]:
    from railwear.scenario import Scenario

    return Scenario.from_dict(scen).input_hashes()


def _response_of(t: Target, rows: list[dict[str, Any]]) -> float:
    """A target's model value from its finished cases (NaN if one failed)."""
    if any(r is None or r["status"] != "done" for r in rows):
        return math.nan
    if t.kind == "response":
        return float(rows[0]["responses"][t.response])
    xs = np.array([r["case"]["scenario"][t.variable] for r in rows])
    ys = np.array([r["responses"][t.response] for r in rows])
    i = int(np.argmin(ys))
    if 0 < i < len(xs) - 1:
        a, b, c = np.polyfit(xs[i - 1:i + 2], ys[i - 1:i + 2], 2)
        if a > 0:
            return float(np.clip(-b / (2 * a), xs[i - 1], xs[i + 1]))
    return float(xs[i])


def misfit(values: dict[str, Any], targets: list[Target]) -> Any:
    """Weighted RMS relative error of ``targets`` (module docstring):
    J = sqrt(sum w_i ((m_i - t_i) / t_i)^2 / sum w_i), for model values given as numbers or as
    arrays of equal shape (the surrogate's predictions); NaN where one is missing."""
    num = 0.0
    den = 0.0
    for t in targets:
        m = values.get(t.name, math.nan)
        num = num + t.weight * ((np.asarray(m, float) - t.value) / t.value) ** 2
        den += t.weight
    out = np.sqrt(num / den)
    return float(out) if np.ndim(out) == 0 else out


def _friction_parameter(path: str) -> bool:
    """True for a friction coefficient (the steady model with released friction ignores it)."""
    return "friction_coefficient" in path and not path.startswith("contact.")


# --------------------------------------------------------------------------- the run
def _sweep(store: CaseStore, entries: list[dict[str, Any]], workers: int | None, run_id: str,
           out: Path, progress: bool, label: str) -> dict[str, Any]:
    from railwear.study.pipeline import sweep
    from railwear.study.records import PlannedCase

    if progress:
        print(f"calibrate: {label}: {len(entries)} cases", file=sys.stderr)
    runner = make_runner(CalibrationEvaluator(), workers=workers)
    planned = [PlannedCase(key=e["key"], role=e["role"], level="", factor={}, values={},
                           name=str(e.get("target", "")), case=e["case"],
                           inputs=e.get("inputs") or {}) for e in entries]
    return sweep(store, planned, runner, run_id, out, progress=progress)


def _values_by_set(spec: CalibrationSpec, store: CaseStore, entries: list[dict[str, Any]],
                   targets: list[Target]) -> dict[int, dict[str, float]]:
    rows = store.rows(e["key"] for e in entries)
    out: dict[int, dict[str, float]] = {}
    for k in sorted({e["set"] for e in entries}):
        vals = {}
        for t in targets:
            keys = [e["key"] for e in entries if e["set"] == k and e["target"] == t.name]
            vals[t.name] = _response_of(t, [rows.get(key) for key in keys])
        out[k] = vals
    return out


class _Misfit:
    """The misfit predicted by the fit targets' Kriging models (``predict(x)``, x physical)."""

    def __init__(self, models: dict[str, Any], targets: list[Target]):
        self.models = models
        self.targets = targets

    def predict(self, x: np.ndarray) -> np.ndarray:
        x = np.atleast_2d(x)
        return misfit({t.name: self.models[t.name].predict(x) for t in self.targets},
                      self.targets)


#: (parameter set, its target values) of every evaluated set, the base set first.
_Evaluated = list[tuple[dict[str, float], dict[str, float]]]


@dataclass
class _Run:
    """One run of a calibration in its case store: :meth:`stage` plans, computes and reads
    back the cases of a stage; ``plan`` collects every stage's cases (``plan.json``)."""

    spec: CalibrationSpec
    store: CaseStore
    out: Path
    run_id: str
    workers: int | None
    progress: bool
    plan: list[dict[str, Any]] = field(default_factory=list)

    def stage(self, stage: str, sets: list[dict[str, float]], targets: list[Target],
              model: str, extra: dict[str, Any] | None = None) -> dict[int, dict[str, float]]:
        """Plan the cases of ``sets`` x ``targets``, compute the missing ones, and return
        every set's target values."""
        ent = _entries(self.spec, stage, sets, targets, model, extra)
        self.plan.extend(ent)
        write_plan(self.out, self.plan)
        _sweep(self.store, ent, self.workers, self.run_id, self.out, self.progress, stage)
        return _values_by_set(self.spec, self.store, ent, targets)


def _screen(run: _Run, base: dict[str, float]
            ) -> tuple[list[dict[str, float]], dict[int, dict[str, float]], list[Parameter],
                       dict[str, Any]]:
    """Stage 1: the base set and each parameter alone at its bounds with the screen model.
    Returns the sets, their fit-target values, the kept parameters and the stage's record."""
    spec = run.spec
    fit = spec.fit_targets
    sets = [dict(base)]
    for p in spec.parameters:
        for v in (p.lo, p.hi):
            sets.append({**base, p.path: v})
    t0 = time.perf_counter()
    vals = run.stage("screen", sets, fit, spec.screen_model)
    screen = []
    kept = []
    for i, p in enumerate(spec.parameters):
        lo_v, hi_v = vals[1 + 2 * i], vals[2 + 2 * i]
        effect = {t.name: abs(hi_v[t.name] - lo_v[t.name]) / abs(t.value) for t in fit}
        worst = max(effect.values())
        keep = bool(worst >= spec.keep_threshold)
        screen.append({"parameter": p.path, "lo": p.lo, "hi": p.hi,
                       "misfit_lo": misfit(lo_v, fit), "misfit_hi": misfit(hi_v, fit),
                       "largest_effect_rel": worst, "effect_rel": effect, "kept": keep})
        if keep:
            kept.append(p)
    record = {"parameters": screen, "base_misfit": misfit(vals[0], fit),
              "base_values": vals[0], "wall_s": time.perf_counter() - t0}
    return sets, vals, kept, record


def _screened_sets(run: _Run, base: dict[str, float], sets: list[dict[str, float]],
                   vals: dict[int, dict[str, float]], kept: list[Parameter]) -> _Evaluated:
    """The evaluated sets the exploration starts from: the base set and, when the screen used
    the exploration model, the kept parameters' screen sets; with another screen model, the
    base set evaluated again with the exploration model."""
    spec = run.spec
    if spec.screen_model != spec.model:
        # the base set with the exploration model (the screen's values are of another)
        return [(sets[0], run.stage("base set", [dict(base)], spec.fit_targets, spec.model)[0])]
    evaluated = [(sets[0], vals[0])]
    for i, p in enumerate(spec.parameters):
        if p in kept:
            evaluated += [(sets[1 + 2 * i], vals[1 + 2 * i]), (sets[2 + 2 * i], vals[2 + 2 * i])]
    return evaluated


def _hold_blind(spec: CalibrationSpec, base: dict[str, float], kept: list[Parameter],
                evaluated: _Evaluated) -> tuple[list[Parameter], _Evaluated, list[str]]:
    """With the steady model, the kept friction coefficients (it cannot see them) held at their
    base values: the kept parameters, the evaluated sets without those moving them, notes."""
    blind = ([p for p in kept if _friction_parameter(p.path)] if spec.model == "steady"
             else [])
    if not blind:
        return kept, evaluated, []
    # a value the model cannot see would be set by chance: hold it at its base
    kept = [p for p in kept if p not in blind]
    evaluated = [(s_, v) for s_, v in evaluated
                 if all(s_[p.path] == base[p.path] for p in blind)]
    note = ("kept by the screen but held at the base value: "
            f"{', '.join(p.path for p in blind)} (the steady model releases "
            "the friction elements and cannot see it; calibrate it with "
            "model = 'simulation')")
    return kept, evaluated, [note]


def _model_bounds(kept: list[Parameter]) -> tuple[np.ndarray, np.ndarray]:
    """The kept parameters' bounds in their model coordinates (log for a 'log' scale)."""
    return (np.array([p.to_model(p.lo) for p in kept]),
            np.array([p.to_model(p.hi) for p in kept]))


def _physical(row: np.ndarray, kept: list[Parameter], base: dict[str, float]
              ) -> dict[str, float]:
    """A parameter set from the kept parameters' model coordinates ``row``, the others at base."""
    return {**base, **{p.path: float(np.round(p.from_model(v), 12))
                       for p, v in zip(kept, row, strict=True)}}


def _sample(run: _Run, base: dict[str, float], kept: list[Parameter],
            evaluated: _Evaluated) -> dict[str, Any]:
    """Stage 2: the seeded Latin hypercube over the kept parameters (in their model
    coordinates), evaluated and appended to ``evaluated``; returns the stage's record."""
    spec = run.spec
    lo, hi = _model_bounds(kept)
    u = scale(latin_hypercube(spec.n_samples, len(kept), spec.seed), lo, hi)
    sets = [_physical(row, kept, base) for row in u]
    t0 = time.perf_counter()
    sv = run.stage("sample", sets, spec.fit_targets, spec.model)
    evaluated += [(sets[k], sv[k]) for k in range(len(sets))]
    return {"n": len(sets), "wall_s": time.perf_counter() - t0}


def _fit_kriging(spec: CalibrationSpec, kept: list[Parameter], evaluated: _Evaluated
                 ) -> dict[str, Any]:
    """A Kriging model of every fit target over the kept parameters, from the evaluated sets
    whose fit targets are all finite (duplicates dropped)."""
    from railwear.study.surrogate import KrigingModel

    fit = spec.fit_targets
    lo, hi = _model_bounds(kept)
    good = [(s_, v) for s_, v in evaluated if all(math.isfinite(v[t.name]) for t in fit)]
    X = np.array([[p.to_model(s_[p.path]) for p in kept] for s_, _ in good])
    _, idx = np.unique(np.round((X - lo) / (hi - lo), 9), axis=0, return_index=True)
    X = X[np.sort(idx)]
    good = [good[i] for i in np.sort(idx)]
    return {t.name: KrigingModel.fit(t.name, X, np.array([v[t.name] for _, v in good]), lo, hi,
                                     seed=spec.seed)
            for t in fit}


def _optimise(run: _Run, base: dict[str, float], kept: list[Parameter],
              evaluated: _Evaluated) -> list[dict[str, Any]]:
    """Stage 3: ``spec.infill`` rounds of Kriging fit, PSO on the predicted misfit and
    evaluation of the predicted optimum (appended to ``evaluated``); returns the rounds' log."""
    from railwear.study import optimise as opt

    spec = run.spec
    fit = spec.fit_targets
    lo, hi = _model_bounds(kept)
    infill_log = []
    for it in range(spec.infill):
        models = _fit_kriging(spec, kept, evaluated)
        problem = opt.SurrogateProblem(_Misfit(models, fit), [], lo, hi)
        bf = {1: 1001, 2: 201, 3: 41}.get(len(kept), 2)
        r = opt.optimum(problem, pop_size=spec.pop_size, n_gen=spec.n_gen,
                        seed=spec.seed + it, swarms=2, bruteforce_points=bf)
        cand = _physical(np.asarray(r["x"], float), kept, base)
        cv = run.stage(f"infill {it + 1}", [cand], fit, spec.model)[0]
        evaluated.append((cand, cv))
        infill_log.append({"parameters": cand, "predicted_misfit": float(r["f"]),
                           "misfit": misfit(cv, fit),
                           "loo_rmse_rel": {t.name: models[t.name].loo_rmse()
                                            / abs(t.value) for t in fit}})
    return infill_log


def _best(evaluated: _Evaluated, fit: list[Target]
          ) -> tuple[float, dict[str, float], dict[str, float]]:
    """The evaluated set with the lowest finite misfit: (misfit, set, its target values)."""
    scored = [(misfit(v, fit), s_, v) for s_, v in evaluated]
    scored = [x for x in scored if math.isfinite(x[0])]
    if not scored:
        raise InputError("calibration: every evaluated parameter set failed; see "
                         "'railwear study status' of the folder for the errors")
    return min(scored, key=lambda z: z[0])


def _confirm(run: _Run, best: dict[str, float], base: dict[str, float]
             ) -> tuple[dict[int, dict[str, float]], dict[int, dict[str, float]], dict[str, Any]]:
    """Stage 4: every target for the final set (0) and the base set (1) with the confirm model,
    the held-out ones also with the exploration model; returns both and the stage's record."""
    spec = run.spec
    t0 = time.perf_counter()
    conf = run.stage("confirm", [best, dict(base)], spec.targets, spec.confirm_model,
                     spec.confirm_scenario)
    hold = (run.stage("hold-out", [best, dict(base)], spec.holdout_targets, spec.model)
            if spec.holdout_targets else {0: {}, 1: {}})
    return conf, hold, {"wall_s": time.perf_counter() - t0}


def _fit_table(spec: CalibrationSpec, best_vals: dict[str, float], base_vals: dict[str, float],
               conf: dict[int, dict[str, float]], hold: dict[int, dict[str, float]]
               ) -> list[dict[str, Any]]:
    """One row per target: its value, the model's values and relative errors for the final and
    the base set (fit targets from the exploration, held-out ones from the hold-out stage), and
    the confirm model's."""
    table = []
    for t in spec.targets:
        row = {"target": t.name, "role": t.role, "response": t.response, "value": t.value,
               "source": t.source}
        for label, k in (("calibrated", 0), ("base", 1)):
            if t.role == "fit":
                m_ = best_vals[t.name] if label == "calibrated" else base_vals[t.name]
            else:
                m_ = hold[k].get(t.name, math.nan)
            row[f"{spec.model}_{label}"] = m_
            row[f"{spec.model}_{label}_error_rel"] = (m_ - t.value) / t.value
            c_ = conf[k][t.name]
            row[f"{spec.confirm_model}_confirm_{label}"] = c_
            row[f"{spec.confirm_model}_confirm_{label}_error_rel"] = (c_ - t.value) / t.value
        table.append(row)
    return table


def _write_calibrated_file(spec: CalibrationSpec, out: Path, best: dict[str, float],
                           base: dict[str, float]) -> None:
    """``<name>.toml``: the base vehicle file with the final set's changed values, each marked
    ``calibrated = "<calibration file>, <date>"``."""
    from railwear.vehicle.parameters import override_parameter_text

    stamp = f"{Path(spec.path).name}, {time.strftime('%Y-%m-%d', time.gmtime())}"
    text = override_parameter_text(Path(spec.vehicle_file).read_text(),
                                   {p: v for p, v in best.items() if v != base[p]},
                                   calibrated=stamp, meta_name=spec.name,
                                   inherited=_inherited(spec.vehicle_file))
    text = _anchored(text, spec.vehicle_file)
    atomic_write_text(out / f"{spec.name}.toml", text)


def _write_results(out: Path, summary: dict[str, Any], table: list[dict[str, Any]]) -> None:
    """``calibration.json`` and ``fit_table.csv``."""
    atomic_write_text(out / "calibration.json", json.dumps(_plain(summary), indent=1))
    atomic_write_text(out / "fit_table.csv", _csv(table))


def run_calibration(spec: CalibrationSpec, out_dir: str | Path, *, workers: int | None = None,
                    progress: bool = True, command: str = "") -> dict[str, Any]:
    """Run or resume the calibration of ``spec`` in ``out_dir`` (module docstring); returns
    the content of ``calibration.json``."""
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InputError(f"--out: {str(out)!r} exists and is not a folder")
    t_start = time.perf_counter()
    fit = spec.fit_targets
    base = {p.path: p.base for p in spec.parameters}
    check_parameter_sets(spec, base)
    out.mkdir(parents=True, exist_ok=True)
    stages: dict[str, Any] = {}
    with CaseStore(out, lock=True) as store:
        run = _Run(spec, store, out, store.start_run(command), workers, progress)
        sets, vals, kept, stages["screen"] = _screen(run, base)
        evaluated = _screened_sets(run, base, sets, vals, kept)
        kept, evaluated, notes = _hold_blind(spec, base, kept, evaluated)
        if kept:
            stages["sample"] = _sample(run, base, kept, evaluated)
            stages["optimise"] = _optimise(run, base, kept, evaluated)
        best_mis, best, best_vals = _best(evaluated, fit)
        conf, hold, stages["confirm"] = _confirm(run, best, base)
        runs = store.status_of(e["key"] for e in run.plan)
        rows = store.rows(e["key"] for e in run.plan)
    model_wall = sum(r["wall_s"] or 0.0 for r in rows.values())
    table = _fit_table(spec, best_vals, evaluated[0][1], conf, hold)
    _write_calibrated_file(spec, out, best, base)
    summary = {
        "name": spec.name, "calibration_file": spec.path, "quick": spec.quick,
        "model": spec.model, "confirm_model": spec.confirm_model,
        "vehicle_file": spec.vehicle_file, "vehicle_sha256": spec.vehicle_sha256,
        "parameters": [dataclasses.asdict(p) | {"kept": p in kept,
                                                "calibrated": best[p.path]}
                       for p in spec.parameters],
        "screen_kept": [p["parameter"] for p in stages["screen"]["parameters"] if p["kept"]],
        "misfit_fit": {"calibrated": best_mis, "base": misfit(evaluated[0][1], fit),
                       "confirm_calibrated": misfit(conf[0], fit),
                       "confirm_base": misfit(conf[1], fit)},
        "misfit_holdout_confirm": {"calibrated": misfit(conf[0], spec.holdout_targets)
                                   if spec.holdout_targets else None,
                                   "base": misfit(conf[1], spec.holdout_targets)
                                   if spec.holdout_targets else None},
        "fit_table": table, "stages": stages, "notes": notes,
        "cases": runs, "model_wall_s": model_wall,
        "wall_s": time.perf_counter() - t_start, "finished_utc": utc_now(),
        "calibrated_file": str(out / f"{spec.name}.toml"),
        "provenance": provenance({"calibration": spec.path, "sha": spec.vehicle_sha256},
                                 seed=spec.seed, parameter_set=spec.name),
    }
    _write_results(out, summary, table)
    return summary


def _plain(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_plain(v) for v in obj]
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, np.floating | np.integer):
        return _plain(obj.item())
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def _csv(rows: list[dict[str, Any]]) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(rows[0]))
    w.writeheader()
    for r in rows:
        w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
    return buf.getvalue()
