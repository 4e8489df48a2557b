"""The model record and the integrator seam (issue 19 item 1).

The compiled model is one typed record (``railwear.dynamics.model.Model``) whose fields are the
right-hand side's arguments in order; the simulation advances it through an integrator object
(``railwear.dynamics.integrators``), so a second scheme plugs in without touching ``rhs``.
"""

from __future__ import annotations

import dataclasses
import inspect

import numpy as np
import pytest

from railwear.dynamics import model as m
from railwear.dynamics.integrators import INTEGRATORS, ExplicitRK4, Run, integrator
from railwear.dynamics.simulate import build, simulate
from railwear.errors import InputError
from railwear.scenario import Scenario

SHORT = Scenario(curve_length_m=30.0, creep="polach", irregularities="none")


def test_model_fields_are_the_rhs_arguments_in_order():
    """The record's fields are, by name and count, rhs's parameters between (t, x, dxdt) and
    (rec, record, work, cand) — the order the compiled calls unpack ``Model.args`` in — and
    those of rk4_advance after its run arguments."""
    names = [f.name for f in dataclasses.fields(m.Model)]
    rhs_params = list(inspect.signature(m.rhs.py_func).parameters)[3:-4]
    adv_params = list(inspect.signature(m.rk4_advance.py_func).parameters)[11:]
    assert len(names) == len(rhs_params) == len(adv_params) == 25
    assert rhs_params == adv_params
    # the readable names map one to one onto the kernel's short ones
    short = {"params": "P", "layout": "L", "nodes_x_m": "lay_x", "nodes_curvature_1pm": "lay_k",
             "nodes_superelevation_m": "lay_s", "nodes_gauge_m": "lay_g", "irr_x0_m": "irr_x0",
             "irr_dx_m": "irr_dx", "irr_table": "irr_tab", "table_left": "tabL",
             "count_left": "cntL", "table_right": "tabR", "count_right": "cntR",
             "table_geometry": "tab_geo", "track_params": "trk_par", "s_start_m": "s_start"}
    assert [short.get(n, n) for n in names] == rhs_params


def test_model_changes_are_copies():
    b = build(SHORT)
    mod = b.model
    fast = mod.with_param(m.P_V, 20.0)
    assert fast.speed_ms == 20.0 and mod.speed_ms == pytest.approx(SHORT.speed_kmh / 3.6)
    _ = mod.args  # built once and kept: a changed record builds its own
    assert fast.args[0][m.P_V] == 20.0 and mod.args[0][m.P_V] != 20.0
    assert dataclasses.replace(mod, s_start_m=3.0).args[-1] == 3.0 != mod.args[-1]
    curve = mod.on_constant_curve(1 / 300, 0.1, 1.45, -1.0)
    assert curve.nodes_curvature_1pm.tolist() == [1 / 300, 1 / 300]
    assert curve.cant_sign == -1.0 and not np.any(curve.irr_table)
    assert mod.nodes_x_m.size > 2  # the original is untouched
    assert curve.elem_f is mod.elem_f  # unchanged arrays are shared
    assert "wheelsets" in repr(mod) and len(repr(b).splitlines()) == 1


class _CountingRK4:
    """A second integrator through the seam: RK4 in spans of at most 7 steps, counting them."""

    name = "counting-rk4"
    description = "RK4 in short sub-spans (test)"

    def __init__(self):
        self.calls = 0

    def advance(self, model, run: Run, step_to: int) -> None:
        inner = ExplicitRK4()
        while run.step < min(step_to, run.n_steps) and not run.stopped:
            self.calls += 1
            inner.advance(model, run, min(run.step + 7, step_to))


def test_an_integrator_plugs_in_through_the_seam():
    """simulate(solver=...) runs the model with the given scheme; RK4 in sub-spans gives the
    numbers of RK4 in one span exactly (the scratch carries the warm starts across)."""
    ref = simulate(SHORT, max_time_s=0.3)
    solver = _CountingRK4()
    alt = simulate(SHORT, max_time_s=0.3, solver=solver)
    assert solver.calls > 10
    np.testing.assert_array_equal(alt.Y_N, ref.Y_N)
    np.testing.assert_array_equal(alt.tgamma_wheel_N, ref.tgamma_wheel_N)
    assert alt.extra["integrator"] == "counting-rk4" and ref.extra["integrator"] == "rk4"


def test_integrator_registry():
    assert integrator("rk4") is INTEGRATORS["rk4"]
    with pytest.raises(InputError, match="integrator: 'euler' is not one of rk4"):
        integrator("euler")


# ---------------------------------------------------------------- one creep vocabulary
def test_creep_models_are_one_registry():
    """Every creep spelling derives from conventions.CreepModel: the user's names, the codes
    the kernels dispatch on (unique), the provenance descriptions and the wear methods."""
    from railwear.contact.wear import WEAR_METHODS
    from railwear.conventions import CREEP_MODELS, CreepModel

    assert CREEP_MODELS == ("fastsim", "fastrip", "polach", "linear")
    assert len({int(c) for c in CreepModel}) == 4
    assert CreepModel.of("fast") is CreepModel.POLACH
    assert CreepModel.of(" FaStRip ").label == "fastrip"
    with pytest.raises(InputError, match="creep: 'kalker' is not one of"):
        CreepModel.of("kalker")
    assert CreepModel.FASTSIM.description((10, 10)) == "fastsim 10x10 (parabolic bound)"
    assert {name: (int(code), ell) for name, (code, ell) in WEAR_METHODS.items()} == {
        "fastrip": (int(CreepModel.FASTRIP), False), "fastsim": (int(CreepModel.FASTSIM), False),
        "fastsim-elliptic": (int(CreepModel.FASTSIM), True)}


@pytest.mark.parametrize("creep", ["polach", "fastsim", "fastrip", "linear"])
def test_the_kernel_dispatches_on_the_registry_code(creep):
    """wheelset_contact.creep_forces with P[P_CREEP] = CreepModel.of(name) computes that
    model's forces (each law called directly, on one patch: exact)."""
    from railwear.contact.fastrip import fastrip_forces
    from railwear.contact.fastsim import fastsim_forces
    from railwear.contact.kalker import kalker_coefficients, linear_forces
    from railwear.contact.polach import polach_forces_kalker
    from railwear.conventions import CreepModel
    from railwear.dynamics import wheelset_contact as wc

    P = build(SHORT).model.with_param(m.P_CREEP, float(CreepModel.of(creep))).params
    a, b, fn, xi, eta, phi = 6e-3, 4e-3, 60e3, 1e-3, -2e-3, 0.5
    c11, c22, c23 = kalker_coefficients(a / b, P[m.P_NU])[:3]
    got = wc.creep_forces(a, b, fn, xi, eta, phi, c11, c22, c23, P)
    g, nu, mu, nx, ny = P[m.P_GMOD], P[m.P_NU], P[m.P_MU], int(P[m.P_FNX]), int(P[m.P_FNY])
    want = {"polach": lambda: polach_forces_kalker(a, b, fn, g, mu, xi, eta, phi, 1.0, 1.0,
                                                   c11, c22, c23),
            "fastsim": lambda: fastsim_forces(a, b, fn, g, nu, mu, xi, eta, phi, nx, ny, False),
            "fastrip": lambda: fastrip_forces(a, b, fn, g, nu, mu, xi, eta, phi, nx, ny),
            "linear": lambda: linear_forces(a, b, g, nu, xi, eta, phi)}[creep]()
    assert tuple(got) == tuple(want)


def test_no_index_constant_of_the_model_outside_the_kernel():
    """The model is addressed by field name: no positional ARG_* index exists, and no module
    builds or unpacks the argument tuple by position outside dynamics/model.py."""
    import pathlib
    import re

    root = pathlib.Path(__file__).resolve().parents[2]
    assert not hasattr(m, "ARG_P") and not hasattr(m, "ARG_MASS")
    paths = [p for d in ("src", "tests", "benchmarks") for p in (root / d).rglob("*.py")
             if p != pathlib.Path(__file__).resolve()]
    assert len(paths) > 50
    for path in paths:
        text = path.read_text()
        assert not re.search(r"\bARG_[A-Z]", text), path
        assert '["args"]' not in text, path
