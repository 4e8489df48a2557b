"""Linear modes about the steady curving state (issue 8 item 4): the kinematic wavelengths, the
linearisation held to the nonlinear time integration, and the stability of the normal track's
steady state."""

from __future__ import annotations

import math

import numpy as np
import pytest

from railwear.dynamics import model as m
from railwear.dynamics.curving import steady_curving
from railwear.dynamics.modes import dof_names, klingel_wavelength_m, linear_modes, linearise
from railwear.scenario import Scenario


@pytest.fixture(scope="module")
def released():
    """The study's normal track (375 m, S 0.080 m, 51 km/h), friction released, the guided Y25
    (its modes are well separated: the study's primary adds box-pitch modes at 11 Hz with a
    damping ratio near 1e-3, which perturb a free decay of the carbody mode)."""
    return steady_curving(Scenario(vehicle="sgnss_y25_guided", creep="fast"),
                          friction="released")


def test_klingel_wavelengths():
    """Free wheelset 2 pi sqrt(r0 b0 / lambda_e): r0 0.46 m, b0 0.75 m, lambda_e 0.24 gives
    7.53 m (docs/vehicle-track.md 11.6); a rigid bogie of a+ = 0.9 m is longer by
    sqrt(1 + 1.2^2) = 1.562; invalid inputs are refused."""
    w = klingel_wavelength_m(0.46, 0.75, 0.24)
    assert w == pytest.approx(2 * math.pi * math.sqrt(0.46 * 0.75 / 0.24), rel=1e-12)
    assert w == pytest.approx(7.533, abs=1e-3)
    assert klingel_wavelength_m(0.46, 0.75, 0.24, 0.9) / w == pytest.approx(
        math.sqrt(1 + 1.2**2), rel=1e-12)
    with pytest.raises(ValueError):
        klingel_wavelength_m(0.46, 0.75, 0.0)


def test_linearisation_predicts_a_free_decay_of_the_nonlinear_model(released):
    """The carbody's lateral mode of the linearised model (about 2.1 Hz, damping ratio about
    0.04) against a free decay of the full nonlinear model (RK4, 0.2 ms) started from the
    steady state with the carbody displaced by 0.1 mm: frequency within 2 %, decay rate within
    10 % (measured 0.2 % and 1.6 %; the decay rate is fitted over the first 8 peaks, and the
    other modes excited by the displacement perturb it)."""
    modes = linear_modes(released.state, released.model, 51 / 3.6)
    cb = [md for md in modes if md.dominant[0][0] == "carbody_y" and md.frequency_hz > 0.5][0]
    assert 1.0 < cb.frequency_hz < 4.0
    dt = 2e-4
    x = released.state.copy()
    x[0] += 1e-4  # carbody y (state index 0)
    t, y = [], []
    for k in range(400):  # 4 s in 10 ms chunks
        _, _, x = m.integrate_rk4(x, dt, 50, 50, *released.model.args)
        t.append((k + 1) * 50 * dt)
        y.append(x[0] - released.state[0])
    t, y = np.array(t), np.array(y)
    zc = np.where(np.diff(np.sign(y)) != 0)[0]
    f_td = 1.0 / (2.0 * np.mean(np.diff(t[zc])))
    assert f_td == pytest.approx(cb.frequency_hz, rel=0.02)
    peaks = [i for i in range(1, y.size - 1) if abs(y[i]) > abs(y[i - 1])
             and abs(y[i]) >= abs(y[i + 1])][:8]
    rate = np.polyfit(t[peaks], np.log(np.abs(y[peaks])), 1)[0]
    assert rate == pytest.approx(cb.eigenvalue.real, rel=0.10)


def test_linearisation_matches_finite_steps(released):
    """A dx for a small random state change dx (1e-6 m / rad in positions, 1e-5 m/s in rates)
    agrees with f(x + dx) - f(x) of the compiled right-hand side within 1 % (the central-
    difference Jacobian is accurate; what is left is the curvature of the contact law)."""
    A, idx = linearise(released.state, released.model)
    L = released.layout
    assert len(dof_names(L)) == L.nvel
    rng = np.random.default_rng(3)
    d = np.where(idx < L.npos, 1e-6, 1e-5) * rng.standard_normal(idx.size)
    x1 = released.state.copy()
    x1[idx] += d
    out0, rec, work, cand = m.scratch(L)
    out1 = np.empty(L.nstate)
    m.rhs(0.0, released.state, out0, *released.model.args, rec, False, work, cand)
    m.rhs(0.0, x1, out1, *released.model.args, rec, False, work, cand)
    df = (out1 - out0)[idx]
    assert np.linalg.norm(A @ d - df) < 0.01 * np.linalg.norm(df)


def test_steady_state_of_the_normal_track_is_stable(released):
    """Guided Y25: no self-excited mode about the steady state of the normal track at 51 km/h
    (every eigenvalue has a negative real part), with the friction released or with the memory
    of the entry; the oscillation of railwear 0.1 has no counterpart (docs/vehicle-track.md
    11.6). The study's primary (sgnss_y25): stable with the friction released, its least damped
    modes the boxes' pitch with the wheelsets' longitudinal play (11.3 Hz, sigma -0.06 1/s);
    with the friction stuck as the entry leaves it (linearised: each slider a spring), the
    carbody's lateral mode at 2.0 Hz is neutral to within 0.03 1/s (measured +0.029 1/s, a
    doubling time of 24 s, which the friction bounds once a slider leaves its pre-slip range;
    docs/vehicle-track.md 13.6)."""
    memory = steady_curving(Scenario(vehicle="sgnss_y25_guided", creep="fast"))
    for r in (released, memory):
        modes = linear_modes(r.state, r.model, 51 / 3.6)
        assert max(md.eigenvalue.real for md in modes) < 0.0
    stops_released = steady_curving(Scenario(creep="fast"), friction="released")
    modes = linear_modes(stops_released.state, stops_released.model, 51 / 3.6)
    top = max(modes, key=lambda md: md.eigenvalue.real)
    assert top.eigenvalue.real < 0.0 and top.dominant[0][0].endswith("_pitch")
    stops_memory = steady_curving(Scenario(creep="fast"))
    modes = linear_modes(stops_memory.state, stops_memory.model, 51 / 3.6)
    top = max(modes, key=lambda md: md.eigenvalue.real)
    assert abs(top.eigenvalue.real) < 0.05 and top.dominant[0][0] == "carbody_y"
    assert 1.5 < top.frequency_hz < 2.5
