"""Linear stability on straight track (issue 10 item 3): the critical speed of the Manchester
benchmark's Vehicle 1 (``manchester_v1``, S1002/60E1 1:40, 1.435 m, Kalker's linear creep) from
the eigenvalues, held to the kinematic (Klingel) wavelengths and to the free response of the
full nonlinear model just below and just above it (docs/linear-stability.md)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from railwear.dynamics.curving import equilibrium_residual
from railwear.dynamics.modes import klingel_wavelength_m
from railwear.dynamics.stability import (
    critical_speed,
    free_response,
    least_damped_hunting,
    local_conicity,
    oscillation_fit,
    running_gear_share,
    straight_track,
)
from railwear.errors import InputError, SolverError
from railwear.scenario import Scenario

#: measured 2026-12-15 (docs/linear-stability.md): 279.16 km/h, 4.556 Hz, 17.02 m (274.93 km/h
#: before that day's kernel corrections: the contact point of a yawed wheel, the layout rates)
V_CRIT_KMH = 279.16


@pytest.fixture(scope="module")
def track():
    """manchester_v1 on ideal straight track, linear creep, its equilibrium at 100 km/h."""
    return straight_track("manchester_v1")


@pytest.fixture(scope="module")
def crit(track):
    return critical_speed(track)


def test_equilibrium_holds_at_every_speed(track):
    """The equilibrium found at 100 km/h, its spins scaled with the speed, is an equilibrium at
    300 and 500 km/h (largest generalised force below 5 N); without the scaling it is not
    (thousands of N m on the spins): the speed scaling of the module docstring."""
    L = track.layout
    for vk in (300.0, 500.0):
        v = vk / 3.6
        assert np.max(np.abs(equilibrium_residual(track.state_at(v), track.model_at(v)))) < 5.0
    x = track.state_at(300 / 3.6)
    x[L.spin:L.spin + L.nw] = track.state[L.spin:L.spin + L.nw]
    assert np.max(np.abs(equilibrium_residual(x, track.model_at(300 / 3.6)))) > 1e3


def test_critical_speed_is_bogie_hunting_at_the_kinematic_wavelength(track, crit):
    """The least-damped hunting mode's real part crosses zero at 279.2 km/h (measured 279.16;
    held to 1 %, a regression figure of this profile pair and gauge): negative 1 km/h below,
    positive 1 km/h above. The mode is the bogies' lateral-yaw motion (frames and wheelsets
    hold > 80 % of its mass-weighted norm, led by a frame's or a wheelset's lateral
    displacement) and its wavelength at V_c (17.0 m) lies between the kinematic (Klingel)
    wavelengths of a free wheelset (11.2 m) and of a rigid bogie of half wheelbase 1.28 m
    (22.2 m) at the conicity of the linearised contact (0.108): the bogie's primary suspension
    is neither rigid nor free."""
    assert crit.speed_kmh == pytest.approx(V_CRIT_KMH, rel=0.01)
    assert abs(crit.mode.eigenvalue.real) < 1e-3
    below = least_damped_hunting(track, (crit.speed_kmh - 1.0) / 3.6).eigenvalue.real
    above = least_damped_hunting(track, (crit.speed_kmh + 1.0) / 3.6).eigenvalue.real
    assert below < 0.0 < above
    assert running_gear_share(crit.mode) > 0.8
    top = crit.dominant[0][0]
    assert top.startswith(("frame", "wheelset")) and top.endswith("_y")
    assert crit.wavelength_m == pytest.approx(crit.speed_ms / crit.frequency_hz, rel=1e-12)
    lam = local_conicity(track)
    assert 0.05 < lam < 0.3
    r0, b0 = 0.46, 0.75
    free = klingel_wavelength_m(r0, b0, lam)
    rigid = klingel_wavelength_m(r0, b0, lam, half_wheelbase_m=1.28)
    assert free < crit.wavelength_m < rigid
    assert crit.to_dict()["critical_speed_kmh"] == crit.speed_kmh


@pytest.mark.parametrize("factor, lateral_m, grows", [(0.9, 1e-4, False), (1.1, 1e-6, True)])
def test_time_domain_matches_the_eigenvalue(track, crit, factor, lateral_m, grows):
    """Free response of the full nonlinear model (RK4, 0.2 ms, 4 s) from the equilibrium with
    every wheelset moved laterally: it decays at 0.9 V_c and grows at 1.1 V_c, at the rate and
    frequency of the least-damped eigenvalue there: rate within 0.03 1/s, frequency within
    0.3 % (measured: -1.0717 vs -1.0701 1/s and 4.3067 vs 4.3089 Hz at 251.2 km/h; +0.9860 vs
    +0.9849 1/s and 4.7598 vs 4.7608 Hz at 307.1 km/h).

    The disturbance keeps the wheelset within 0.1 mm of the centre (0.1 mm decaying, 1 um
    growing to 0.04 mm in the window): the centred wheel's S1002/60E1 contact jumps from the
    tread to the flange root about 0.25 mm off centre, and larger motions are not linear
    (docs/linear-stability.md). The tolerance is ten times the measured difference, whose
    sources are the better-damped modes still present in the window (the anti-phase bogie mode
    0.09 1/s more damped, the carbody modes), the slight change of the tread's slope from one
    0.05 mm table cell to the next, the fit and the central-difference Jacobian; it is small
    against what it guards: 1 km/h of speed moves the rate by 0.04 1/s, and linearising about
    the start state of ``simulate.build`` instead of the equilibrium moves it by about
    1 1/s."""
    v = factor * crit.speed_ms
    mode = least_damped_hunting(track, v)
    t, y = free_response(track, v, lateral_m=lateral_m, duration_s=4.0)
    assert np.max(np.abs(y)) <= 1e-4
    fit = oscillation_fit(t, y, t_start_s=0.5)
    assert (fit.rate_1ps > 0.0) is grows
    assert (mode.eigenvalue.real > 0.0) is grows
    assert fit.rate_1ps == pytest.approx(mode.eigenvalue.real, abs=0.03)
    assert fit.frequency_hz == pytest.approx(mode.frequency_hz, rel=0.003)


def test_a_finite_disturbance_below_the_linear_critical_speed_does_not_decay(track, crit):
    """At 0.9 V_c a 0.5 mm disturbance (beyond the contact jump at about 0.25 mm) does not
    decay: the wheelsets settle on a hunting limit cycle of several mm (measured 7.5 mm half
    peak-to-peak, flange contact): the linear critical speed bounds the stability of small
    disturbances only (subcritical bifurcation; docs/linear-stability.md)."""
    t, y = free_response(track, 0.9 * crit.speed_ms, lateral_m=5e-4, duration_s=4.0)
    assert 0.5 * np.ptp(y[t > 3.0]) > 2e-3


def test_oscillation_fit_recovers_a_known_oscillation():
    """A damped (and a growing) sinusoid with a slow drift (0.6 Hz, as the carbody's lateral
    mode) and a non-uniform time grid: rate and frequency recovered to 0.1 %."""
    rng = np.random.default_rng(1)
    t = np.sort(rng.uniform(0.0, 4.0, 4000))
    for sigma in (-1.2, 0.8):
        y = 1e-5 * np.exp(sigma * t) * np.cos(2 * math.pi * 4.5 * t + 0.3) \
            + 2e-7 * np.exp(-0.8 * t) * np.sin(2 * math.pi * 0.6 * t)
        fit = oscillation_fit(t, y, t_start_s=0.2)
        assert fit.rate_1ps == pytest.approx(sigma, rel=1e-3)
        assert fit.frequency_hz == pytest.approx(4.5, rel=1e-3)
        assert fit.n_extrema > 30


def test_inputs_are_checked(track):
    """Curved or canted track, a reversed speed range, a malformed record and a signal that
    does not oscillate are refused with the field named; a range without a crossing (or
    starting above it) is a SolverError."""
    with pytest.raises(InputError, match="radius_m"):
        straight_track(Scenario(vehicle="manchester_v1", radius_m=3000.0))
    with pytest.raises(InputError, match="superelevation_m"):
        straight_track(Scenario(vehicle="manchester_v1", radius_m=math.inf,
                                superelevation_m=0.05))
    with pytest.raises(InputError, match="v_max_kmh"):
        critical_speed(track, v_min_kmh=300.0, v_max_kmh=200.0)
    with pytest.raises(InputError, match="n_scan"):
        critical_speed(track, n_scan=1)
    with pytest.raises(SolverError, match="stable from"):
        critical_speed(track, v_min_kmh=100.0, v_max_kmh=200.0, n_scan=3)
    with pytest.raises(SolverError, match="already unstable"):
        critical_speed(track, v_min_kmh=300.0, v_max_kmh=400.0, n_scan=3)
    with pytest.raises(InputError, match="lateral_m"):
        free_response(track, 50.0, lateral_m=0.0, duration_s=1.0)
    t = np.linspace(0.0, 1.0, 100)
    with pytest.raises(InputError, match="equal length"):
        oscillation_fit(t, t[:-1])
    with pytest.raises(InputError, match="extrema"):
        oscillation_fit(t, t**2)
    with pytest.raises(InputError, match="t_start_s"):
        oscillation_fit(t, np.sin(40 * t), t_start_s=2.0)
