"""The readable right-hand side (railwear.dynamics.reference_rhs) holds the compiled one
(railwear.dynamics.model.rhs) on random states (issue 10 item 3).

States: the bundled vehicles (the Sgnss with the study's primary and with the guided Y25, the
Manchester coach) on the default curve (375 m, cant 80 mm, ERRI low irregularities)
with a gauge widening 1.435 -> 1.450 m over the 60 m transition, at the moment the carbody is at
104.8 m: its rear bogie is on the cant ramp and its front bogie in the circular curve, so
curvature, its slope, the cant difference between bodies and the gauge change are all non-zero.
Three states per vehicle, each with seeded random perturbations of every position, velocity and
spin and the friction sliders placed randomly within and somewhat beyond their pre-slip range:

- ``trajectory``: the state the compiled model reaches there from the static start (the leading
  wheelset in flange contact);
- ``static``: the static start x0 of ``build()`` put there (wheelsets centred, some wheels lifted
  by the irregularities);
- ``two_point``: the trajectory with the leading wheelset moved 0.05 mm outward, or further in
  25 um steps until it has a two-point contact on its outer wheel, one of the two in a
  contact-jump cell of the table.

Tolerance: every component of dx/dt agrees within ``RTOL`` = 1e-9 of its own scale, the sum of
the magnitudes of the terms that make it (``record["dxdt_scale"]``: forces and moments over the
generalised mass, |v| for a position, |rate| for a slider). Both sides compute the same equations
in double precision with differently ordered operations, so their difference is round-off of
those terms, amplified only mildly by the nonlinear steps (Hertz delta^1.5, the creep laws) and
by FaStrip's quadrature (1e-12 relative): measured at most 4e-12 of the scale (6e-12 for the
record). 1e-9 leaves over two decades of margin, while a relative change of 1e-6 of the friction
coefficient (7e-7) or of one element's stiffness (2e-7 to 3e-7), or any one of the sign flips of
``test_a_mutated_reference_fails`` (1e-3 to 1.2), exceeds it by far. FASTSIM runs on the same
10 x 10 grid on both sides (same discretisation, round-off only). The recorded outputs agree
within RTOL of the largest value of their kind (each wheel force, creepage, power and patch
field).
"""

from __future__ import annotations

import dataclasses
import math
import sys
import types
from pathlib import Path

import numpy as np
import pytest

from railwear.contact.kalker import kalker_coefficients_reference
from railwear.contact.polach import polach_reference
from railwear.conventions import CREEP_MODELS, CreepModel
from railwear.dynamics import model as m
from railwear.dynamics import reference_rhs as ref_module
from railwear.dynamics.reference_rhs import (
    element_motion,
    pack_record,
    polach_with_coefficients,
    reference_rhs,
)
from railwear.dynamics.simulate import build
from railwear.scenario import Scenario

RTOL = 1e-9
#: time at which the carbody is at 104.8 m (transition 50-110 m, curve from 110 m)
VEHICLE_T = {"sgnss_y25": 6.8, "sgnss_y25_guided": 6.8, "manchester_v1": 6.6}
#: the largest contact angle the trajectory state reaches [rad]: the guided Y25 and the coach
#: run on the steep flange (> 57 deg), the study's primary on the flange root (0.33 rad)
FLANGE_ANGLE = {"sgnss_y25": 0.3, "sgnss_y25_guided": 1.0, "manchester_v1": 1.0}
STATES = ("trajectory", "static", "two_point")


def _scenario(vehicle: str) -> Scenario:
    return Scenario(vehicle=vehicle, creep="polach", irregularities="erri-low", radius_m=375.0,
                    superelevation_m=0.080, lead_in_m=50.0, transition_length_m=60.0,
                    gauge_m=1.450, straight_gauge_m=1.435, seed=1, wheelset_spin="dynamic")


def _kernel(t, x, compiled, L):
    dxdt, rec, work, cand = m.scratch(L)
    rec[:] = 0.0
    m.rhs(t, x, dxdt, *compiled.args, rec, True, work, cand)
    return dxdt, rec


def _perturbed(x, L, rng, wheelset_y):
    """Seeded perturbation of positions [m, rad] and velocities [m/s, rad/s] by DOF kind."""
    x = x.copy()
    sq = np.zeros(L.npos)
    sv = np.zeros(L.npos)
    sq[:L.ws], sv[:L.ws] = 1e-3, 1e-2  # carbody and frames
    for w in range(L.nw):  # wheelsets y, z, roll, yaw (z and roll: the contact is stiff)
        i = L.ws + 4 * w
        sq[i:i + 4] = (wheelset_y, 1e-5, 1e-5, 1e-3)
        sv[i:i + 4] = (1e-2, 1e-3, 1e-2, 1e-2)
    sq[L.ab:L.tr], sv[L.ab:L.tr] = 1e-3, 1e-2  # axlebox pitch
    sq[L.tr:L.wsx], sv[L.tr:L.wsx] = 1e-6, 1e-3  # co-moving track
    sq[L.wsx:L.npos], sv[L.wsx:L.npos] = 1e-4, 1e-2  # wheelsets' x
    x[:L.npos] += rng.normal(0.0, 1.0, L.npos) * sq
    x[L.npos:2 * L.npos] += rng.normal(0.0, 1.0, L.npos) * sv
    x[L.spin:L.spin + L.nw] += rng.normal(0.0, 1e-2, L.nw)
    return x


def _place_sliders(t, x, compiled, L, vm, rng):
    """Sliders at a random pre-slip e = u - s, |e| up to 1.2 e_slip (stuck and sliding)."""
    _, rec = _kernel(t, x, compiled, L)
    u = rec[L.rec_fu:L.rec_fu + L.nfric_states]
    x = x.copy()
    for offsets, e_slip in vm.slider_groups():
        mag = rng.uniform(0.0, 1.2) * e_slip
        direction = rng.normal(size=len(offsets))
        e = mag * direction / np.linalg.norm(direction)
        for k, off in enumerate(offsets):
            x[L.fric + off] = u[off] - e[k]
    return x


def _two_point_y(t, x, y_start, compiled, L):
    """The leading wheelset's lateral position from ``y_start`` outward (toward the right rail,
    the outer one) in 25 um steps up to 3 mm, until its outer wheel has two loaded contacts
    with one in a contact-jump cell (the guided Y25 and the coach at the first step; the
    study's primary, steering at the flange root, a little further)."""
    x = x.copy()
    for k in range(121):
        x[L.ws] = y_start - 25e-6 * k
        rec = reference_rhs(t, x, compiled)[1]
        if rec["n_contacts"][0].max() >= 2 and rec["jump_cell"][0].any():
            return x[L.ws]
    return y_start


@pytest.fixture(scope="module", params=list(VEHICLE_T))
def case(request):
    vehicle = request.param
    b = build(_scenario(vehicle))
    L, compiled, vm = b.state, b.model, b.vehicle_model
    n = int(round(VEHICLE_T[vehicle] / b.dt_s))
    t = n * b.dt_s
    _, _, x_traj = m.integrate_rk4(b.x0, b.dt_s, n, n + 1, *compiled.args)
    rng = np.random.default_rng(2026)
    states = {}
    for name, base, wy in (("trajectory", x_traj, 1e-4), ("static", b.x0, 1e-3),
                           ("two_point", x_traj, 0.0)):
        x = _perturbed(base, L, rng, wy)
        if name == "two_point":
            x[L.ws] = _two_point_y(t, x, x_traj[L.ws] - 5e-5, compiled, L)
        states[name] = _place_sliders(t, x, compiled, L, vm, rng)
    return {"vehicle": vehicle, "t": t, "compiled": compiled, "L": L, "states": states,
            "model": vm}


def _with_creep(compiled, creep):
    return compiled.with_param(m.P_CREEP, float(CreepModel.of(creep)))


def _record_segments(L):
    """(name, slice, number of columns) of the kernel's record, for per-kind scales."""
    return [("Y", slice(L.rec_y, L.rec_y + 2 * L.nw), 1),
            ("Q", slice(L.rec_q, L.rec_q + 2 * L.nw), 1),
            ("wheelset y, psi", slice(L.rec_ws, L.rec_ws + 2 * L.nw), 2),
            ("power", slice(L.rec_power, L.rec_power + 3), 3),
            ("creepages", slice(L.rec_creep, L.rec_creep + 6 * L.nw), 3),
            ("friction rates", slice(L.rec_fric, L.rec_fric + L.nfric_elements), 1),
            ("guides", slice(L.rec_guide, L.rec_guide + L.nguides), 1),
            ("friction u", slice(L.rec_fu, L.rec_fu + L.nfric_states), 1),
            ("tgamma per wheel", slice(L.rec_tgw, L.rec_tgw + 2 * L.nw), 1),
            ("patches", slice(L.rec_patch, L.nrec), m.NPF)]


def deviations(t, x, compiled, L, **options):
    """Largest normalised differences kernel - reference: dx/dt (per component over its term
    scale) and the record (per kind over its largest value); plus the reference's record."""
    dk, rk = _kernel(t, x, compiled, L)
    dr, rr = reference_rhs(t, x, compiled, **options)
    scale = rr["dxdt_scale"]
    diff = np.abs(dk - dr)
    dev = np.where(scale > 0.0, diff / np.where(scale > 0.0, scale, 1.0),
                   np.where(diff > 0.0, np.inf, 0.0))
    pr = pack_record(rr, L)
    rec_dev = {}
    for name, sl, ncol in _record_segments(L):
        if sl.stop == sl.start:
            continue  # no such elements (manchester_v1 has no friction, no guides)
        a, b = rk[sl].reshape(-1, ncol), pr[sl].reshape(-1, ncol)
        ok = np.isfinite(b)
        assert np.array_equal(np.isfinite(a), ok), name
        col_scale = np.max(np.where(ok, np.abs(b), 0.0), axis=0)
        d = np.where(ok, np.abs(a - b), 0.0)
        rec_dev[name] = float(np.max(np.where(col_scale > 0.0, d / np.where(
            col_scale > 0.0, col_scale, 1.0), np.where(d > 0.0, np.inf, 0.0))))
    return {"dxdt": float(dev.max()), "worst": int(np.argmax(dev)),
            "record": max(rec_dev.values()), "record_parts": rec_dev, "ref": rr}


@pytest.mark.parametrize("state", STATES)
@pytest.mark.parametrize("creep", CREEP_MODELS)
def test_reference_matches_the_kernel(case, creep, state):
    """dx/dt and the recorded outputs of the compiled kernel and of the readable reference."""
    compiled = _with_creep(case["compiled"], creep)
    res = deviations(case["t"], case["states"][state], compiled, case["L"])
    assert res["dxdt"] < RTOL, (case["vehicle"], creep, state, res["worst"], res["dxdt"])
    assert res["record"] < RTOL, (case["vehicle"], creep, state, res["record_parts"])


@pytest.mark.parametrize("creep", ["fastsim", "fastrip"])
def test_the_compiled_creep_option_gives_the_reference(case, creep):
    """reference_rhs(compiled_creep=True) (what the yaw balance evaluates at every span
    boundary: FaStrip's reference integrates each strip with scipy's quad, 0.5 s an evaluation)
    equals the all-reference twin, and so the kernel, within the comparison's RTOL."""
    compiled = _with_creep(case["compiled"], creep)
    x = case["states"]["trajectory"]
    d_ref, r_ref = reference_rhs(case["t"], x, compiled)
    d_fast, r_fast = reference_rhs(case["t"], x, compiled, compiled_creep=True)
    scale = np.where(r_ref["dxdt_scale"] > 0.0, r_ref["dxdt_scale"], 1.0)
    assert np.max(np.abs(d_fast - d_ref) / scale) < RTOL
    for source, vec in r_ref["generalised_by_source"].items():
        np.testing.assert_allclose(r_fast["generalised_by_source"][source], vec, rtol=RTOL,
                                   atol=RTOL * float(np.max(np.abs(vec)) + 1.0))


def test_states_cover_the_contact_cases(case):
    """The states are not trivial: flange contact, a two-point contact in a contact-jump cell,
    a lifted wheel, sliders both stuck and sliding, the layout's terms non-zero."""
    t, compiled, L = case["t"], case["compiled"], case["L"]
    recs = {s: reference_rhs(t, x, compiled)[1] for s, x in case["states"].items()}
    assert np.abs(recs["trajectory"]["patches"][:, 2]).max() > FLANGE_ANGLE[case["vehicle"]]
    assert recs["two_point"]["n_contacts"][0].max() >= 2
    assert recs["two_point"]["jump_cell"].any()
    assert (recs["static"]["n_contacts"] == 0).any()
    speeds = np.concatenate([r["friction_rate"] for r in recs.values()])
    if L.nfric_elements:
        assert (speeds > 1e-2).any() and (speeds < 1e-4).any()
    # curvature slope, cant difference and gauge change at the bodies' stations
    x = case["states"]["trajectory"]
    d0 = reference_rhs(t, x, compiled)[0]
    for option in ("layout_rates", "gauge_rate", "frame_rotation"):
        assert np.abs(reference_rhs(t, x, compiled, **{option: False})[0] - d0).max() > 1e-3


def _dxdt_deviation(t, x, kernel_args, reference, reference_args, L):
    """Largest |kernel - reference| / scale of dx/dt, the two given different arguments."""
    dk, _ = _kernel(t, x, kernel_args, L)
    dr, rr = reference(t, x, reference_args)
    return float(np.max(np.abs(dk - dr) / np.maximum(rr["dxdt_scale"], 1e-300)))


def test_a_change_of_a_parameter_fails_the_comparison(case):
    """The tolerance is sharp: a relative change of 1e-6 of the friction coefficient or of the
    first element's first parameter, given to the reference only, exceeds it."""
    t, compiled, L = case["t"], case["compiled"], case["L"]
    x = case["states"]["trajectory"]
    mu = compiled.with_param(m.P_MU, compiled.params[m.P_MU] * (1.0 + 1e-6))
    assert _dxdt_deviation(t, x, compiled, reference_rhs, mu, L) > 10 * RTOL
    elem_f = compiled.elem_f.copy()
    elem_f[0, 3] *= 1.0 + 1e-6
    changed = dataclasses.replace(compiled, elem_f=elem_f)
    assert _dxdt_deviation(t, x, compiled, reference_rhs, changed, L) > 10 * RTOL


#: textual mutations of the reference's source (one sign each); each must fail the comparison
MUTATIONS = {
    "gyroscopic yaw": ("gen.add(ws.ipsi, -i_spin * omega * v[ws.iphi])",
                       "gen.add(ws.ipsi, +i_spin * omega * v[ws.iphi])"),
    "chord offset": ("-0.5 * own.k * a[0] ** 2, 0.0])\n    u = ",
                     "+0.5 * own.k * a[0] ** 2, 0.0])\n    u = "),
    "cant difference": ("theta_h = motion.theta - cant_diff * E_X",
                        "theta_h = motion.theta + cant_diff * E_X"),
    "contact normal": ("normal = np.array([0.0, -sg * math.sin(gam + a_roll), "
                       "math.cos(gam + a_roll)])",
                       "normal = np.array([0.0, sg * math.sin(gam + a_roll), "
                       "math.cos(gam + a_roll)])"),
    "axlebox pitch axis": ("e_axle = np.array([-q[ipsi], 1.0, q[iphi]])",
                           "e_axle = np.array([q[ipsi], 1.0, q[iphi]])"),
    "irregularity rate": ("v[i_ry] + V * dirr[side]", "v[i_ry] - V * dirr[side]"),
    "centripetal": ("- V * V * st.k * math.cos(st.phi)", "+ V * V * st.k * math.cos(st.phi)"),
    "frame yaw rate in the spin": ("v[ws.ipsi] + V * st.k])", "v[ws.ipsi] - V * st.k])"),
}


@pytest.mark.parametrize("case", ["sgnss_y25"], indirect=True)  # it has axlebox bodies
@pytest.mark.parametrize("mutation", list(MUTATIONS))
def test_a_mutated_reference_fails(case, mutation, monkeypatch):
    """Each sign flip of MUTATIONS, in a copy of the reference's source, makes the comparison
    fail (the file itself is not touched)."""
    old, new = MUTATIONS[mutation]
    src = Path(ref_module.__file__).read_text()
    assert src.count(old) == 1, f"mutation {mutation!r}: the source text moved"
    mod = types.ModuleType("mutated_reference_rhs")
    monkeypatch.setitem(sys.modules, mod.__name__, mod)  # the dataclasses look their module up
    exec(compile(src.replace(old, new), "mutated_reference_rhs", "exec"), mod.__dict__)
    t, compiled, L = case["t"], case["compiled"], case["L"]
    x = case["states"]["two_point"]
    assert _dxdt_deviation(t, x, compiled, mod.reference_rhs, compiled, L) > 1e3 * RTOL


def test_polach_with_coefficients_is_polachs_method():
    """The Polach law of the reference, given the Kalker coefficients of the patch's a/b, is
    railwear.contact.polach.polach_reference (which computes them itself)."""
    rng = np.random.default_rng(5)
    G, nu = 8.2e10, 0.28
    for _ in range(200):
        a, b = rng.uniform(2e-3, 9e-3, 2)
        fn = rng.uniform(1e3, 1.2e5)
        mu = rng.uniform(0.1, 0.5)
        xi, eta = rng.normal(0.0, 3e-3, 2)
        phi = rng.normal(0.0, 0.5)
        c11, c22, c23, _ = kalker_coefficients_reference(a / b, nu)
        got = polach_with_coefficients(a, b, fn, G, mu, xi, eta, phi, c11, c22, c23)
        want = polach_reference(a, b, fn, G, nu, mu, xi, eta, phi)
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-9 * fn * mu)


def test_wheel_off_the_table_is_flagged_alike(case):
    """The leading wheelset moved 30 mm further to the right lies outside its contact tables:
    both sides drop those contacts and flag the state (contact power NaN), and still agree."""
    t, compiled, L = case["t"], case["compiled"], case["L"]
    x = case["states"]["trajectory"].copy()
    x[L.ws] -= 0.030
    res = deviations(t, x, compiled, L)
    assert res["ref"]["derailed"] and math.isnan(res["ref"]["power_W"][0])
    assert res["dxdt"] < RTOL and res["record"] < RTOL


def test_layout_rates_are_the_rate_of_the_element_displacement(case):
    """With ``layout_rates`` the velocity an element sees is the time derivative of its
    displacement along the motion (central difference in t and x, step 1e-4 s): the
    reference's option is right. Without it, at the state on the transition, up to 16-41 mm/s of
    relative velocity and 12.6 mrad/s of relative rotation rate are missing at the secondary
    suspension (the kernel's first formulation, corrected since)."""
    t, compiled = case["t"], case["compiled"]
    x = case["states"]["trajectory"]
    for frame_rotation in (False, True):
        dxdt = reference_rhs(t, x, compiled, frame_rotation=frame_rotation)[0]
        h = 1e-4
        plus = element_motion(t + h, x + h * dxdt, compiled, frame_rotation=frame_rotation)
        minus = element_motion(t - h, x - h * dxdt, compiled, frame_rotation=frame_rotation)
        full = element_motion(t, x, compiled, layout_rates=True, frame_rotation=frame_rotation)
        kern = element_motion(t, x, compiled, layout_rates=False, frame_rotation=frame_rotation)
        missing = 0.0
        for p, q, f, k in zip(plus, minus, full, kern, strict=True):
            np.testing.assert_allclose((p["d"] - q["d"]) / (2 * h), f["v"], rtol=0, atol=1e-8)
            np.testing.assert_allclose((p["a"] - q["a"]) / (2 * h), f["w"], rtol=0, atol=1e-8)
            missing = max(missing, np.abs(f["v"] - k["v"]).max())
        assert missing > 0.01


# ----------------------------------------------------------------------------------------
# Terms the kernel's first formulation left out (the reference found them; the kernel has them
# since): each one alone, switched off in the reference, breaks the agreement.
@pytest.mark.parametrize("option", ["layout_rates", "gauge_rate", "frame_rotation"])
def test_the_kernel_has_the_terms_the_reference_found(case, option):
    res = deviations(case["t"], case["states"]["trajectory"], case["compiled"], case["L"])
    assert res["dxdt"] < RTOL
    off = deviations(case["t"], case["states"]["trajectory"], case["compiled"], case["L"],
                     **{option: False})
    assert off["dxdt"] > 1e3 * RTOL, (option, off["dxdt"])
