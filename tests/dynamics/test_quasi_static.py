"""The quasi-static wheelset spin and massless rail (railwear.dynamics.wheelset_contact) held to
the readable reference right-hand side, the heavy co-moving rail of track_heavy_rail held to the
reference model, the step rule and the track files' rail mass ratio (issue 19 items 4 and 5).

The reference of a quasi-static solve is its balance: put the solved spin (and the solved rail
positions and rates) into the state of the dynamic model and evaluate the readable reference
(``reference_rhs``, itself held to the kernel at 1e-9 by test_reference_rhs): the spin's and
the rails' accelerations times their inertias are then the residual moments and forces, below
the solver's tolerance ``QS_TOL_N`` (0.5 N, N m per wheel radius: 1e-5 of a wheel load), while
every other row of the kernel's dx/dt agrees with the reference's within 1e-9 of its scale (the
same round-off argument as test_reference_rhs). The unsolved state (the spin at its nominal
value) leaves residual moments of hundreds of N m, so the check can fail.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from railwear.dynamics import model as m
from railwear.dynamics import wheelset_contact as wc
from railwear.dynamics.reference_rhs import reference_rhs
from railwear.dynamics.simulate import (
    DEFAULT_DT_MASSLESS_S,
    DEFAULT_DT_QS_S,
    DEFAULT_DT_S,
    RK4_REAL_AXIS_LIMIT,
    SPIN_STEP_LIMIT,
    build,
    default_dt_s,
    scenario_dt_s,
    simulate,
    spin_mode_rate,
)
from railwear.errors import InputError
from railwear.scenario import Scenario
from railwear.track.parameters import load_track

RTOL = 1e-9
#: the carbody at 104.8 m: the leading wheelset in flange contact (as test_reference_rhs)
T_FLANGE = 6.8


def _scenario(**kw) -> Scenario:
    return Scenario(creep="polach", radius_m=375.0, superelevation_m=0.080, lead_in_m=50.0,
                    transition_length_m=60.0, gauge_m=1.450, straight_gauge_m=1.435, seed=1,
                    **kw)


def _state_at(b, t):
    n = int(round(t / b.dt_s))
    _, _, x = m.integrate_rk4(b.x0, b.dt_s, n, n + 1, *b.model.args)
    return n * b.dt_s, x


def _kernel(t, x, model, L):
    dxdt, rec, work, cand = m.scratch(L)
    rec[:] = 0.0
    m.rhs(t, x, dxdt, *model.args, rec, True, work, cand)
    return dxdt, work


@pytest.fixture(scope="module")
def spin_case():
    b = build(_scenario(wheelset_spin="quasi-static"))
    t, x = _state_at(b, T_FLANGE)
    return b, t, x


def test_quasi_static_spin_balances_each_axle(spin_case):
    b, t, x = spin_case
    L, model = b.state, b.model
    assert model.params[m.P_SPIN_QS] == 1.0 and model.params[m.P_RAIL_QS] == 0.0
    dk, work = _kernel(t, x, model, L)
    block = m.quasi_static_block(work, L)
    assert np.all(block[:, wc.W_SOLVES] == 1.0)
    V, r0 = model.params[m.P_V], model.params[m.P_R0]
    xs = x.copy()
    xs[L.spin:L.spin + L.nw] = block[:, wc.W_U] - V / r0
    mass = model.mass
    inertia = mass[L.spin - L.npos:L.spin - L.npos + L.nw]  # dx/dt[npos + i] = f[i] / mass[i]
    dr, rr = reference_rhs(t, xs, model)
    moment = dr[L.spin:L.spin + L.nw] * inertia
    assert np.all(np.abs(moment) < wc.QS_TOL_N * r0 * 1.001), moment
    # the unsolved spin (nominal rolling) is far from balanced: the check can fail
    d0, _ = reference_rhs(t, x, model)
    assert np.max(np.abs(d0[L.spin:L.spin + L.nw] * inertia)) > 100.0 * wc.QS_TOL_N
    # every other row: the kernel at the solved spin is the reference there
    rows = np.ones(L.nstate, dtype=bool)
    rows[L.spin:L.spin + L.nw] = False
    scale = rr["dxdt_scale"][rows]
    dev = np.abs(dk[rows] - dr[rows]) / np.where(scale > 0, scale, 1.0)
    assert dev.max() < RTOL, (int(np.argmax(dev)), dev.max())
    assert np.all(dk[L.spin:L.spin + L.nw] == 0.0)


def test_massless_rail_balances_its_nodes():
    s = _scenario(wheelset_spin="quasi-static", track="track_massless_rail")
    b = build(s, dt_s=DEFAULT_DT_MASSLESS_S)
    L, model = b.state, b.model
    assert model.params[m.P_RAIL_QS] == 1.0
    t, x = _state_at(b, 1.0)  # on the straight lead-in, every wheel on its tread
    # a flange contact: the leading wheelset pushed 6.5 mm toward the left rail (a cold solve
    # from the static rails: 25 iterations; 7.5 mm needs more than QS_MAX_ITER from there)
    x[L.ws] += 6.5e-3
    dk, work = _kernel(t, x, model, L)
    block = m.quasi_static_block(work, L)
    reference = build(s, reference_model=True).model
    V, r0 = model.params[m.P_V], model.params[m.P_R0]
    xs = x.copy()
    ws_i = model.ws_i
    for w in range(L.nw):
        ti0 = ws_i[w, 5]
        xs[L.spin + w] = block[w, wc.W_U] - V / r0
        for side in range(2):
            xs[ti0 + 2 * side + 1] = block[w, wc.W_U + 1 + side]
            xs[L.npos + ti0 + 2 * side] = block[w, wc.W_U + 3 + side]
            xs[L.npos + ti0 + 2 * side + 1] = block[w, wc.W_RZD + side]
    dr, rr = reference_rhs(t, xs, reference)
    mass = reference.mass
    for w in range(L.nw):
        ti0 = ws_i[w, 5]
        force = dr[L.npos + ti0:L.npos + ti0 + 4] * mass[ti0:ti0 + 4]
        assert np.all(np.abs(force) < wc.QS_TOL_N * 1.001), (w, force)
    # the leading wheelset's left wheel is on its flange root (0.40 rad): the solve had work
    patches = rr["patches"]
    assert np.abs(patches[:m.NC, 2]).max() > 0.3
    # wheelsets and bodies: the same accelerations as the reference at the solved state
    rows = np.zeros(L.nstate, dtype=bool)
    rows[L.npos:L.npos + L.tr] = True
    scale = rr["dxdt_scale"][rows]
    dev = np.abs(dk[rows] - dr[rows]) / np.where(scale > 0, scale, 1.0)
    assert dev.max() < RTOL, (int(np.argmax(dev)), dev.max())


def _short(**kw) -> Scenario:
    return Scenario(creep="polach", curve_length_m=40.0, lead_in_m=30.0, **kw)


def _figures(r):
    s = r.summary()
    return s["wear_number_N"], s["max_Y_over_Q"], s["max_sum_Y_2m_kN"]


def test_heavy_rail_and_solved_spin_hold_the_reference_model():
    """track_heavy_rail (rail mass x 8) with the quasi-static spin, and with the dynamic spin,
    each at the 0.5 ms step, against the reference model (rail mass x 1, dynamic spin, 0.2 ms)
    on a short curve: wear per zone within 1 % of the total, (Y/Q)_2m and (sum Y)_2m within
    5 % (issue 19's acceptance;
    measured on the ten 1 km scenarios of bench_fidelity_speed: docs/vehicle-track.md 4.4).
    On the guided Y25: on this 40 m curve the study's primary (sgnss_y25) differs by 1.0 % of
    the total in the outer flange (its leading wheelset sits in the outer wheel's two-point
    band, where the contact jumps between tread and flange root: short runs there are
    sensitive to any change of the fast dynamics, as the step is, which moves its 150 m wear
    by up to 0.6 %, test_simulate), a difference that 1 km of curve averages out (normal,
    optimised and 1:20 track within 0.7 % per zone with FASTSIM and Polach,
    docs/vehicle-track.md 13.6)."""
    ref = simulate(_short(vehicle="sgnss_y25_guided"))
    assert ref.dt_s == pytest.approx(DEFAULT_DT_S)
    wr, qr, sr = _figures(ref)
    # the solved spin, and (2026-12-25) the dynamic spin on the heavy rail at the same step
    for spin in ("quasi-static", "dynamic"):
        new = simulate(_short(vehicle="sgnss_y25_guided", track="track_heavy_rail",
                              wheelset_spin=spin))
        assert new.dt_s == pytest.approx(DEFAULT_DT_QS_S)
        wn, qn, sn = _figures(new)
        for z in ("inner_tread", "outer_tread", "outer_flange", "total"):
            assert abs(wn[z] - wr[z]) <= 0.01 * wr["total"], (spin, z, wr[z], wn[z])
        assert qn == pytest.approx(qr, rel=0.05)
        assert sn == pytest.approx(sr, rel=0.05)
        assert not ref.derailed and not new.derailed
        assert new.summary()["provenance"]["rail"] == "co-moving rail masses x 8"


def test_step_halving_keeps_the_results():
    """The default 0.5 ms step against 0.25 ms on a 40 m curve: the total wear within 1 %, the
    maxima within 2 % (measured with the study's primary -0.52 %; the guided Y25 within 0.5 %: a
    wheelset in its outer wheel's two-point band makes short runs sensitive to the step,
    test_simulate.test_step_halving_changes_wear_less_than_one_percent)."""
    s = _short(track="track_heavy_rail", wheelset_spin="quasi-static")
    a, b = simulate(s), simulate(s, dt_s=0.5 * DEFAULT_DT_QS_S)
    (wa, qa, sa), (wb, qb, sb) = _figures(a), _figures(b)
    assert wa["total"] == pytest.approx(wb["total"], rel=0.01)
    assert qa == pytest.approx(qb, rel=0.02)
    assert sa == pytest.approx(sb, rel=0.02)


def test_default_step_follows_the_model():
    assert default_dt_s(51.0) == pytest.approx(DEFAULT_DT_S)
    assert default_dt_s(51.0, "quasi-static", 8.0) == pytest.approx(DEFAULT_DT_QS_S)
    assert default_dt_s(51.0, "quasi-static", 2.0) == pytest.approx(2.5e-4)
    assert default_dt_s(51.0, "quasi-static", 1.0) == pytest.approx(DEFAULT_DT_S)
    # the dynamic spin's mode on the longitudinal creep stays inside RK4's limit at the cap
    assert default_dt_s(51.0, "dynamic", 8.0) == pytest.approx(DEFAULT_DT_QS_S)
    assert default_dt_s(51.0, "dynamic", 1.0) == pytest.approx(DEFAULT_DT_S)
    assert default_dt_s(51.0, "quasi-static", 0.0) == pytest.approx(DEFAULT_DT_MASSLESS_S)
    # below 14 m/s proportionally smaller
    assert default_dt_s(25.2, "quasi-static", 8.0) == pytest.approx(0.5 * DEFAULT_DT_QS_S)
    qs = "quasi-static"
    assert scenario_dt_s(Scenario()) == pytest.approx(DEFAULT_DT_S)
    assert scenario_dt_s(Scenario(track="track_heavy_rail", wheelset_spin=qs)) == \
        pytest.approx(DEFAULT_DT_QS_S)
    assert scenario_dt_s(Scenario(track="rigid", wheelset_spin=qs)) == \
        pytest.approx(DEFAULT_DT_QS_S)
    assert scenario_dt_s(Scenario(wheelset_spin=qs)) == pytest.approx(DEFAULT_DT_S)
    assert scenario_dt_s(Scenario(track="track_heavy_rail")) == pytest.approx(DEFAULT_DT_QS_S)
    assert scenario_dt_s(Scenario(track="track_massless_rail", wheelset_spin=qs)) == \
        pytest.approx(DEFAULT_DT_MASSLESS_S)


def test_bundled_tracks_carry_their_rail_mass_ratio():
    assert load_track("track_heavy_rail").rail_comoving_mass_ratio == 8.0
    assert load_track("track_flexible").rail_comoving_mass_ratio == 1.0
    assert load_track("track_massless_rail").massless_rail


def _track_file(tmp_path, ratio_line: str):
    src = load_track("track_flexible").path
    lines = [ln for ln in open(src).read().splitlines() if not ln.startswith("comoving_mass")]
    if ratio_line:
        lines.append(ratio_line)
    p = tmp_path / "track.toml"
    p.write_text("\n".join(lines) + "\n")
    return str(p)


@pytest.mark.parametrize("value", ["-1.0", "16.5", "1e300"])
def test_rail_mass_ratio_outside_its_range_is_refused(tmp_path, value):
    p = _track_file(tmp_path, f'comoving_mass_ratio = {{ value = {value}, source = "test" }}')
    with pytest.raises(InputError, match=r"rail_comoving_mass_ratio: .* outside the allowed "
                                         r"range \[0, 16\]"):
        load_track(p)


def test_a_track_file_without_the_ratio_keeps_the_reference_masses(tmp_path):
    tp = load_track(_track_file(tmp_path, ""))
    assert tp.rail_comoving_mass_ratio == 1.0
    assert not math.isnan(tp.effective_rail_mass_kg("vertical"))


def test_reference_model_build_is_the_old_model():
    """build(reference_model=True) carries the unit rail masses and the dynamic spin whatever
    the scenario says (what steady curving, modes and stability linearise)."""
    s = _scenario(wheelset_spin="quasi-static")
    s = replace(s, track="track_heavy_rail")
    b_ref = build(s, reference_model=True)
    b_old = build(replace(s, track="track_flexible", wheelset_spin="dynamic"))
    assert b_ref.model.params[m.P_SPIN_QS] == 0.0
    assert np.array_equal(b_ref.model.mass, b_old.model.mass)
    assert b_ref.dt_s == b_old.dt_s


def test_the_dynamic_spin_step_stays_inside_rk4s_limit(tmp_path):
    """The dynamic spin's mode (its relaxation on the longitudinal creep) at the static state:
    4 780 1/s for the laden wagon at 51 km/h (within 10 % of the linearised model's spin
    eigenvalues at the steady state of the normal track, 4 470-4 710 1/s), so the heavy rail's
    0.5 ms step keeps dt |lambda| = 2.39 below SPIN_STEP_LIMIT and is not cut. An axle of half
    the spin inertia doubles the rate: the defaulted step is cut to SPIN_STEP_LIMIT / |lambda|,
    and the run stays bounded; a step the user gives is kept as given."""
    s = Scenario(track="track_heavy_rail", curve_length_m=30.0, irregularities="none")
    b = build(s)
    lam = spin_mode_rate(b.model, b.x0)
    assert lam == pytest.approx(4780.0, rel=0.03)
    assert b.dt_s == pytest.approx(DEFAULT_DT_QS_S)
    light = tmp_path / "light_axle.toml"
    light.write_text('[meta]\nextends = "sgnss_y25"\nname = "light_axle"\n'
                     'description = "test: half the spin inertia"\n[wheelset]\n'
                     'spin_inertia_kgm2 = { value = 48.17, source = "test: half of 96.34" }\n')
    s2 = replace(s, vehicle=str(light))
    b2 = build(s2)
    lam2 = spin_mode_rate(b2.model, b2.x0)
    assert lam2 == pytest.approx(2.0 * lam, rel=0.02)
    assert b2.dt_s == pytest.approx(SPIN_STEP_LIMIT / lam2)
    # a given step is kept inside RK4's limit on the mode and refused beyond it
    assert build(s2, 2.5e-4).dt_s == 2.5e-4
    with pytest.raises(InputError, match="dt_s: 0.0005 s is beyond RK4's stability limit"):
        build(s2, 5e-4)
    r = simulate(s2, max_time_s=0.5)
    assert r.dt_s == pytest.approx(b2.dt_s) and not r.derailed
    # the quasi-static spin has no such mode: its step is not cut
    assert build(replace(s2, wheelset_spin="quasi-static")).dt_s == pytest.approx(DEFAULT_DT_QS_S)


def test_rk4_real_axis_limit_is_that_of_its_stability_function():
    """RK4's amplification R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24 on the negative real axis:
    |R| <= 1 up to RK4_REAL_AXIS_LIMIT (2.785, the root at 2.78529) and beyond 1 just after it;
    at SPIN_STEP_LIMIT the spin mode decays by 0.65 per step (docs/vehicle-track.md 4.4)."""
    def r(z):
        return 1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24

    assert abs(r(-RK4_REAL_AXIS_LIMIT)) <= 1.0
    assert abs(r(-2.786)) > 1.0
    assert abs(r(-SPIN_STEP_LIMIT)) == pytest.approx(0.65, abs=0.005)


def test_the_spin_mode_rate_is_kalkers_linear_slope():
    """At the static state of the laden wagon (two tread patches per wheelset, a = 6.60 mm,
    b = 6.81 mm, 97.4 kN) the spin's relaxation rate is Kalker's linear longitudinal slope over
    the spin inertia, sum G a b C11 r0^2 / (I_wy V) [Kalker1990] (4 799 1/s): the forward
    difference gives 4 777 1/s; the 2 % bound covers Polach's curve below its initial slope at
    the difference's creepage (3e-5) and the rolling radius at the contact against r0."""
    from railwear.contact.kalker import kalker_coefficients

    b = build(Scenario(track="track_heavy_rail", curve_length_m=30.0, irregularities="none"))
    L, P = b.state, b.model.params
    _d, rec, work, cand = m.scratch(L)
    m.rhs(0.0, b.x0, np.empty_like(b.x0), *b.model.args, rec, True, work, cand)
    patch = rec[L.rec_patch:L.rec_patch + 2 * m.NC * m.NPF].reshape(2 * m.NC, m.NPF)
    on = patch[patch[:, m.PF_N] > 0.0]
    assert on.shape[0] == 2  # the leading wheelset's two tread patches
    f11 = sum(P[m.P_GMOD] * p[m.PF_A] * p[m.PF_B]
              * kalker_coefficients(p[m.PF_A] / p[m.PF_B], P[m.P_NU])[0] for p in on)
    linear = f11 * P[m.P_R0] ** 2 / (b.model.mass[L.npos] * P[m.P_V])
    assert spin_mode_rate(b.model, b.x0) == pytest.approx(linear, rel=0.02)
