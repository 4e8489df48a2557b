"""Mixed traffic: every layout simulated for every member; the tonnage-weighted wear number;
each member's safety and cant limits; the study file's [[traffic]] checked."""

from __future__ import annotations

import pytest

from railwear.errors import InputError
from railwear.study.evaluators import Evaluator
from railwear.study.studyfile import Constraint, loads_study
from railwear.study.traffic import (
    TrafficEvaluator,
    TrafficMember,
    cant_deficiency_mm,
    expand_constraints,
    weights,
)

MEMBERS = [TrafficMember("laden40", None, 40.0, 3.0),
           TrafficMember("tare51", "sgnss_y25_tare", 51.0, 2.0, 130.0, 100.0)]


class _Inner(Evaluator):
    """A stand-in simulation: wear and safety depend on speed and vehicle (exactly known)."""

    name = "simulation"

    def __call__(self, case, want_history=False):
        v = case["speed_kmh"]
        tare = case.get("vehicle") == "sgnss_y25_tare"
        wear = (100.0 if tare else 300.0) + v + 1000.0 * case["superelevation_m"]
        return {"wear_number_N": wear, "wear_inner_tread_N": 0.4 * wear,
                "wear_outer_tread_N": 0.0, "wear_outer_flange_N": 0.6 * wear,
                "max_Y_over_Q": 0.01 * v, "max_sum_Y_2m_kN": 10.0,
                "sum_Y_limit_kN": 25.0 if tare else 75.0, "rail_wear_number_N": 2 * wear}


def test_weighted_wear_and_per_member_responses():
    ev = TrafficEvaluator(_Inner(), MEMBERS)
    case = {"radius_m": 375.0, "superelevation_m": 0.06, "gauge_m": 1.45}
    out = ev(case)
    w = weights(MEMBERS)
    assert w == {"laden40": 0.6, "tare51": 0.4}
    laden, tare = 300.0 + 40.0 + 60.0, 100.0 + 51.0 + 60.0
    assert out["wear_number_N@laden40"] == laden and out["wear_number_N@tare51"] == tare
    assert out["wear_number_N"] == pytest.approx(0.6 * laden + 0.4 * tare, rel=1e-15)
    assert out["rail_wear_number_N"] == pytest.approx(2 * out["wear_number_N"], rel=1e-15)
    assert out["max_Y_over_Q@tare51"] == pytest.approx(0.51)
    assert out["sum_Y_limit_kN@tare51"] == 25.0
    # study eq. 9: S_eq = 11.8 v^2 / R [mm]; I = S_eq - S
    assert out["cant_deficiency_mm@laden40"] == pytest.approx(11.8 * 1600 / 375 - 60.0)
    assert out["cant_excess_mm@tare51"] == pytest.approx(60.0 - 11.8 * 51 ** 2 / 375)
    assert cant_deficiency_mm(51.0, float("inf"), 0.0) == 0.0
    assert ev.identity()["traffic"][1]["vehicle"] == "sgnss_y25_tare"


def test_constraints_hold_for_each_member_with_its_own_limits():
    cons = expand_constraints([Constraint("max_Y_over_Q", 0.8),
                               Constraint("max_sum_Y_2m_kN", None, "sum_Y_limit_kN")],
                              MEMBERS, Constraint)
    got = {(c.response, c.max, c.max_from) for c in cons}
    assert ("max_Y_over_Q@tare51", 0.8, None) in got
    assert ("max_sum_Y_2m_kN@laden40", None, "sum_Y_limit_kN@laden40") in got
    assert ("cant_deficiency_mm@laden40", 150.0, None) in got  # EN 13803 default [L]
    assert ("cant_excess_mm@tare51", 100.0, None) in got  # the member's own limit
    assert len(cons) == 2 * 2 + 2 * 2


BASE = """
[study]
name = "mixed"
evaluator = "simulation"
[scenario]
curve_length_m = 30.0
creep = "polach"
[variables.superelevation_m]
min = 0.040
max = 0.120
levels = 2
[variables.gauge_m]
min = 1.440
max = 1.460
levels = 2
[responses]
names = ["wear_number_N", "max_Y_over_Q", "max_sum_Y_2m_kN", "sum_Y_limit_kN"]
[[constraints]]
response = "max_Y_over_Q"
max = 0.8
[[constraints]]
response = "max_sum_Y_2m_kN"
max_from = "sum_Y_limit_kN"
[optimisation]
line_points = 3
swarms = 1
n_gen = 10
bruteforce_points_2d = 51
[pareto]
enabled = false
[[traffic]]
name = "laden40"
speed_kmh = 40.0
share = 0.6
[[traffic]]
name = "tare51"
vehicle = "sgnss_y25_tare"
speed_kmh = 51.0
share = 0.4
"""


@pytest.mark.parametrize("edit, message", [
    (lambda t: t.replace('name = "laden40"\n', ""), r"traffic\[0\]\.name: required"),
    (lambda t: t.replace('name = "tare51"', 'name = "laden40"'), "repeated member name"),
    (lambda t: t.replace('name = "tare51"', 'name = "tare@51"'), "without '@'"),
    (lambda t: t.replace("speed_kmh = 51.0", "speed_kmh = 260.0"),
     r"traffic\[1\]\.speed_kmh: 260 is outside the allowed range \[1, 200\]"),
    (lambda t: t.replace("share = 0.4", "share = -1.0"), r"traffic\[1\]\.share"),
    (lambda t: t.replace("share = 0.4", "share = 0.4\nload = 1"), r"traffic\[1\]\.load: unknown"),
    (lambda t: t.replace('vehicle = "sgnss_y25_tare"', 'vehicle = "no_such_wagon"'),
     "no_such_wagon"),
    (lambda t: t.replace('"sum_Y_limit_kN"]', '"sum_Y_limit_kN", '
                         '"equilibrium_superelevation_m"]'), "no meaning over mixed traffic"),
    (lambda t: t.replace('[responses]\n', '[responses]\nobjective = "max_Y_over_Q"\n'),
     "cannot be weighted"),
])
def test_bad_traffic_is_refused_with_the_field_named(edit, message):
    with pytest.raises(InputError, match=message):
        loads_study(edit(BASE))


def test_traffic_needs_the_simulation():
    text = BASE.replace('evaluator = "simulation"', 'evaluator = "branin"').split(
        "[responses]")[0] + "[[traffic]]\nname = \"a\"\nspeed_kmh = 40.0\nshare = 1.0\n"
    with pytest.raises(InputError, match="needs the simulation evaluator"):
        loads_study(text)


def test_mixed_traffic_study_with_the_simulation(tmp_path):
    """4 layouts x 2 members of the Sgnss (laden at 40 km/h, tare at 51 km/h) on a 30 m curve:
    the stored objective is the weighted sum of the members' wear numbers (exactly), the tare
    wagon's sum-Y limit is its own (10 + P0/3 with its 4.7 t axle load), and the summary's
    traffic table holds each member."""
    from railwear.study.pipeline import run_study
    from railwear.study.runners import SerialRunner
    from railwear.study.store import CaseStore

    spec = loads_study(BASE)
    s = run_study(spec, tmp_path, runner=SerialRunner(spec.evaluator), progress=False)
    assert s["n_failed"] == 0
    with CaseStore(tmp_path, readonly=True) as st:
        rows = st.rows()
    for r in rows.values():
        resp = r["responses"]
        assert resp["wear_number_N"] == pytest.approx(
            0.6 * resp["wear_number_N@laden40"] + 0.4 * resp["wear_number_N@tare51"],
            rel=1e-12)
        assert resp["sum_Y_limit_kN@tare51"] == pytest.approx(10.0 + 4743.5 * 9.80665e-3 / 3,
                                                               rel=1e-3)
        assert resp["sum_Y_limit_kN@laden40"] > 70.0
        assert resp["wear_number_N@tare51"] < resp["wear_number_N@laden40"]
    t = {m["member"]: m for m in s["traffic"]}
    assert t["laden40"]["share"] == 0.6 and t["tare51"]["vehicle"] == "sgnss_y25_tare"
    assert t["laden40"]["vehicle"] == "sgnss_y25"
    assert all(m["limits_ok"] for m in s["traffic"])
    assert set(t["tare51"]["limits"]) == {"max_Y_over_Q", "max_sum_Y_2m_kN",
                                          "cant_deficiency_mm", "cant_excess_mm"}


def test_a_members_vehicle_file_is_part_of_every_case_key(tmp_path):
    """Issue 21 item 1: a traffic member's vehicle file is hashed by content, not by its path:
    editing it (the tare mass doubled) gives every case a new key, and the planned cases name
    the changed member's file as stale; the laden member, which runs the study's vehicle, and
    the scenario's own files are listed too."""
    from importlib import resources

    from railwear.study.pipeline import build_plan, stale_entries

    tare = tmp_path / "tare.toml"
    text = (resources.files("railwear") / "data" / "sgnss_y25_tare.toml").read_text()
    tare.write_text(text)
    study = BASE.replace('vehicle = "sgnss_y25_tare"', f'vehicle = "{tare}"')
    plan = build_plan(loads_study(study))
    assert {"vehicle", "vehicle@tare51"} <= set(plan[0].inputs)
    assert "vehicle@laden40" not in plan[0].inputs  # it runs the scenario's vehicle
    assert stale_entries(plan) == []
    edited = text.replace("value = 9500.0", "value = 19000.0", 1)
    assert edited != text
    tare.write_text(edited)
    plan2 = build_plan(loads_study(study))
    assert {e.key for e in plan}.isdisjoint({e.key for e in plan2})
    stale = stale_entries(plan)
    assert len(stale) == len(plan)
    assert all(changed == [f"vehicle@tare51 ({tare})"] for _e, changed in stale)
