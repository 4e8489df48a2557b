"""Built-in analytic studies for ``railwear study run --problem NAME``.

The texts are the same as ``examples/branin.toml`` and ``examples/branin_constrained.toml``
(a test holds them together), so that the installed package can run them without the examples.
"""

from __future__ import annotations

from railwear.errors import InputError
from railwear.study.studyfile import StudySpec, loads_study

BRANIN_TOML = r"""
# Analytic test study: the Branin function mapped onto the layout variables.
#   x1 = -5 + 15 (S - 0.040) / 0.080,  x2 = 15 (G - 1.440) / 0.020
# Global minimum 0.397887 at (x1, x2) = (-pi, 12.275), (pi, 2.275), (9.42478, 2.475), i.e.
# (S, G) = (0.049911, 1.456367), (0.083422, 1.443033), (0.116932, 1.443300).
# The factor rail_inclination adds 10 to the wear number at 1:20, so the 1:40 level holds the
# optimum. `railwear study run --problem branin` runs this study (built into railwear).
[study]
name = "branin"
evaluator = "branin"
seed = 1
description = "Branin function on the layout domain (known minima), for tests of the chain"

[evaluator]
superelevation_range_m = [0.040, 0.120]
gauge_range_m = [1.440, 1.460]
factor = "rail_inclination"
factor_offset_N = { "1:40" = 0.0, "1:20" = 10.0 }

[scenario]
radius_m = 375.0
speed_kmh = 51.0

[variables.superelevation_m]
min = 0.040
max = 0.120
levels = 15

[variables.gauge_m]
min = 1.440
max = 1.460
levels = 15

[factors]
rail_inclination = ["1:40", "1:20"]

[responses]
names = ["wear_number_N"]
objective = "wear_number_N"

[sampling]
plan = "grid"

[surrogate]
hyper_opt = "Cobyla"
n_start = 2
map_points = 41

[optimisation]
line_variable = "gauge_m"
variable = "superelevation_m"
line_points = 21
pop_size = 15
n_gen = 20
pop_size_2d = 40
n_gen_2d = 60
swarms = 4
bruteforce_points = 1001
bruteforce_points_2d = 301
region_margin = 0.5
constraint_margin = 0.0
seed = 1

# held-out points (not on the grid)
[[validation]]
case = { superelevation_m = 0.054, gauge_m = 1.458, rail_inclination = "1:40" }
[[validation]]
case = { superelevation_m = 0.083, gauge_m = 1.451, rail_inclination = "1:40" }
[[validation]]
case = { superelevation_m = 0.095, gauge_m = 1.4505, rail_inclination = "1:40" }
[[validation]]
case = { superelevation_m = 0.103, gauge_m = 1.444, rail_inclination = "1:40" }
[[validation]]
case = { superelevation_m = 0.050, gauge_m = 1.457, rail_inclination = "1:20" }
[[validation]]
case = { superelevation_m = 0.063, gauge_m = 1.455, rail_inclination = "1:20" }
[[validation]]
case = { superelevation_m = 0.098, gauge_m = 1.449, rail_inclination = "1:20" }
[[validation]]
case = { superelevation_m = 0.073, gauge_m = 1.4445, rail_inclination = "1:20" }

[[comparison]]
name = "normal"
case = { superelevation_m = 0.080, gauge_m = 1.440, rail_inclination = "1:40" }
[[comparison]]
name = "near optimum"
case = { superelevation_m = 0.0834, gauge_m = 1.4430, rail_inclination = "1:40" }

[quick]
variables.superelevation_m.levels = 11
variables.gauge_m.levels = 11
optimisation.line_points = 11
"""

BRANIN_CONSTRAINED_TOML = r"""
# Constrained analytic test study: Branin on the layout domain with two safety-like constraints
# (railwear.study.evaluators.ConstrainedBraninEvaluator):
#   Y/Q = 0.8 - 0.04 x1 <= 0.8              <=> x1 >= 0
#   sum-Y = L + 3 (5 - x2) <= L = 10 + P0/3  <=> x2 >= 5   (L read from each case's response)
# Known constrained optimum f = 5.844424 at x1 = 9.863244, x2 = 5 (the bound x2 >= 5 active),
# i.e. S = 0.119271 m, G = 1.446667 m. For gauges below 1.446667 m no layout is feasible.
[study]
name = "branin-constrained"
evaluator = "branin-constrained"
seed = 1

[evaluator]
axle_load_kN = 194.7

[variables.superelevation_m]
min = 0.040
max = 0.120
levels = 15

[variables.gauge_m]
min = 1.440
max = 1.460
levels = 15

[responses]
names = ["wear_number_N", "max_Y_over_Q", "max_sum_Y_2m_kN", "sum_Y_limit_kN"]
objective = "wear_number_N"

[sampling]
plan = "grid"

[[constraints]]
response = "max_Y_over_Q"
max = 0.8
label = "Y/Q <= 0.8"

[[constraints]]
response = "max_sum_Y_2m_kN"
max_from = "sum_Y_limit_kN"
label = "sum-Y_2m <= 10 + P0/3 kN"

[optimisation]
line_points = 21
bruteforce_points = 1001
bruteforce_points_2d = 301
region_margin = 0.2
constraint_margin = 0.05

[[validation]]
case = { superelevation_m = 0.054, gauge_m = 1.458 }
[[validation]]
case = { superelevation_m = 0.103, gauge_m = 1.444 }

[quick]
variables.superelevation_m.levels = 11
variables.gauge_m.levels = 11
optimisation.line_points = 11
"""

BUILTIN_STUDIES: dict[str, str] = {
    "branin": BRANIN_TOML,
    "branin-constrained": BRANIN_CONSTRAINED_TOML,
}


def builtin_study(name: str, *, quick: bool = False) -> StudySpec:
    """The built-in study ``name`` (see :data:`BUILTIN_STUDIES`)."""
    if name not in BUILTIN_STUDIES:
        raise InputError(f"--problem: {name!r} is not one of "
                         f"{', '.join(map(repr, BUILTIN_STUDIES))}")
    return loads_study(BUILTIN_STUDIES[name], quick=quick)
