"""Steady-state curving: the nonlinear equilibrium of the vehicle on an ideal curve.

Independent of the time integration, with the same equations (``railwear.dynamics.model.rhs``),
contact tables and creep law as :func:`railwear.dynamics.simulate`: on an ideal curve of
constant radius R and cant S, in the track-following frame every body is at rest, so the state
solves

    M a(q, omega_p, s) = F(q, v = 0, omega_p, s) = 0          (75 equations, 75 unknowns)

for the positions q (71: bodies, axlebox pitch, co-moving track, wheelset x) and the four
wheelset spin perturbations omega_p (their equation is the balance of the wheelset's pitch
moments, i.e. of its longitudinal creep forces). Creep forces depend on the creepages only, so
the steady creepages come from the positions (yaw gives lateral creep, the rolling-radius
difference and the curve give longitudinal creep, the contact angle and the curve give spin).

**Friction elements** (Lenoir faces, side bearers, centre bowls; spring-slider law of
``railwear.vehicle.force_elements``) do not fix their slider positions s in a steady state (any
s with the element below its limit is an equilibrium): they are determined by the loading path.
The solver follows the path of a quasi-static entry into the curve: curvature and cant grow
together (load factor lambda from 0, straight track with the sliders at 0 = the static state the
simulation starts from, to 1) in ``steps`` increments, each increment cut in half where its
equilibrium is not found (continuation). In each increment the sliders follow the
rate-independent return mapping of Coulomb friction (:func:`return_map`: an element stays
stuck, or slides at mu N along its trial direction, or sticks again, or turns, as the increment
asks), which is the n -> infinity limit of the model's friction law and a continuous function
of the positions, so it lives inside the residual. The result states, per element, whether it
ends **stuck** or **sliding at its limit**. A time-domain run that enters the curve through a
transition follows a similar path, with dynamic overshoot and (with irregularities) dither, so
the two agree where the time-domain solution settles (tests/dynamics/test_curving.py).

Newton solve per increment: damped Newton with a forward-difference Jacobian and a
least-squares step, unknowns in mm / mrad and residuals in kN / kN m, a Levenberg-Marquardt
finish (``scipy.optimize.least_squares``, MINPACK lmdif) where Newton stalls at a kink (a
contact, guide face or stop entering its stiff range). The residual is continuous because the
contact tables spread a contact jump over one table cell
(``railwear.contact.tables.table_lookup_fields``); with the nearest-node candidates of
railwear 0.1 the force jumped by up to 46 kN at S1002/60E1's tread contact jump (y about
2.7 mm, where the wheelsets of the leading bogie sit on wide curves), and Newton could not
converge on any curve. Output: per wheelset lateral displacement and angle of attack (positive:
leading end toward the outer rail), per wheel the guiding force Y, load Q, creepages and
T-gamma; the friction state; the provenance.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.optimize import least_squares

from railwear.conventions import parse_rail_inclination
from railwear.dynamics import model as m
from railwear.dynamics.evaluation import GUIDE_SIGN, attack_outward_sign, wear_numbers
from railwear.dynamics.simulate import build, creep_model_name
from railwear.errors import InputError, SolverError
from railwear.provenance import provenance
from railwear.scenario import Scenario
from railwear.vehicle.assembly import StateLayout, slider_groups

__all__ = ["CurvingResult", "steady_curving", "equilibrium_residual"]

#: residual scale [1/N]: forces in kN
_F_SCALE = 1.0e-3
#: unknown scale [1/m]: positions in mm
_Q_SCALE = 1.0e3


@dataclass(frozen=True, repr=False)
class CurvingResult:
    """Steady curving state (module docstring). ``state`` is the full model state (velocities
    zero), ``record`` the model's recorded outputs at it (``railwear.dynamics.model.REC_*``)."""

    scenario: Scenario
    state: np.ndarray
    record: np.ndarray
    outer_side: str
    friction_state: dict[str, list[str]]
    residual_N: float
    iterations: int
    model: m.Model | None = field(repr=False, default=None)
    method: str = ""

    def __repr__(self) -> str:
        """One line at the prompt (not the state and record arrays, issue 22)."""
        s = self.scenario
        try:
            w = self.wear_numbers()["total"]
            lead = self.wheelsets()[0]
            more = (f", lead {lead['lateral_mm']:.2f} mm {lead['attack_outward_mrad']:.2f} mrad"
                    f", wear {w:.2f} N")
        except Exception:  # noqa: BLE001 - a repr never raises
            more = ""
        return (f"CurvingResult(R {s.radius_m:g} m, {s.speed_kmh:g} km/h, S {s.superelevation_m:g}"
                f" m, G {s.gauge_m:g} m, {s.rail_inclination}, {s.vehicle}; residual "
                f"{self.residual_N:.3g} N{more})")

    @property
    def outward_sign(self) -> float:
        return attack_outward_sign(self.outer_side)

    @property
    def layout(self) -> StateLayout:
        """The state and record layout of the model (``railwear.vehicle.assembly``)."""
        return self.model.state_layout

    def wheelsets(self) -> list[dict]:
        x, rec = self.state, self.record
        L = self.layout
        outer = 1 if self.outer_side == "right" else 0
        out = []
        for w in range(L.nw):
            wheels = []
            for side in (outer, 1 - outer):
                i = 2 * w + side
                ic = L.rec_creep + 3 * i
                fy = rec[L.rec_y + i]
                wheels.append({
                    "side": "outer" if side == outer else "inner",
                    "rail": "right" if side == 1 else "left",
                    # guiding force: the rail pushes the wheel toward the track centre
                    "Y_N": float(GUIDE_SIGN[side] * fy),
                    "lateral_force_N": float(fy),
                    "Q_N": float(rec[L.rec_q + i]),
                    "creepages": {"xi": float(rec[ic]), "eta": float(rec[ic + 1]),
                                  "spin_per_m": float(rec[ic + 2])},
                    "tgamma_N": float(rec[L.rec_tgw + i]),
                })
            out.append({
                "index": w,
                "lateral_mm": float(x[L.ws + 4 * w] * 1e3),
                "attack_outward_mrad": float(self.outward_sign * x[L.ws + 4 * w + 3] * 1e3),
                "wheels": wheels,
            })
        return out

    def wear_numbers(self) -> dict[str, float]:
        """The leading wheelset's wear number per zone [N] in the steady state (its T-gamma
        per contact, zoned by contact angle as in the time-domain evaluation,
        ``railwear.dynamics.evaluation.wear_numbers``, the scenario's ``wear_zone_rule``):
        {inner_tread, outer_tread,
        outer_flange, inner_flange, total}."""
        rp = self.layout.rec_patch
        patch = self.record[rp:rp + 2 * m.NC * m.NPF].reshape(2 * m.NC, m.NPF)
        tg = np.repeat(patch[None, :, m.PF_TG], 2, axis=0)
        ang = np.repeat(patch[None, :, m.PF_ANG], 2, axis=0)
        s_w = np.repeat(patch[None, :, m.PF_S], 2, axis=0)
        side = np.array([0] * m.NC + [1] * m.NC)
        return wear_numbers(np.array([0.0, 1.0]), tg, ang, side, (0.0, 1.0), self.outer_side,
                            self.scenario.wear_zone, wheel_s_m=s_w,
                            rail_inclination_rad=parse_rail_inclination(
                                self.scenario.rail_inclination))

    def yaw_balance(self) -> list:
        """What turns each wheelset and bogie frame in this steady state, by source
        (``railwear.dynamics.yaw_balance``: the creep forces, each element group, inertial
        terms; outward sense)."""
        from railwear.dynamics.yaw_balance import yaw_balance
        from railwear.vehicle.parameters import load_vehicle

        return yaw_balance(self.state, self.model, load_vehicle(self.scenario.vehicle).model(),
                           self.outer_side)

    def to_dict(self) -> dict:
        s = self.scenario
        wear = self.wear_numbers()
        return {"wheelsets": self.wheelsets(), "friction_state": self.friction_state,
                "yaw_balance": [b.to_dict() for b in self.yaw_balance()],
                "wear_number_N": {k: wear[k] for k in ("inner_tread", "outer_tread",
                                                       "outer_flange", "total")},
                "residual_N": self.residual_N, "iterations": self.iterations,
                "provenance": provenance(s.to_dict(), seed=s.seed, parameter_set=s.vehicle)
                | {"creep_model": creep_model_name(s), "method": self.method},
                "inputs": s.echo()}


def _friction_groups(model: m.Model) -> list[tuple[list[int], float]]:
    """The friction elements as (slider components within the sliders, pre-slip travel e_slip
    [m; rad for the centre bowls' yaw]), from the model's element tables."""
    return slider_groups(model.elem_i, model.elem_f, model.state_layout.fric)


def friction_element_names(vm) -> list[str]:
    """A name per friction element in slider order: the group name and its instance (wheelset
    and side per axlebox, bogie and side per bogie side, bogie per bogie)."""
    names = []
    for g in vm.groups:
        if g.slip_displacement != g.slip_displacement:  # nan: no sliders
            continue
        for r in g.rows:
            b = vm.bodies[int(vm.elem_i[r, 2])]
            if g.per in ("axlebox", "wheelset_side"):
                w = b.index // 2 if b.kind == "axlebox" else b.index
                side = "left" if vm.elem_f[r, 1] > 0 else "right"
                names.append(f"{g.name}_{w}_{side}")
            elif g.per == "bogie_side":
                side = "left" if vm.elem_f[r, 1] > 0 else "right"
                names.append(f"{g.name}_{b.index}_{side}")
            else:
                names.append(f"{g.name}_{b.index}")
    order = np.argsort([int(vm.elem_i[r, 3]) for g in vm.groups
                        if g.slip_displacement == g.slip_displacement for r in g.rows])
    return [names[i] for i in order]


def return_map(u: np.ndarray, s_old: np.ndarray, groups: list[tuple[list[int], float]],
               released: bool = False) -> tuple[np.ndarray, list[bool]]:
    """Slider positions after a quasi-static load increment (rate-independent return mapping).

    Each friction element is elastic-perfectly plastic, the n -> infinity limit of the model's
    spring-slider law (``railwear.vehicle.force_elements.friction_2d``): elastic displacement
    e = u - s with |e| <= e_slip, force -F_max e / e_slip. With the trial e_tr = u - s_old of
    the increment (the slider held),

        s = s_old                                   if |e_tr| <= e_slip   (stuck)
        s = u - e_slip e_tr / |e_tr|                otherwise   (sliding at mu N, along e_tr)

    (backward-Euler return mapping of Coulomb friction; Simo & Hughes, Computational
    Inelasticity, 1998, ch. 1-2). s is a continuous function of u, and an element that slid in
    an earlier increment sticks again, or slides in a new direction (a 2-D face turns), as its
    load asks. Returns s and per element whether it is at its limit (sliding)."""
    if released:
        # the dither limit: every slider follows its element (s = u), no friction force
        return u.copy(), [False] * len(groups)
    s = s_old.copy()
    flags = []
    for comps, lim in groups:
        e = u[comps] - s_old[comps]
        ae = float(np.sqrt(np.sum(e * e)))
        if ae > lim:
            s[comps] = u[comps] - lim * e / ae
        flags.append(ae >= lim * (1.0 - 1e-6))
    return s, flags


class _Increment:
    """Wraps the compiled right-hand side for the equilibrium solve of one load increment."""

    def __init__(self, x0: np.ndarray, model: m.Model, s_old: np.ndarray,
                 released: bool = False):
        self.model = model
        self.released = released
        self.mass = model.mass
        L = self.L = model.state_layout
        self.x = x0.copy()
        self.x[L.npos:2 * L.npos] = 0.0
        self.s_old = s_old.copy()
        self.groups = _friction_groups(model)
        # unknowns: positions (except rigid-track DOFs) and the spin perturbations
        free_pos = [i for i in range(L.npos) if self.mass[i] < 1e20]
        self.pos_idx = np.array(free_pos, dtype=np.int64)
        self.spin_idx = np.arange(L.spin, L.spin + L.nw)
        self.eq_idx = np.concatenate((self.pos_idx, np.arange(L.npos, L.nvel)))
        self.dxdt, self.rec, self.work, self.cand = m.scratch(L)

    def unpack(self, z: np.ndarray) -> np.ndarray:
        x = self.x.copy()
        npos = self.pos_idx.size
        x[self.pos_idx] = z[:npos] / _Q_SCALE
        x[self.spin_idx] = z[npos:]
        return x

    def pack(self, x: np.ndarray) -> np.ndarray:
        return np.concatenate((x[self.pos_idx] * _Q_SCALE, x[self.spin_idx]))

    def forces(self, x: np.ndarray, record: bool = False) -> np.ndarray:
        self.rec[:] = 0.0
        m.rhs(0.0, x, self.dxdt, *self.model.args, self.rec, record, self.work, self.cand)
        acc = self.dxdt[self.L.npos:self.L.npos + self.L.nvel]
        return acc * self.mass

    def place_sliders(self, x: np.ndarray) -> tuple[np.ndarray, list[bool]]:
        """The state with the sliders returned-mapped from the increment's start."""
        self.forces(x, record=True)
        L = self.L
        u = self.rec[L.rec_fu:L.rec_fu + L.nfric_states].copy()
        s, flags = return_map(u, self.s_old, self.groups, self.released)
        x[L.fric:L.fric + L.nfric_states] = s
        return x, flags

    def residual(self, z: np.ndarray) -> np.ndarray:
        f = self.forces(self.place_sliders(self.unpack(z))[0])
        return f[self.eq_idx] * _F_SCALE


def equilibrium_residual(x: np.ndarray, model: m.Model) -> np.ndarray:
    """Generalised forces [N, N m] at state ``x`` with zero velocities (the steady residual)."""
    L = model.state_layout
    mod = _Increment(x, model, x[L.fric:L.nstate])
    return mod.forces(mod.x)


def _newton(mod: _Increment, z: np.ndarray, tol: float, max_iter: int = 8,
            max_step: float = 2.0) -> tuple[np.ndarray, int]:
    """Damped Newton on the scaled residual: forward-difference Jacobian (step 1e-5 mm or
    mrad), least-squares step (robust where a contact, guide or stop leaves its stiff range),
    the step capped at ``max_step`` (mm, mrad), backtracking until |r| decreases. Returns the
    solution and the number of residual evaluations."""
    nfev = 0
    r = mod.residual(z)
    nfev += 1
    h = 1e-5
    for _ in range(max_iter):
        norm = float(np.max(np.abs(r)))
        if norm < tol:
            break
        J = np.empty((r.size, z.size))
        for i in range(z.size):
            zz = z.copy()
            zz[i] += h
            J[:, i] = (mod.residual(zz) - r) / h
        nfev += z.size
        dz = np.linalg.lstsq(J, -r, rcond=1e-12)[0]
        big = float(np.max(np.abs(dz)))
        if big > max_step:
            dz *= max_step / big
        t = 1.0
        for _ls in range(12):
            zt = z + t * dz
            rt = mod.residual(zt)
            nfev += 1
            if np.all(np.isfinite(rt)) and np.linalg.norm(rt) < np.linalg.norm(r):
                break
            t *= 0.5
        z, r = zt, rt
    res = float(np.max(np.abs(r)))
    if tol <= res < 50.0 * tol:
        # Newton stalls near the solution at the kinks of a contact, guide face or stop:
        # finish with Levenberg-Marquardt (MINPACK, Jacobian-scaled; scipy's finite-difference
        # Jacobian is not counted in max_nfev, so 100 evaluations are about 7 600 residuals).
        # Far from the solution the caller cuts the load increment instead.
        sol = least_squares(mod.residual, z, method="lm", x_scale="jac", xtol=1e-15,
                            ftol=1e-15, gtol=1e-15, max_nfev=100)
        nfev += int(sol.nfev)
        if np.max(np.abs(sol.fun)) < np.max(np.abs(r)):
            z = sol.x
    return z, nfev


def _follow(x: np.ndarray, s_old: np.ndarray, model_at, memory_at, steps: int, tol: float,
            min_increment: float, released: bool, verbose: bool, progress=None):
    """Continuation in a load factor lambda from 0 to 1 (``model_at(lambda)`` the model
    at lambda) in ``steps`` increments, each cut in half where its equilibrium is not found.
    The friction memory is carried along the path (the sliders of the last equilibrium), or,
    with ``memory_at``, is ``memory_at(lambda)``. Returns (state, sliders, per-element limit
    flags, residual evaluations, the last increment's model)."""
    iterations = 0
    at_limit: list[bool] = []
    mod = None
    r = np.array([np.inf])
    lam, dlam, lam_prev = 0.0, 1.0 / steps, 0.0
    while True:
        ref = s_old if memory_at is None else memory_at(lam)
        mod = _Increment(x, model_at(lam), ref, released)
        # the first increment is the static state on the straight: its start (simulate.build)
        # balances each box on its guide with the coil shear but not the box's pitch, which a
        # soft guide leaves to the springs (about 0.1 rad at 1 MN/m): more capped steps there
        z, nfev = _newton(mod, mod.pack(mod.x), tol, max_iter=STATIC_MAX_ITER if lam == 0.0
                          else 8)
        iterations += nfev
        r = mod.residual(z)
        # the path's intermediate states only carry the friction memory forward: they are
        # accepted at 10 tol (0.5 % of a wheel load by default), the final state at tol
        ok = bool(np.all(np.isfinite(r))) and float(np.max(np.abs(r))) < (
            tol if lam >= 1.0 else 10.0 * tol)
        if verbose:
            print(f"load {lam:.4f} (increment {dlam:.4f}): residual "
                  f"{np.max(np.abs(r)) / _F_SCALE:.3g} N, {nfev} evaluations; wheelsets y "
                  f"{np.round(z[[mod.L.ws + 4 * w for w in range(mod.L.nw)]], 3)} mm")
        if ok:
            x, at_limit = mod.place_sliders(mod.unpack(z))
            s_old = x[mod.L.fric:mod.L.nstate].copy()
            if progress is not None:
                progress(lam, iterations)
            if lam >= 1.0:
                return x, s_old, at_limit, iterations, mod
            lam_prev = lam
            dlam = min(1.5 * dlam, 1.0 / steps)
            lam = min(1.0, lam + dlam)
        else:
            if lam == 0.0 or dlam < min_increment:
                raise SolverError(
                    f"steady curving: the solver did not converge at load factor {lam:.4f} "
                    f"(largest residual {np.max(np.abs(r)) / _F_SCALE:.3g} N against the "
                    f"tolerance {tol / _F_SCALE:g} N)")
            # cut the increment back (continuation), from the last converged state
            dlam *= 0.5
            lam = lam_prev + dlam


#: Newton iterations of the steady solver's first increment (the static state), each step capped
#: at 2 mm or mrad (:func:`_newton`)
STATIC_MAX_ITER = 200

#: entry paths of the steady solver (module docstring)
PATHS = ("transition", "uniform")
#: friction treatments of the steady solver (:func:`steady_curving`)
FRICTION_MODES = ("memory", "released")


def _transition_path(full: m.Model, s: Scenario, reach: float):
    """The ``"transition"`` loading path: (default number of increments, one per metre;
    ``model_at(lambda)``, the model with the carbody centre moved, as lambda goes from
    0 to 1, from the earlier of its start position and ``reach`` + 1 m before the entry
    transition to ``reach`` + 5 m past its end: the rear wheelset 5 m into the curve)."""
    x_tr = s.lead_in_m  # start of the entry transition
    s_a = min(full.s_start_m, x_tr - reach - 1.0)
    s_b = x_tr + s.transition_length_m + reach + 5.0
    n_default = max(int(math.ceil(s_b - s_a)), 1)

    def model_at(lam: float) -> m.Model:
        return replace(full, s_start_m=s_a + lam * (s_b - s_a))

    return n_default, model_at


def _uniform_path(full: m.Model, k_full: float, s: Scenario, cant_sign: float):
    """The ``"uniform"`` loading path: ``model_at(lambda)``, the model on a constant
    curve of curvature lambda k and cant lambda S (the scenario's gauge) for lambda in [0, 1]."""
    def model_at(lam: float) -> m.Model:
        return full.on_constant_curve(lam * k_full, lam * s.superelevation_m, s.gauge_m,
                                      cant_sign)

    return model_at


def _checked_sliders(sliders, n_s: int) -> np.ndarray:
    """The given friction memory as a float array of the vehicle's ``n_s`` slider values."""
    sliders = np.asarray(sliders, dtype=float)
    if sliders.shape != (n_s,) or not np.all(np.isfinite(sliders)):
        raise InputError(f"sliders: expected {n_s} finite values (the vehicle's friction "
                         f"sliders), got shape {sliders.shape}")
    return sliders


def _checked_residual(mod: _Increment, x: np.ndarray, L: StateLayout, tol_N: float) -> float:
    """Largest generalised force [N, N m] of the state ``x`` on the constant curve of ``mod``
    (its outputs recorded in ``mod.rec``): not converged if beyond ``tol_N``, not finite, or
    with a NaN power record."""
    f = mod.forces(x, record=True)
    res_max = float(np.max(np.abs(f[mod.eq_idx])))
    if not math.isfinite(res_max) or res_max > tol_N or math.isnan(mod.rec[L.rec_power]):
        raise SolverError(f"steady curving: the solver did not converge (largest residual "
                         f"{res_max:.3g} N against the tolerance {tol_N:g} N)")
    return res_max


def _friction_state(vm, at_limit: list[bool]) -> dict[str, list[str]]:
    """{"stuck": names, "sliding_at_limit": names} of the vehicle's friction elements."""
    names = friction_element_names(vm)
    return {"stuck": [n for n, a in zip(names, at_limit, strict=True) if not a],
            "sliding_at_limit": [n for n, a in zip(names, at_limit, strict=True) if a]}


def _curving_method(released: bool, fixed_memory: bool, path: str, steps: int) -> str:
    """The result's method string: friction treatment and loading path."""
    if released:
        return "steady curving, friction released (dither limit)"
    if fixed_memory:
        return "steady curving, friction memory given (sliders), return-mapped"
    return (f"steady curving, quasi-static {path} entry path in {steps} increments, "
            "return-mapped stick/slip friction")


def steady_curving(scenario: Scenario | dict, *, path: str = "transition",
                   friction: str = "memory", sliders: np.ndarray | None = None,
                   steps: int | None = None, tol_N: float = 50.0, min_increment: float = 1e-4,
                   verbose: bool = False, progress=None) -> CurvingResult:
    """Steady curving state of ``scenario``'s vehicle on an ideal curve of its radius, cant,
    gauge and rail inclination (module docstring).

    ``path`` is the quasi-static loading path that sets the friction elements' memory:
    ``"transition"`` (default) drives the vehicle slowly along the scenario's own layout from
    the straight, through the entry transition, until its rear wheelset is 5 m into the curve
    (the path of the time-domain run, without its dynamics), in ``steps`` increments (default:
    one per metre); ``"uniform"`` grows the curvature and the cant of the whole track together
    from 0 (the straight) to their full values in ``steps`` increments (default 20).

    ``friction``: ``"memory"`` (default) returns-maps the sliders along the path;
    ``"released"`` lets every slider follow its element (no friction force in the steady
    state: the limit of strong dither, e.g. by track irregularities, which makes the friction
    elements slip back and forth until they carry no mean force), solved along the uniform path.
    ``sliders`` (22 values, state order of ``model.FRIC``) gives the friction memory instead:
    the equilibrium is then sought along the uniform path with the sliders return-mapped from
    these values at every increment (the cross-check against a time-domain run's final state).
    The
    equilibrium is accepted when every generalised force is below ``tol_N`` [N, N m] (default
    50 N: 0.05 % of a static wheel load, far below the 10 % of Y of the cross-check); the
    intermediate states of the path at 10 ``tol_N``. ``progress(load_factor, evaluations)``,
    if given, is called after every accepted increment of the path (load factor 0 to 1)."""
    if isinstance(scenario, dict):
        scenario = Scenario.from_dict(scenario)
    if path not in PATHS:
        raise InputError(f"path: {path!r} is not one of {', '.join(PATHS)}")
    s = scenario.replace(irregularities="none")
    b = build(s, reference_model=True)  # same equilibria as the quasi-static model
    lay = b.layout
    full = b.model
    k_full = float(s.curvature_1pm)
    cant_sign = float(lay.cant_sign)
    x = b.x0.copy()
    L = b.state
    vm = b.vehicle_model
    # carbody centre to the leading (and trailing) wheelset
    reach = max(abs(xw) for xw in vm.wheelset_positions_m)
    if path == "transition" and math.isfinite(s.radius_m):
        n_default, model_at = _transition_path(full, s, reach)
    else:
        n_default, model_at = 20, _uniform_path(full, k_full, s, cant_sign)
    if friction not in FRICTION_MODES:
        raise InputError(f"friction: {friction!r} is not one of {', '.join(FRICTION_MODES)}")
    released = friction == "released"
    fixed_memory = sliders is not None
    if released or fixed_memory:
        path = "uniform"
        n_default, model_at = 20, _uniform_path(full, k_full, s, cant_sign)
    if fixed_memory:
        sliders = _checked_sliders(sliders, L.nfric_states)
    steps = n_default if steps is None else int(steps)
    if steps < 1:
        raise InputError(f"steps: {steps} must be >= 1")
    tol = tol_N * _F_SCALE
    x, s_old, at_limit, iterations, mod = _follow(
        x, x[L.fric:L.nstate].copy(), model_at, None, steps, tol, min_increment, released,
        verbose, progress)
    if fixed_memory:
        # homotopy on the constant curve from the path's friction memory to the given one
        s_path = s_old.copy()
        x, s_old, at_limit, it2, mod = _follow(
            x, s_old, lambda lam: model_at(1.0), lambda mu: (1.0 - mu) * s_path + mu * sliders,
            10, tol, min_increment, False, verbose)
        iterations += it2
    assert mod is not None
    # the state on the constant curve (on the "transition" path every body is in the curve by
    # now, so this changes nothing but the layout's reference)
    mod = _Increment(x, full.on_constant_curve(k_full, s.superelevation_m, s.gauge_m,
                                               cant_sign), s_old, released)
    res_max = _checked_residual(mod, x, L, tol_N)
    state = _friction_state(vm, at_limit)
    method = _curving_method(released, fixed_memory, path, steps)
    return CurvingResult(s, x, mod.rec.copy(), lay.outer_side, state, res_max, iterations,
                         mod.model, method)
