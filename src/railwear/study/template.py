"""A study file for someone else's curve (issue 22 item 4): ``railwear study init``.

:func:`study_template` writes the TOML of a layout study of a curve of radius R at speed V:
the cant range centred on the equilibrium cant S_e = 11.8 V^2 / R [mm] ([Study] eq. 9) and
kept within [0, 160 mm] (the largest applied cant on ballasted standard-gauge track as
commonly quoted from [EN13803], flagged there as to be checked), a gauge range from the nominal
1.435 m to 1.450 m (a starting choice to edit, not a standard's value: the study's 375 m curve
ranged 1.440-1.460 m), the study's wear number and EN 14363
constraints, and no published values: the paper's Table 2 and Table 3 belong to its own curve
(``examples/paper_375m.toml``), a report of another curve shows none. The file loads with
``railwear.study.studyfile.load_study`` (a test) and is meant to be edited.
"""

from __future__ import annotations

from railwear.errors import InputError
from railwear.scenario import EQUILIBRIUM_CANT_CONSTANT, Scenario

#: the largest cant the template's range reaches [m] ([EN13803] as commonly quoted, ballasted
#: standard gauge; docs/references.md flags its EN 13803 values as to be checked)
MAX_CANT_M = 0.160
#: half width of the cant range about the equilibrium cant [m]
CANT_HALF_RANGE_M = 0.040


def equilibrium_cant_m(radius_m: float, speed_kmh: float) -> float:
    """S_e = 11.8 V^2 / R [m] (V km/h, R m; [Study] eq. 9)."""
    return EQUILIBRIUM_CANT_CONSTANT * speed_kmh ** 2 / radius_m / 1000.0


def cant_range_m(radius_m: float, speed_kmh: float) -> tuple[float, float]:
    """The template's cant range [m]: S_e +- 40 mm within [0, 160 mm], at least 40 mm wide."""
    s_e = equilibrium_cant_m(radius_m, speed_kmh)
    lo = max(0.0, s_e - CANT_HALF_RANGE_M)
    hi = min(MAX_CANT_M, s_e + CANT_HALF_RANGE_M)
    if hi - lo < CANT_HALF_RANGE_M:
        lo = max(0.0, hi - CANT_HALF_RANGE_M)
    return round(lo, 3), round(hi, 3)


def study_template(radius_m: float, speed_kmh: float, *, vehicle: str = "sgnss_y25",
                   name: str | None = None) -> str:
    """The study file (module docstring) as TOML text."""
    # the scenario's own checks (radius, speed, vehicle file): one set of ranges
    scenario = Scenario(radius_m=float(radius_m), speed_kmh=float(speed_kmh), vehicle=vehicle)
    scenario.input_hashes()
    radius_m, speed_kmh = scenario.radius_m, scenario.speed_kmh
    s_e = equilibrium_cant_m(radius_m, speed_kmh)
    lo, hi = cant_range_m(radius_m, speed_kmh)
    levels = max(5, int(round((hi - lo) / 0.004)) + 1)
    name = name or f"curve_R{radius_m:g}_V{speed_kmh:g}"
    if not name.replace("_", "").replace("-", "").replace(".", "").isalnum():
        raise InputError(f"name: {name!r} must be letters, digits, '_', '-' or '.'")
    note = "" if lo < s_e < hi else (
        f"\n# NOTE: the equilibrium cant {s_e * 1e3:.1f} mm lies outside [0, 160 mm]: the range "
        "is clipped; consider the speed")
    return f'''# Layout study of a curve of R = {radius_m:g} m at {speed_kmh:g} km/h, written by
# `railwear study init` (railwear.study.template). Equilibrium cant S_e = 11.8 V^2 / R =
# {s_e * 1e3:.1f} mm (study eq. 9); the cant range is S_e +- 40 mm within [0, 160 mm].{note}
# Edit what your curve needs: the vehicle (a bundled one or your file, e.g. one that
# `extends = "sgnss_y25"`), the profiles (S1002 / UIC60E1 or your measured files with
# profile_unit), the ranges and the factors. No published values: add [[validation]] or
# [[comparison]] tables only with references of your own.
#   railwear study run THIS.toml --out DIR --quick    (5 x 5 layouts on a 200 m curve)
#   railwear study run THIS.toml --out DIR            ({levels} x 11 layouts, 1 km of curve)
[study]
name = "{name}"
evaluator = "simulation"
seed = 1
description = "Track layout for minimum wheel wear, {radius_m:g} m curve at {speed_kmh:g} km/h"

[scenario]
radius_m = {radius_m!r}
speed_kmh = {speed_kmh!r}
vehicle = "{vehicle}"
wheel = "S1002"
rail = "UIC60E1"
irregularities = "erri-low"
seed = 1
curve_length_m = 1000.0
friction_coefficient = 0.35
creep = "fastsim"
track = "track_heavy_rail"        # the fast engine (docs/vehicle-track.md 4.4)
wheelset_spin = "dynamic"

[variables.superelevation_m]
min = {lo!r}
max = {hi!r}
levels = {levels}

[variables.gauge_m]
min = 1.435
max = 1.450
levels = 11

[factors]
rail_inclination = ["1:40"]

[responses]
names = ["wear_inner_tread_N", "wear_outer_tread_N", "wear_outer_flange_N", "wear_number_N",
         "max_Y_over_Q", "max_sum_Y_2m_kN", "sum_Y_limit_kN"]
objective = "wear_number_N"

[sampling]
plan = "grid"

[[constraints]]
response = "max_Y_over_Q"
max = 0.8
label = "derailment quotient Y/Q <= 0.8"

[[constraints]]
response = "max_sum_Y_2m_kN"
max_from = "sum_Y_limit_kN"
label = "sum-Y_2m <= 10 + P0/3 kN (EN 14363)"

[surrogate]
eval_noise = true

[optimisation]
line_variable = "gauge_m"
variable = "superelevation_m"
seed = 1

[quick]
scenario = {{ curve_length_m = 200.0, creep = "polach" }}
variables.superelevation_m.levels = 5
variables.gauge_m.levels = 5
'''

