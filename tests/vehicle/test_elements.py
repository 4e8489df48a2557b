"""Compiled element kernels (``railwear.vehicle.elements.element_forces``) against their
plain-Python twins over the readable force laws, and the laws' limit cases.

Random relative motions around every element row of both bundled vehicles (each row's own
parameters, so the real clearances, preloads and stops are crossed); tolerance rel 1e-12 of
the largest output (the two differ only in the order of floating-point operations).
"""

from __future__ import annotations

import numpy as np
import pytest

from railwear.vehicle.assembly import E_DIR, E_TYPE, T_TABLE_STOP
from railwear.vehicle.elements import element_forces, element_forces_reference, table_stop_force
from railwear.vehicle.parameters import load_vehicle


@pytest.mark.parametrize("name", ["sgnss_y25", "sgnss_y25_guided", "manchester_v1"])
def test_compiled_kernels_match_their_references(name):
    vm = load_vehicle(name).model()
    rng = np.random.default_rng(7)
    checked = set()
    for r in range(vm.elem_i.shape[0]):
        typ, direction = int(vm.elem_i[r, E_TYPE]), int(vm.elem_i[r, E_DIR])
        p = vm.elem_f[r, 3:].copy()
        for _ in range(20):
            # displacements up to +-60 mm (inside and beyond the clearances and stops),
            # velocities up to +-0.1 m/s, rotations up to +-20 mrad, sliders near the motion
            d = rng.uniform(-0.06, 0.06, 3)
            v = rng.uniform(-0.1, 0.1, 3)
            a = rng.uniform(-0.02, 0.02, 3)
            w = rng.uniform(-0.1, 0.1, 3)
            s1, s2 = d[1] + rng.uniform(-1e-3, 1e-3), d[2] + rng.uniform(-1e-3, 1e-3)
            q = rng.uniform(0.0, 1.0e5)
            out = element_forces(typ, direction, *d, *v, *a, *w, p, s1, s2, q, 4.0)
            F, M, rates, rec = element_forces_reference(typ, direction, d, v, a, w, p, s1, s2,
                                                        q, 4.0)
            ref = np.array(list(F) + list(M) + list(rates) + [rec])
            got = np.array(out)
            scale = max(np.abs(ref).max(), 1e-9)
            np.testing.assert_allclose(got, ref, rtol=0, atol=1e-12 * scale,
                                       err_msg=f"{name} row {r} type {typ}")
        checked.add(typ)
    expected = {"manchester_v1": {0, 1, 4}, "sgnss_y25_guided": {2, 3, 5, 6, 7, 8},
                "sgnss_y25": {2, 3, 5, 7, 8}}[name]  # the study's primary: stops, no guide
    assert checked == expected


def test_table_stop_limits_and_symmetry():
    """Manchester lateral bump stop: 0 N inside 25 mm, the tabulated 3 730 N at 40 mm, linear
    between the points, odd in the deflection (force on A opposes d), extrapolated beyond
    65 mm with the last segment's slope."""
    vm = load_vehicle("manchester_v1").model()
    row = [r for r in range(vm.elem_i.shape[0]) if vm.elem_i[r, E_TYPE] == T_TABLE_STOP][0]
    p = vm.elem_f[row, 3:]
    assert table_stop_force(0.02, p) == 0.0 and table_stop_force(-0.025, p) == 0.0
    assert table_stop_force(0.040, p) == pytest.approx(-3730.0)
    assert table_stop_force(-0.0425, p) == pytest.approx(0.5 * (3730.0 + 6870.0))
    slope = (230000.0 - 29200.0) / 0.005
    assert table_stop_force(0.066, p) == pytest.approx(-(230000.0 + slope * 0.001))
    for d in np.linspace(-0.07, 0.07, 29):
        assert table_stop_force(d, p) == pytest.approx(-table_stop_force(-d, p))


def test_linear_spring_damper_limits():
    """Zero motion gives the static preload only; the force is linear in d and v."""
    p = np.zeros(24)
    p[:7] = (1e6, 2e6, 3e6, 10.0, 20.0, 30.0, 5e4)
    f0 = element_forces(0, -1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, p, 0.0, 0.0, 0.0, 4.0)
    assert f0[:3] == (0.0, 0.0, 5e4)
    f = element_forces(0, -1, 1e-3, 2e-3, 3e-3, 0.1, 0.2, 0.3, 0, 0, 0, 0, 0, 0, p, 0.0, 0.0,
                       0.0, 4.0)
    np.testing.assert_allclose(f[:3], (-1e3 - 1.0, -4e3 - 4.0, 5e4 - 9e3 - 9.0), rtol=1e-14)


def test_the_type_registry_says_what_each_law_reads_and_integrates():
    """railwear.vehicle.element_types: per type, READS_ROTATIONS is 1 exactly for the laws
    whose forces move with the relative rotations and their rates, and no law returns more
    slider rates than its SLIDER_STATES (the kernels index these arrays, not bare codes);
    every law of the three bundled vehicles is checked on random motions."""
    from railwear.vehicle.element_types import BY_CODE, READS_ROTATIONS, SLIDER_STATES

    rng = np.random.default_rng(11)
    seen = set()
    for name in ("sgnss_y25", "sgnss_y25_guided", "manchester_v1"):
        vm = load_vehicle(name).model()
        for r in range(vm.elem_i.shape[0]):
            typ, direction = int(vm.elem_i[r, E_TYPE]), int(vm.elem_i[r, E_DIR])
            p = vm.elem_f[r, 3:].copy()
            d, v = rng.uniform(-0.01, 0.01, 3), rng.uniform(-0.1, 0.1, 3)
            a, w = rng.uniform(-0.02, 0.02, 3), rng.uniform(-0.1, 0.1, 3)
            s1, s2 = d[1] + 1e-4, d[2] - 1e-4
            base = np.array(element_forces(typ, direction, *d, *v, *a, *w, p, s1, s2, 5e4, 4.0))
            turned = np.array(element_forces(typ, direction, *d, *v, *(a + 0.01), *(w + 0.05),
                                             p, s1, s2, 5e4, 4.0))
            moves = bool(np.any(np.abs(turned[:6] - base[:6]) > 1e-9 * (1 + np.abs(base[:6]))))
            assert moves == bool(READS_ROTATIONS[typ]), (name, BY_CODE[typ].name)
            # slider rates only for the states the type has (a law without friction: none)
            assert np.count_nonzero(base[6:8]) <= SLIDER_STATES[typ], (name, BY_CODE[typ].name)
            seen.add(typ)
    assert seen == set(BY_CODE)  # every type of the registry is used by a bundled vehicle
