"""Steady-state curving solver (issue 8 item 3): the equilibrium on straight track, the
friction return mapping, and the cross-checks against the time-domain run (docs/vehicle-track.md
section 11.4).

Tolerances of the cross-checks are the issue's: 1 mm of lateral displacement, 0.5 mrad of
attack angle and 10 % of the guiding force Y, or 1 kN (1 % of the static wheel load) where that
is larger: a trailing wheelset's Y of a few hundred newtons is the difference of two creep
forces, and its time-domain mean over the curve moves by a few hundred newtons with the curve
length (1.3, 1.1 and 1.0 kN on the inner wheel of wheelset 1 over 150 m, 300 m and 1 km)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from railwear.cli import main
from railwear.dynamics import model as m
from railwear.dynamics.curving import equilibrium_residual, return_map, steady_curving
from railwear.dynamics.evaluation import GUIDE_SIGN
from railwear.dynamics.simulate import build
from railwear.errors import InputError
from railwear.scenario import Scenario

LAT_MM, ATT_MRAD, Y_REL, Y_ABS_N = 1.0, 0.5, 0.10, 1.0e3


def test_straight_track_equilibrium_is_centred_and_stuck():
    """On straight level track the steady state is the centred vehicle: zero lateral
    displacement and yaw, every friction element stuck, every generalised force below the
    solver's 50 N tolerance, the wheel loads summing to the weight (0.1 %)."""
    s = Scenario(creep="fast", radius_m=math.inf, superelevation_m=0.0)
    r = steady_curving(s, steps=2)
    assert r.residual_N < 50.0
    for w in r.wheelsets():
        assert abs(w["lateral_mm"]) < 1e-3 and abs(w["attack_outward_mrad"]) < 1e-3
    assert r.friction_state["sliding_at_limit"] == []
    from railwear.vehicle.parameters import load_vehicle

    v = load_vehicle()
    q = sum(wh["Q_N"] for w in r.wheelsets() for wh in w["wheels"])
    assert abs(q / (v.total_mass_kg * 9.81) - 1.0) < 1e-3
    # the spin perturbation that balances the rolling-radius offset of the taping point was
    # found: the starting state of the simulation is not in spin equilibrium, the solution is
    res = equilibrium_residual(r.state, r.model)
    L = r.layout
    assert np.max(np.abs(res[L.npos:L.nvel])) < 50.0
    d = r.to_dict()
    assert d["wheelsets"][0]["wheels"][0]["side"] == "outer"
    assert "provenance" in d and d["provenance"]["parameter_set"] == "sgnss_y25"


def test_return_map_stick_slip_release_and_turn():
    """Coulomb return mapping (elastic-perfectly plastic, e_slip = 0.2 mm): inside the limit the
    slider holds; beyond it the elastic part is e_slip along the trial direction; a reversal
    sticks again (release); a 2-D face slides in a new direction (turn); s is continuous in
    u (the map is non-expansive: |s(u + du) - s(u)| <= |du|)."""
    groups = [([0, 1], 2e-4), ([2], 2e-4)]
    s0 = np.zeros(3)
    s, at = return_map(np.array([1e-4, 0.0, 1.5e-4]), s0, groups)
    assert np.array_equal(s, s0) and at == [False, False]
    s, at = return_map(np.array([1e-3, 0.0, -1e-3]), s0, groups)
    assert s == pytest.approx([8e-4, 0.0, -8e-4], abs=1e-15) and at == [True, True]
    # release: the load comes back by 0.1 mm, the slider stays where it slid
    s2, at = return_map(np.array([9e-4, 0.0, -9e-4]), s, groups)
    assert np.array_equal(s2, s) and at == [False, False]
    # turn: pushed sideways, the 2-D face slides along the new trial direction
    s3, at = return_map(np.array([8e-4, 1e-3]), s[:2], groups[:1])
    e = np.array([8e-4, 1e-3]) - s3
    assert np.hypot(*e) == pytest.approx(2e-4, rel=1e-12) and e[0] == pytest.approx(0.0)
    assert at == [True]
    u = np.array([1e-3, 3e-4, 5e-4])
    a, _ = return_map(u, s0, groups)
    du = np.array([1e-9, -2e-9, 1e-9])
    b, _ = return_map(u + du, s0, groups)
    assert np.linalg.norm(a - b) <= np.linalg.norm(du) * (1.0 + 1e-9)
    with pytest.raises(InputError, match="friction"):
        steady_curving(Scenario(creep="fast"), friction="sticky")
    with pytest.raises(InputError, match="path"):
        steady_curving(Scenario(creep="fast"), path="spiral")


def _compare(steady, wheelsets_td, what):
    for w, (st, td) in enumerate(zip(steady.wheelsets(), wheelsets_td, strict=True)):
        assert abs(st["lateral_mm"] - td["lateral_mm"]) < LAT_MM, (what, w, st, td)
        assert abs(st["attack_outward_mrad"] - td["attack_outward_mrad"]) < ATT_MRAD, (what, w)
        for wh, y_td in zip(st["wheels"], td["Y_N"], strict=True):
            assert abs(wh["Y_N"] - y_td) < max(Y_REL * abs(y_td), Y_ABS_N), (what, w, wh, y_td)


def test_steady_state_reproduces_the_settled_time_domain_run():
    """Ideal 375 m curve (S 0.080 m, 51 km/h, 300 m of constant curve, fast creep), the guided
    Y25 (sgnss_y25_guided): the time-domain run settles (lateral std < 0.01 mm over the last
    tenth of the run; the study's primary does not settle on ideal track: its boxes' pitch and
    the wheelsets' longitudinal play form an 11 Hz mode with a damping ratio below 1e-3 once
    the friction is stuck, docs/vehicle-track.md 13.6). With
    that run's friction memory (its final slider positions) the steady solver, started from its
    own quasi-static path state and moved to the run's memory by a homotopy, finds the run's
    state within the issue's tolerances (1 mm, 0.5 mrad, 10 % of Y); measured 0.01 mm, 0.01
    mrad, 0.1 kN. Without the run's memory the equilibrium differs: the Y25's friction keeps
    the history of the entry (docs/vehicle-track.md 11.4)."""
    s = Scenario(vehicle="sgnss_y25_guided", creep="fast", irregularities="none",
                 curve_length_m=300.0)
    b = build(s)
    times, recs, xf = m.integrate_rk4(b.x0, b.dt_s, b.n_steps, b.rec_every,
                                      *b.model.args)
    nt = times.size
    L = b.state
    last = slice(int(0.9 * nt), nt)  # the leading wheelset's last 10 % of the run: in the curve
    ws = recs[last, L.rec_ws:L.rec_ws + 8].reshape(-1, 4, 2)
    assert np.max(ws[:, :, 0].std(axis=0)) < 1e-5  # settled
    Y = recs[last, L.rec_y:L.rec_y + 8].reshape(-1, 4, 2).mean(axis=0)
    outer = 1 if b.layout.outer_side == "right" else 0
    sign = -1.0 if outer == 1 else 1.0
    td = [{"lateral_mm": 1e3 * xf[L.ws + 4 * w],
           "attack_outward_mrad": 1e3 * sign * xf[L.ws + 4 * w + 3],
           "Y_N": [GUIDE_SIGN[sd] * Y[w, sd] for sd in (outer, 1 - outer)]} for w in range(4)]
    r = steady_curving(s, sliders=xf[L.fric:L.nstate])
    assert r.residual_N < 50.0
    _compare(r, td, "memory of the run")
    assert "memory given" in r.to_dict()["provenance"]["method"]


def test_released_friction_matches_the_mean_of_the_run_on_irregular_track():
    """Normal track of the study (375 m, S 0.080 m, 1 km of curve, ERRI low, seed 1, fast
    creep): the irregularities make the friction elements slip back and forth (the Lenoir faces
    about half the time) until they carry no mean force; the steady state with the friction
    released matches the run's means over the curve within the issue's tolerances (measured
    with the study's primary: leading wheelset -7.87 against -7.99 mm, 0.24 against 0.25 mrad,
    outer Y 3.6 against 4.1 kN; the guided Y25: -12.87 against -12.86 mm, 4.63 against 4.67
    mrad, 27.2 against 27.4 kN). Slow (a 1 km run, about 6 s)."""
    s = Scenario(creep="fast")
    from railwear.dynamics.simulate import simulate

    d = simulate(s).summary()
    td = [{"lateral_mm": w["mean_lateral_mm"], "attack_outward_mrad": w["mean_attack_outward_mrad"],
           "Y_N": [wh["mean_Y_N"] for wh in w["wheels"]]} for w in d["wheelsets"]]
    r = steady_curving(s, friction="released")
    _compare(r, td, "released")
    # the leading wheelset steers: a small outward attack (the guided Y25: 4.4 mrad)
    assert 0.0 < r.wheelsets()[0]["attack_outward_mrad"] < 1.0


def test_curving_cli_json(capsys):
    code = main(["curving", "--creep", "fast", "--radius-m", "1500", "--superelevation-m",
                 "0.02", "--friction", "released", "--json"])
    out, _ = capsys.readouterr()
    assert code == 0
    doc = json.loads(out)
    assert set(doc) >= {"wheelsets", "friction_state", "provenance"}
    w0 = doc["wheelsets"][0]
    assert set(w0) >= {"lateral_mm", "attack_outward_mrad", "wheels"}
    assert [wh["side"] for wh in w0["wheels"]] == ["outer", "inner"]
    assert set(w0["wheels"][0]) >= {"side", "Y_N", "Q_N", "creepages", "tgamma_N"}
    assert set(w0["wheels"][0]["creepages"]) == {"xi", "eta", "spin_per_m"}
    assert "released" in doc["provenance"]["method"]
    # the inputs it ran, echoed (issue 22): every scenario field and the files by content
    assert doc["inputs"]["scenario"]["radius_m"] == 1500.0
    assert doc["inputs"]["scenario"]["creep"] == "polach"
    assert set(doc["inputs"]["files"]) >= {"vehicle", "track"}
    assert len(doc["inputs"]["files"]["vehicle"]["sha256"]) == 64
    # the wheel loads (normal to the track plane) carry the wagon's weight and centrifugal
    # force resolved on that normal: M (g cos(phi) + V^2/R sin(phi)), phi = asin(S / 1.5 m);
    # within 0.5 % (Q is the vertical contact force in the track frame, which the flange
    # contact angles and the rails' tilt under load shift by a few per mille)
    from railwear.conventions import G_ACCEL
    from railwear.vehicle.parameters import load_vehicle

    phi = math.asin(0.02 / 1.5)
    v = 51 / 3.6
    expect = load_vehicle().total_mass_kg * (G_ACCEL * math.cos(phi)
                                             + v * v / 1500 * math.sin(phi))
    q = sum(wh["Q_N"] for w in doc["wheelsets"] for wh in w["wheels"])
    assert q == pytest.approx(expect, rel=5e-3)


def test_curving_cli_reports_bad_options(capsys):
    assert main(["curving", "--friction", "sticky"]) == 2
    assert "friction" in capsys.readouterr().err


@pytest.mark.parametrize("k_guide", [100.0e6, 5.0e6, 1.0e6, 0.5e6])
def test_steady_solver_converges_from_the_stiff_guide_to_a_soft_one(guided_variant, k_guide):
    """Issue 20 item 1: from the guided Y25's 100 MN/m steel face down to 0.5 MN/m, where the
    coil shear carries a quarter of the pusher force and each box pitches by about 0.2 rad in
    the static state (docs/vehicle-track.md 13.2), the steady solver reaches its 50 N tolerance
    on the study's curve (friction released). Before the static rest balanced the coil shear
    and the first increment had room to pitch the boxes, 5 MN/m stopped at 6.1 kN and 0.5 MN/m
    at 97 kN. A softer guide lets the leading wheelset steer: less attack than the stiff one."""
    s = Scenario(vehicle=guided_variant(k_guide))
    r = steady_curving(s, friction="released")
    assert r.residual_N < 50.0
    lead = r.wheelsets()[0]
    assert 0.0 < lead["attack_outward_mrad"] < 4.5
    if k_guide <= 5.0e6:
        assert lead["attack_outward_mrad"] < 1.0


def test_steady_solver_on_the_guided_and_the_studys_primary():
    """The steady state on the study's curve (friction released) converges for both primaries:
    with the study's (sgnss_y25, clearance then stop, no pusher) the leading wheelset steers
    (attack below 1 mrad, outer Y below 10 kN); with the guided Y25 (sgnss_y25_guided) it is
    yawed by 2-6 mrad and its outer wheel carries 20-35 kN on the flange root (measured 4.4 mrad
    and 24-28 kN, docs/vehicle-track.md 13)."""
    for vehicle, att, y_out in (("sgnss_y25", (0.0, 1.0), (0.0, 10.0e3)),
                                ("sgnss_y25_guided", (2.0, 6.0), (20.0e3, 35.0e3))):
        r = steady_curving(Scenario(vehicle=vehicle), friction="released")
        assert r.residual_N < 50.0
        lead = r.wheelsets()[0]
        assert att[0] < lead["attack_outward_mrad"] < att[1], vehicle
        outer = next(wh for wh in lead["wheels"] if wh["side"] == "outer")
        assert y_out[0] < abs(outer["Y_N"]) < y_out[1], vehicle


def test_results_print_as_one_line():
    """Issue 22: `railwear.steady_curving(...)` at the prompt printed hundreds of lines of
    arrays; a result's repr is now one line naming the case and its main numbers."""
    r = steady_curving(Scenario(creep="fast", radius_m=1500.0, superelevation_m=0.02),
                       friction="released")
    text = repr(r)
    assert "\n" not in text and len(text) < 300
    assert text.startswith("CurvingResult(R 1500 m, 51 km/h") and "wear" in text


def test_the_yaw_balance_explains_the_steering():
    """Issue 20 item 2: in the steady state (normal track, friction released) the yaw moments
    on each wheelset and frame, split by source, sum to its equilibrium residual (within the
    solver's 50 N m), and they say what holds the leading wheelset against the creep forces'
    steering moment: with the study's primary the longitudinal stops (measured 2.67 kN m
    against -2.73 kN m of the contact), with the guided Y25 the guides, about 7x more
    (19.0 kN m): the yaw restraint of docs/vehicle-track.md 13."""
    held = {}
    for vehicle, restraint in (("sgnss_y25", "primary_stop_longitudinal"),
                               ("sgnss_y25_guided", "axlebox_guide")):
        r = steady_curving(Scenario(vehicle=vehicle, creep="fast"), friction="released")
        balance = {b.body: b for b in r.yaw_balance()}
        assert set(balance) == {"bogie frame 0", "bogie frame 1", "wheelset 0", "wheelset 1",
                                "wheelset 2", "wheelset 3"}
        res = equilibrium_residual(r.state, r.model)
        sign = r.outward_sign
        from railwear.vehicle.parameters import load_vehicle

        vm = load_vehicle(vehicle).model()
        for body in vm.bodies:
            if body.name in balance:
                b = balance[body.name]
                assert b.total_Nm == pytest.approx(sign * res[body.dofs[5]], abs=0.01)
                assert abs(b.total_Nm) < 50.0
        lead = balance["wheelset 0"].moments_Nm
        assert lead["contact"] < -1e3  # the creep forces turn the leading end inward
        assert lead[restraint] > 0.9 * -lead["contact"]  # the restraint holds it
        held[vehicle] = lead[restraint]
        assert r.to_dict()["yaw_balance"][0]["body"] == "bogie frame 0"
    assert held["sgnss_y25_guided"] > 4.0 * held["sgnss_y25"]


def test_the_continuation_reports_its_progress():
    """Issue 22 item 2: steady_curving(progress=...) is called after every accepted increment
    of the loading path with the load factor (rising to 1) and the residual evaluations so
    far; `railwear curving` draws it on a terminal (a fake one here) and nothing in a pipe."""
    import io

    from railwear.dynamics.cli import _StepProgress

    seen = []
    steady_curving(Scenario(creep="fast", radius_m=1500.0, superelevation_m=0.02),
                   friction="released", progress=lambda lam, n: seen.append((lam, n)))
    lams = [lam for lam, _n in seen]
    assert len(seen) >= 20 and lams == sorted(lams) and lams[0] == 0.0 and lams[-1] == 1.0
    assert seen[-1][1] >= seen[0][1] > 0

    class Tty(io.StringIO):
        def isatty(self):
            return True

    tty, pipe = Tty(), io.StringIO()
    for stream in (tty, pipe):
        bar = _StepProgress("curving", stream)
        bar.phase("building the model")
        bar.step("load factor 0.500 of the entry path, 12 residual evaluations")
        bar.close()
    assert "\rcurving: load factor 0.500" in tty.getvalue() and tty.getvalue().endswith("\n")
    assert pipe.getvalue() == ""
