"""Study file validation: the examples load, malformed files get clear messages."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest

from railwear.errors import InputError
from railwear.study.pipeline import build_plan
from railwear.study.problems import BUILTIN_STUDIES, builtin_study
from railwear.study.studyfile import load_study, loads_study

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"

MINIMAL = """
[study]
name = "t"
evaluator = "branin"
[variables.superelevation_m]
min = 0.040
max = 0.120
levels = 3
[variables.gauge_m]
min = 1.440
max = 1.460
levels = 3
[optimisation]
line_points = 5
swarms = 2
n_gen = 30
bruteforce_points_2d = 201
"""


def test_paper_study_sizes_match_the_study():
    """21 x 21 for both inclinations + the 8 Table 2 points + the 2 Table 3 cases."""
    spec = load_study(EXAMPLES / "paper_375m.toml")
    plan = build_plan(spec)
    roles = [e.role for e in plan]
    assert roles.count("sample") == 2 * 21 * 21
    assert roles.count("validation") == 8
    assert roles.count("comparison") == 2
    s = [e.values["superelevation_m"] for e in plan if e.role == "sample"]
    g = [e.values["gauge_m"] for e in plan if e.role == "sample"]
    # exact bounds of the study's design space, 4 mm and 1 mm steps
    assert min(s) == 0.040 and max(s) == 0.120
    assert min(g) == 1.440 and max(g) == 1.460
    assert sorted({round(x, 6) for x in s})[:3] == [0.040, 0.044, 0.048]
    assert spec.factors == {"rail_inclination": ["1:40", "1:20"]}
    # the sum-Y limit is taken from each case's response, not hard-coded
    c = [c for c in spec.constraints if c.response == "max_sum_Y_2m_kN"][0]
    assert c.max is None and c.max_from == "sum_Y_limit_kN"


def test_paper_quick_is_5x5_on_a_200m_curve():
    spec = load_study(EXAMPLES / "paper_375m.toml", quick=True)
    plan = build_plan(spec)
    assert [e.role for e in plan].count("sample") == 2 * 5 * 5
    assert spec.scenario["curve_length_m"] == 200.0
    assert all(e.case["curve_length_m"] == 200.0 for e in plan)


def test_builtin_studies_equal_the_examples():
    for name, fname in (("branin", "branin.toml"),
                        ("branin-constrained", "branin_constrained.toml")):
        assert tomllib.loads(BUILTIN_STUDIES[name]) == tomllib.loads(
            (EXAMPLES / fname).read_text())
        builtin_study(name)  # validates


def test_case_keys_depend_on_scenario_and_evaluator():
    a = build_plan(loads_study(MINIMAL))
    b = build_plan(loads_study(MINIMAL.replace("[study]", "[scenario]\nspeed_kmh = 40.0\n[study]")))
    assert len({e.key for e in a}) == 9
    assert not {e.key for e in a} & {e.key for e in b}
    c = build_plan(loads_study(MINIMAL + "[evaluator]\nfactor_offset_N = { x = 1.0 }\n"))
    assert not {e.key for e in a} & {e.key for e in c}
    # same study twice: same keys (deterministic)
    assert [e.key for e in a] == [e.key for e in build_plan(loads_study(MINIMAL))]


@pytest.mark.parametrize("edit, message", [
    (lambda t: t + "[bogus]\nx = 1\n",
     "bogus: unknown key at the top of the study file; valid keys are study, evaluator"),
    (lambda t: t.replace("levels = 3\n[variables.gauge_m]", "levels = 3\nstep = 1\n"
                                                             "[variables.gauge_m]"),
     "variables.superelevation_m.step: unknown key; valid keys are min, max, levels, label"),
    (lambda t: t.replace("min = 1.440\nmax = 1.460", "min = 1.460\nmax = 1.440"),
     "variables.gauge_m: min 1.46 must be below max 1.44"),
    (lambda t: t + "[responses]\nnames = [\"wear_number_N\", \"max_Y_over_Q\"]\n",
     "responses.names: unknown response 'max_Y_over_Q' for the 'branin' evaluator; valid "
     "responses are wear_number_N"),
    (lambda t: t + "[scenario]\nradius = 300.0\n",
     "scenario.radius: unknown scenario key; valid keys are radius_m"),
    (lambda t: t + "[variables.cant_mm]\nmin = 1\nmax = 2\n",
     "variables.cant_mm: not a scenario field"),
    (lambda t: t + "[sampling]\nplan = \"sobol\"\n",
     "sampling.plan: 'sobol' is not one of 'grid', 'uniform', 'lhs', 'list'"),
    (lambda t: t + "[sampling]\nplan = \"lhs\"\n",
     "sampling.n: the lhs plan needs the number of points n"),
    (lambda t: t + "[[constraints]]\nresponse = \"max_Y_over_Q\"\nmax = 0.8\n",
     "constraints[0].response: unknown response 'max_Y_over_Q'"),
    (lambda t: t + "[[constraints]]\nresponse = \"wear_number_N\"\nmax_from = \"limit_kN\"\n",
     "constraints[0].max_from: unknown response 'limit_kN'"),
    (lambda t: t + "[[validation]]\ncase = { superelevation_m = 0.2, gauge_m = 1.45 }\n",
     "validation[0].case.superelevation_m: 0.2 is outside the allowed range [0.04, 0.12]"),
    (lambda t: t + "[study2]\n", "study2: unknown key at the top of the study file"),
    (lambda t: t.replace('evaluator = "branin"', 'evaluator = "simpack"'),
     "study.evaluator: 'simpack' is not one of 'branin', 'branin-constrained', 'simulation', "
     "'csv'"),
    (lambda t: t.replace("levels = 3\n[variables.gauge_m]", "\n[variables.gauge_m]"),
     "variables.superelevation_m.levels: required by the grid plan"),
    (lambda t: t + "[surrogate]\neval_noise = \"yes\"\n",
     "surrogate.eval_noise: expected true or false, got 'yes'"),
    (lambda t: t + "[evaluator]\ndelay = 1\n",
     "evaluator.delay: unknown option for evaluator 'branin'"),
])
def test_malformed_study_files_get_clear_errors(edit, message):
    with pytest.raises(InputError) as exc:
        loads_study(edit(MINIMAL))
    assert message in str(exc.value)


def test_impossible_layout_in_design_space_is_rejected():
    """A corner of the design space that Scenario rejects (cant ramp too steep) is an error
    before any case runs."""
    text = MINIMAL + "[scenario]\ntransition_length_m = 20.0\n"
    with pytest.raises(InputError, match="transition_length_m: 20 m is too short"):
        loads_study(text)


def test_missing_study_file():
    with pytest.raises(InputError, match="study file: 'nope.toml' not found"):
        load_study("nope.toml")


def test_quick_table_must_be_a_partial_study():
    with pytest.raises(InputError, match="quick.size: unknown key"):
        loads_study(MINIMAL + "[quick]\nsize = 3\n", quick=True)


def test_published_values_only_for_their_own_curve(tmp_path):
    """Issue 22: the paper's study file declares the curve its Table 2 and Table 3 values were
    published for (375 m, 51 km/h); a copy for a 600 m curve at 70 km/h keeps its validation
    and comparison cases but leaves their reference values out, and says so in their source."""
    text = (EXAMPLES / "paper_375m.toml").read_text()
    spec = load_study(EXAMPLES / "paper_375m.toml")
    assert spec.comparison[0]["reference"]["wear_number_N"] == 128.0
    mine = tmp_path / "mine.toml"
    mine.write_text(text.replace("radius_m = 375.0\nspeed_kmh = 51.0",
                                 "radius_m = 600.0\nspeed_kmh = 70.0"))
    other = load_study(mine)
    assert other.scenario["radius_m"] == 600.0
    assert len(other.comparison) == 2 and len(other.validation) == 8
    assert all(c["reference"] == {} for c in other.comparison + other.validation)
    assert all(v["surrogate_reference"] == {} for v in other.validation)
    assert "left out: published for radius_m 375, speed_kmh 51" in other.comparison[0]["source"]
    assert "radius_m 600, speed_kmh 70" in other.comparison[0]["source"]
