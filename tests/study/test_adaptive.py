"""Adaptive sampling: the infill criteria against their formulas and limit cases, and the whole
loop on the analytic Branin problem (known minimum) through the study chain."""

from __future__ import annotations

import math

import numpy as np
import pytest

from railwear.study.adaptive import (
    AdaptiveSettings,
    expected_improvement,
    infill_points,
    probability_feasible,
    start_points,
    stop_reason,
)
from railwear.study.surrogate import KrigingModel


def test_expected_improvement_formula_and_limits():
    """EI = (f_min - mu) Phi(z) + s phi(z) [Jones1998], with s the standard deviation (the old
    SMT bug used the variance): at mu = f_min, EI = s phi(0) = 0.39894 s; for s -> 0 it is
    max(f_min - mu, 0); it grows with s; it is never negative."""
    s = np.array([0.5, 2.0])
    ei = expected_improvement(np.array([1.0, 1.0]), s, 1.0)
    np.testing.assert_allclose(ei, s / math.sqrt(2 * math.pi), rtol=1e-12)
    np.testing.assert_allclose(expected_improvement(np.array([0.2, 3.0]), np.zeros(2), 1.0),
                               [0.8, 0.0], rtol=0, atol=0)
    mu = np.linspace(-3, 3, 61)
    for a, b in ((0.1, 0.2), (0.2, 1.0)):
        assert np.all(expected_improvement(mu, np.full(61, b), 0.0)
                      >= expected_improvement(mu, np.full(61, a), 0.0))
    assert np.all(expected_improvement(mu, np.full(61, 0.3), 0.0) >= 0.0)
    # a hand value: mu = 0, s = 1, f_min = 1: z = 1, EI = Phi(1) + phi(1) = 0.841345 + 0.241971
    assert expected_improvement(np.array([0.0]), np.array([1.0]), 1.0)[0] == pytest.approx(
        1.083316, abs=1e-6)


class _Exact:
    """A model with a known mean and RMSE (for the probability of feasibility)."""

    def __init__(self, mean, sd):
        self.mean, self.sd = mean, sd

    def predict(self, x):
        return np.full(len(x), self.mean)

    def mse(self, x):
        return np.full(len(x), self.sd ** 2)


def test_probability_of_feasibility():
    x = np.zeros((3, 2))
    assert probability_feasible(x, [])[0] == 1.0
    p = probability_feasible(x, [(_Exact(0.8, 0.1), 0.8)])
    np.testing.assert_allclose(p, 0.5)
    p = probability_feasible(x, [(_Exact(0.6, 0.1), 0.8), (_Exact(10.0, 1.0), 11.0)])
    np.testing.assert_allclose(p, 0.9772498680518208 * 0.8413447460685429, rtol=1e-12)
    assert probability_feasible(x, [(_Exact(0.9, 0.0), 0.8)])[0] == 0.0  # certain violation


def _branin(x):
    x1 = -5.0 + 15.0 * x[:, 0]
    x2 = 15.0 * x[:, 1]
    b, c, t = 5.1 / (4 * math.pi ** 2), 5 / math.pi, 1 / (8 * math.pi)
    return (x2 - b * x1 ** 2 + c * x1 - 6) ** 2 + 10 * (1 - t) * np.cos(x1) + 10


LO, HI = np.zeros(2), np.ones(2)


def _fit(x):
    return KrigingModel.fit("f", x, _branin(x), LO, HI, n_start=2, seed=41)


def test_start_points_are_seeded_and_space_filling():
    s = AdaptiveSettings(n_start=10, seed=3)
    a, b = start_points(LO, HI, s), start_points(LO, HI, s)
    np.testing.assert_array_equal(a, b)
    assert a.shape == (10, 2) and np.all((a >= 0) & (a <= 1))
    # a Latin hypercube: one point per row and column stratum
    for j in range(2):
        assert sorted(np.floor(a[:, j] * 10).astype(int)) == list(range(10))
    assert not np.array_equal(a, start_points(LO, HI, AdaptiveSettings(n_start=10, seed=4)))


def test_infill_keeps_its_distance_and_is_deterministic():
    s = AdaptiveSettings(n_start=10, batch=4, seed=2, candidates=1024, min_distance=0.05)
    x = start_points(LO, HI, s)
    m = _fit(x)
    p1, info1 = infill_points(m, [], [], LO, HI, x, m.y, s, iteration=0)
    p2, _ = infill_points(m, [], [], LO, HI, x, m.y, s, iteration=0)
    np.testing.assert_array_equal(p1, p2)
    assert p1.shape == (4, 2) and info1["by"] == ["ei", "ei", "error", "error"]
    pts = np.vstack([x, p1])
    dist = np.max(np.abs(pts[:, None, :] - pts[None, :, :]), axis=2) + np.eye(len(pts))
    assert dist.min() >= 0.05 - 1e-12


def test_error_infill_lowers_the_largest_error_and_ei_finds_a_minimum():
    """Max-error infill: after 12 batches the largest predicted RMSE over the box has fallen
    below half; EI infill: within 30 points the best Branin value is within 2 % of the known
    minimum 0.397887 (one of its three minima; the issue's tolerance), where a 30-point Latin
    hypercube of the same seed gets no closer than 3.4 times the minimum."""
    s_err = AdaptiveSettings(n_start=8, batch=2, criterion="error", seed=1, candidates=1024)
    x = start_points(LO, HI, s_err)
    grid = np.column_stack([a.ravel() for a in np.meshgrid(np.linspace(0, 1, 41),
                                                            np.linspace(0, 1, 41))])
    before = float(np.sqrt(_fit(x).mse(grid)).max())
    for it in range(12):
        m = _fit(x)
        p, _ = infill_points(m, [], [], LO, HI, x, m.y, s_err, it)
        x = np.vstack([x, p])
    after = float(np.sqrt(_fit(x).mse(grid)).max())
    assert after < 0.5 * before
    s_ei = AdaptiveSettings(n_start=8, batch=2, criterion="ei", seed=1, candidates=2048)
    x = start_points(LO, HI, s_ei)
    for it in range(11):
        m = _fit(x)
        p, _ = infill_points(m, [], [], LO, HI, x, m.y, s_ei, it)
        x = np.vstack([x, p])
    assert _branin(x).min() == pytest.approx(0.397887, rel=2e-2)
    lhs = start_points(LO, HI, AdaptiveSettings(n_start=30, seed=1))
    assert _branin(lhs).min() > 3.0 * 0.397887


def test_stop_reasons():
    s = AdaptiveSettings(n_start=8, max_points=20, stop_loo_rel=10.0, stop_ei_rel=0.5)
    m = _fit(start_points(LO, HI, AdaptiveSettings(n_start=8)))
    assert stop_reason(m, 20, None, s) == "budget"
    assert stop_reason(m, 10, None, s) is None
    assert stop_reason(m, 10, {"max_ei": 0.0, "f_min": 1.0}, s) == "converged"
    tight = AdaptiveSettings(n_start=8, max_points=20, stop_loo_rel=1e-9, stop_ei_rel=0.5)
    assert stop_reason(m, 10, {"max_ei": 0.0, "f_min": 1.0}, tight) is None


# --------------------------------------------------------------------------- the whole chain
ADAPTIVE = """
[study]
name = "adaptive"
evaluator = "branin"
seed = 3
[variables.superelevation_m]
min = 0.040
max = 0.120
[variables.gauge_m]
min = 1.440
max = 1.460
[sampling]
plan = "adaptive"
n_start = 8
batch = 2
max_points = 30
[optimisation]
line_points = 5
swarms = 2
n_gen = 30
bruteforce_points_2d = 201
[pareto]
enabled = false
[[validation]]
case = { superelevation_m = 0.061, gauge_m = 1.451 }
"""


@pytest.fixture(scope="module")
def adaptive_run(tmp_path_factory):
    from railwear.study.pipeline import run_study
    from railwear.study.runners import SerialRunner
    from railwear.study.studyfile import loads_study

    spec = loads_study(ADAPTIVE)
    out = tmp_path_factory.mktemp("adaptive")
    s = run_study(spec, out, runner=SerialRunner(spec.evaluator), progress=False)
    return spec, out, s


def test_adaptive_study_runs_to_its_budget_and_says_so(adaptive_run):
    spec, out, s = adaptive_run
    samp = s["sampling"]
    assert samp["plan"] == "adaptive" and samp["n_start"] == 8
    assert samp["n_simulated"] == {"all": 30}
    assert samp["stop_reason"] == {"all": "budget"}
    assert s["surrogate"]["wear_number_N"]["by_level"]["all"]["n_points"] == 30
    import json

    plan = json.loads((out / "plan.json").read_text())
    names = [e["name"] for e in plan if e["role"] == "sample"]
    assert names[:8] == [""] * 8 and names[8:10] == ["infill 1"] * 2
    assert names[-1] == "infill 11"


def test_adaptive_optimum_is_the_known_minimum(adaptive_run, tmp_path):
    """30 Branin evaluations: the surrogate optimum and the true function there within 2 % of
    the known minimum 0.397887 (the issue's 2 % target, on an analytic problem); a 30-point
    Latin hypercube of the same study misses it by a factor of 2 (measured: surrogate -0.88,
    true 0.82)."""
    from railwear.study.pipeline import run_study
    from railwear.study.runners import SerialRunner
    from railwear.study.studyfile import loads_study

    spec, _, s = adaptive_run

    def true_at(summary, sp):
        o = summary["optimum"]
        return sp.evaluator(dict(superelevation_m=o["superelevation_m"],
                                 gauge_m=o["gauge_m"]))["wear_number_N"]

    assert s["optimum"]["wear_number_N"] == pytest.approx(0.397887, rel=0.02)
    assert true_at(s, spec) == pytest.approx(0.397887, rel=0.02)
    lhs = loads_study(ADAPTIVE.replace('plan = "adaptive"\nn_start = 8\nbatch = 2\n'
                                       'max_points = 30', 'plan = "lhs"\nn = 30'))
    s_lhs = run_study(lhs, tmp_path, runner=SerialRunner(lhs.evaluator), progress=False)
    assert true_at(s_lhs, lhs) > 1.5 * 0.397887


def test_adaptive_resume_computes_nothing_and_gives_the_same_summary(adaptive_run, tmp_path):
    """The batches depend only on finished cases: a rerun in the same folder re-derives them,
    finds every case in the store and writes the same summary (timings and runner aside)."""
    from railwear.study.pipeline import run_study
    from railwear.study.runners import SerialRunner

    spec, out, s = adaptive_run
    s2 = run_study(spec, out, runner=SerialRunner(spec.evaluator), progress=False)
    assert s2["timings_s"]["cases_computed"] == 0
    vol = ("timings_s", "runner")
    assert {k: v for k, v in s2.items() if k not in vol} == {
        k: v for k, v in s.items() if k not in vol}


def test_adaptive_options_are_checked():
    from railwear.errors import InputError
    from railwear.study.studyfile import loads_study

    with pytest.raises(InputError, match=r"sampling\.max_points: 5 is below n_start"):
        loads_study(ADAPTIVE.replace("max_points = 30", "max_points = 5"))
    with pytest.raises(InputError, match=r"sampling\.criterion: 'best' is not one of"):
        loads_study(ADAPTIVE.replace("batch = 2", 'batch = 2\ncriterion = "best"'))
    with pytest.raises(InputError, match=r"sampling\.batch: 0 is outside the allowed range"):
        loads_study(ADAPTIVE.replace("batch = 2", "batch = 0"))
    with pytest.raises(InputError, match=r"sampling\.n_start: only the adaptive plan"):
        loads_study(ADAPTIVE.replace('plan = "adaptive"', 'plan = "lhs"\nn = 9'))
    # and the other way round (issue 21 item 5): the grid's levels and the LHS's n
    with pytest.raises(InputError, match=r"sampling\.n: only the uniform and lhs plans use it "
                                         r"\(plan is 'adaptive'\)"):
        loads_study(ADAPTIVE.replace('plan = "adaptive"', 'plan = "adaptive"\nn = 9'))
    with pytest.raises(InputError, match=r"variables\.superelevation_m\.levels: only the grid "
                                         r"plan uses it \(plan is 'adaptive'\)"):
        loads_study(ADAPTIVE.replace("max = 0.120\n", "max = 0.120\nlevels = 5\n", 1))


def test_crosscheck_against_the_full_grid(adaptive_run, tmp_path):
    """`railwear study crosscheck`: the adaptive study's surrogate (30 points) against an
    11 x 11 grid of the same Branin problem: all 121 grid layouts counted, the grid's best
    layout found exactly, the errors measured (measured: RMS 1.9 %, max 8.8 % of |value|;
    the test holds RMS < 5 % and max < 20 %: Branin varies 300-fold over the box); a grid of
    another scenario (another speed) is refused."""
    from railwear.errors import InputError
    from railwear.study.pipeline import crosscheck, run_study
    from railwear.study.runners import SerialRunner
    from railwear.study.studyfile import loads_study

    _, out, _ = adaptive_run
    grid_text = ADAPTIVE.replace('plan = "adaptive"\nn_start = 8\nbatch = 2\nmax_points = 30',
                                 'plan = "grid"').replace(
        "max = 0.120\n", "max = 0.120\nlevels = 11\n").replace(
        "max = 1.460\n", "max = 1.460\nlevels = 11\n")
    grid = loads_study(grid_text)
    run_study(grid, tmp_path / "grid", runner=SerialRunner(grid.evaluator), progress=False)
    res = crosscheck(out, tmp_path / "grid")
    q = res["by_level"]["all"]["wear_number_N"]
    assert q["n_layouts"] == 121 and q["n_fit_points"] == 30
    ev = grid.evaluator
    ys = [ev(dict(superelevation_m=s, gauge_m=g))["wear_number_N"]
          for s in np.linspace(0.04, 0.12, 11) for g in np.linspace(1.44, 1.46, 11)]
    assert q["best_simulated"]["wear_number_N"] == pytest.approx(min(ys), rel=1e-9)
    assert 0.0 < q["rms_rel_error"] < 0.05 and q["max_abs_rel_error"] < 0.20
    other = loads_study(grid_text.replace("[variables.superelevation_m]",
                                          "[scenario]\nspeed_kmh = 40.0\n"
                                          "[variables.superelevation_m]"))
    run_study(other, tmp_path / "other", runner=SerialRunner(other.evaluator), progress=False)
    with pytest.raises(InputError, match="speed_kmh"):
        crosscheck(out, tmp_path / "other")
    # another evaluator (issue 21 item 1: a single-vehicle study against a mixed-traffic one
    # compared "within 28.67 %"): refused, naming the difference; --force compares and says
    constrained = loads_study(grid_text.replace('evaluator = "branin"',
                                                'evaluator = "branin-constrained"'))
    run_study(constrained, tmp_path / "constrained",
              runner=SerialRunner(constrained.evaluator), progress=False)
    with pytest.raises(InputError, match=r"another problem: it differs in evaluator evaluator"):
        crosscheck(out, tmp_path / "constrained")
    forced = crosscheck(out, tmp_path / "constrained", force=True)
    assert forced["differences"] == ["evaluator evaluator", "evaluator options.axle_load_kN"]
    assert res["differences"] == []
