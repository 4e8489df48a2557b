"""``simulate(scenario) -> SimulationResult``: one run of the Sgnss wagon through a curve.

Builds the model of :mod:`railwear.dynamics.model` from a :class:`~railwear.scenario.Scenario`
(vehicle parameter set, wheel/rail profiles and their contact tables, track layout,
irregularities, flexible track), starts it in static equilibrium on the straight lead-in,
integrates it with fixed-step RK4 and evaluates the outputs with
:mod:`railwear.dynamics.evaluation` (wear numbers per contact zone, EN 14363 Y/Q and sum-Y).
"""

from __future__ import annotations

import math
import signal
import threading
import time
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from functools import lru_cache
from typing import Any

import numpy as np

from railwear.contact.geometry import (
    F_ANGLE,
    F_GAP,
    F_RADIUS,
    F_Y,
    F_Z,
    WheelsetOnTrack,
    parse_rail_inclination,
)
from railwear.contact.table_cache import wheelset_tables
from railwear.contact.tables import T_KH
from railwear.contact.wear_zones import WEAR_ZONE_RULES, WearZoneRule
from railwear.conventions import CreepModel, shear_modulus_pa
from railwear.dynamics import model as m
from railwear.dynamics.evaluation import (
    GUIDE_SIGN,
    RAIL_GAUGE_CORNER_SLOPE_RAD,
    attack_outward_sign,
    rail_wear_numbers,
    safety_summary,
    wear_numbers,
    wear_summary,
)
from railwear.dynamics.integrators import ExplicitRK4, Integrator, Run
from railwear.dynamics.wheelset_contact import rail_frame, rail_roll_moment
from railwear.errors import InputError, require_range
from railwear.profiles.resolve import resolve_profile
from railwear.provenance import provenance
from railwear.scenario import Scenario
from railwear.track.flexible import HELD_MASS, K_PHI, N_TRACK_DOF, ROLL_CENTRE, ComovingTrack
from railwear.track.irregularities import for_scenario
from railwear.track.layout import TrackLayout
from railwear.vehicle.assembly import StateLayout, VehicleModel
from railwear.vehicle.parameters import VehicleParameters, load_track, load_vehicle

#: Default integration step [s] (at and above 14 m/s, about 50 km/h; below, the step shrinks in
#: proportion to the speed, because the creep damping, the stiffest part of the model, grows
#: like 1/V) and output rate [Hz].
DEFAULT_DT_S = 2.0e-4
#: Default step [s] on the heavy rail (track_heavy_rail: co-moving rail mass x 8) at and above
#: 14 m/s, either spin: the rail's stiff modes scale with its mass, and the dynamic spin's mode
#: (-4 600 1/s) stays inside RK4's limit at this step (the quasi-static spin solves it away).
#: On 1 km (docs/vehicle-track.md 4.4): 0.5 and 0.7 ms keep every figure of the reference
#: (wear 0.03 %, maxima 0.4 %); 1 ms keeps the wear but not the maxima ((sum Y)_2m +31 % on the
#: normal track: short bursts of the wheelset's lateral mode on the creep damping at its
#: stability limit, |lambda| 2 781 1/s); 0.5 ms keeps a factor 2 to that.
DEFAULT_DT_QS_S = 5.0e-4
#: Default step [s] of the massless rail (track_massless_rail): its nodes are first-order
#: systems, stiff in flange contact (Hertz laterally through the contact angle against the
#: fastener damping); within 0.02 % of the reference at 50 us, -5 % at 0.2 ms
DEFAULT_DT_MASSLESS_S = 5.0e-5
DT_REFERENCE_SPEED_MS = 14.0
OUTPUT_HZ = 250.0  # well above the 20 Hz low-pass of the EN 14363 evaluation


def default_dt_s(speed_kmh: float, wheelset_spin: str = "dynamic",
                 rail_mass_ratio: float = 1.0) -> float:
    """The default RK4 step [s] of a model at a speed (docs/vehicle-track.md 4.4).
    ``wheelset_spin`` is accepted for either spin and no longer changes the step: the dynamic
    spin's own limit depends on the patches and is checked by :func:`build`
    (``_spin_checked_dt``).

    Massless rail (``rail_mass_ratio`` 0): DEFAULT_DT_MASSLESS_S. Otherwise, with either
    spin, 1.25e-4 s per unit of rail mass ratio, from DEFAULT_DT_S to DEFAULT_DT_QS_S (the
    rail's mode on the creep damping, -C/m, sets it; from 4, or a rigid track, the cap
    holds). The dynamic spin's own mode on the longitudinal creep (|lambda| 4 470-4 710 1/s
    at 14.2 m/s on the study's curve) stays inside RK4's real-axis limit 2.785 / 0.5 ms =
    5 570 1/s, so the cap holds for it too (measured 2026-12-25 against the reference model:
    docs/vehicle-track.md 4.4). All at and above 14 m/s, proportionally smaller below (the
    creep damping grows like 1/V).
    """
    if rail_mass_ratio == 0.0:
        base = DEFAULT_DT_MASSLESS_S
    else:
        base = min(DEFAULT_DT_QS_S, max(DEFAULT_DT_S, 1.25e-4 * rail_mass_ratio))
    return base * min(1.0, speed_kmh / 3.6 / DT_REFERENCE_SPEED_MS)


def scenario_dt_s(s: Scenario) -> float:
    """``default_dt_s`` of a scenario's model (its spin and its track file's rail mass ratio;
    a rigid track counts as a heavy rail)."""
    ratio = math.inf if s.track == "rigid" else load_track(s.track).rail_comoving_mass_ratio
    return default_dt_s(s.speed_kmh, s.wheelset_spin, ratio)


#: RK4 on the dynamic spin's mode: a defaulted step is cut so that dt |lambda_spin| <= this
#: (RK4's real-axis limit is 2.785; at 2.5 the mode's amplification per step is 0.65). The
#: study's design space on the heavy rail reaches 2.39 at 0.5 ms (|lambda| 4 780 1/s at
#: G = 1.440 m); a conformal worn profile or a heavier axle, with larger patches, goes beyond.
SPIN_STEP_LIMIT = 2.5
#: RK4's stability limit on the negative real axis, h |lambda| (the root of |R(-z)| = 1 of
#: R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24: 2.7853)
RK4_REAL_AXIS_LIMIT = 2.785


def spin_mode_rate(model: m.Model, x: np.ndarray, t: float = 0.0) -> float:
    """|lambda| [1/s] of the fastest dynamic-spin mode at state ``x``: per wheelset
    -d(omega_p')/d(omega_p), the spin's relaxation on its patches' longitudinal creep, by a
    forward difference of 1e-3 rad/s (a longitudinal creepage r0 d(omega)/V of 3e-5 at
    14 m/s: inside the linear creep range of the static patches); the largest over the
    wheelsets. Kalker's linear theory gives sum_k G a_k b_k C11,k r_k^2 / (I_wy V) [Kalker1990]
    (tests/dynamics/test_quasi_static.py holds the two within 2 %)."""
    L = model.state_layout
    _dxdt, rec, work, cand = m.scratch(L)
    f0 = np.empty_like(x)
    m.rhs(t, x, f0, *model.args, rec, False, work, cand)
    fp = np.empty_like(x)
    rate = 0.0
    for w in range(L.nw):
        i = L.spin + w
        xp = np.array(x, dtype=float)
        xp[i] += 1e-3
        m.rhs(t, xp, fp, *model.args, rec, False, work, cand)
        rate = max(rate, -(fp[i] - f0[i]) / 1e-3)
    return float(rate)


#: A friction element counts as slipping while its slider moves faster than this [m/s; rad/s
#: for the centre bowls]: 0.1 mm/s, far above the pre-sliding creep of a stuck element under
#: the track's dither and far below the relative speeds of sliding (mm/s to cm/s).
SLIP_SPEED_THRESHOLD = 1.0e-4
#: FASTSIM grid used inside the simulation (reference creep mode).
FASTSIM_GRID = (10, 10)
#: Regularisation exponent of the friction sliders (see build()).
from railwear.vehicle.assembly import FRICTION_EXPONENT  # noqa: E402  (re-exported)


@dataclass(frozen=True, eq=False, repr=False)
class SimulationResult:
    """Histories and summary of one run.

    ``t_s`` (n,), ``x_m`` (n,) position of the leading wheelset along the track; ``Y_N``,
    ``Q_N`` (n, 4, 2) rail-on-wheel lateral (track y) and vertical forces per wheelset and side
    (0 left); ``wheelset_y_m``, ``angle_of_attack_rad`` (n, 4); ``patches`` dict of (n, 8)
    arrays of the leading wheelset's patch slots (left slots 0-3, right 4-7): normal force,
    tgamma, contact angle, wheel position s, semi-axes a, b, creepages xi, eta, spin, creep
    forces Fx, Fy; ``power_W`` (n, 3): contact power from the force and slip vectors, V sum
    T-gamma, V sum (T-gamma + |Mz phi|); ``creepages`` (n, 4, 2, 3) normal-force-weighted xi,
    eta [-] and spin [1/m] per wheel; ``friction_rate`` (n, 14) slider speeds |ds/dt| of the 8
    Lenoir faces [m/s], 4 side bearers [m/s] and 2 centre bowls [rad/s]; ``guide_u_m`` (n, 8)
    each axlebox's displacement off its guide face toward the pusher [m] (< 0: on the face).
    The patch fields include ``tgamma_x_N`` = |Fx xi|, ``spin_work_N`` = |Mz phi| and
    ``contact_y_m``, the contact point's lateral position in its side-local track frame (the
    rail's top at ``rail_top_y_m[side]``: ``contact_y_m - rail_top_y_m`` is the position on the
    rail, negative toward the gauge side) and ``rail_u_m``, the same point in the rail profile's
    own coordinate u (that of its file or definition). ``tgamma_wheel_N`` (n, 4, 2) is every wheel's
    T-gamma and ``tgamma_gauge_corner_N`` (n, 4, 2) its part on the rail's gauge corner (the
    rail wear numbers, ``rail_wear()``).
    """

    scenario: Scenario
    t_s: np.ndarray
    x_m: np.ndarray
    Y_N: np.ndarray
    Q_N: np.ndarray
    wheelset_y_m: np.ndarray
    angle_of_attack_rad: np.ndarray
    patches: dict[str, np.ndarray]
    power_W: np.ndarray
    measured_m: tuple[float, float]
    outer_side: str
    static_axle_load_N: float
    wall_s: float
    dt_s: float
    derailed: bool = False
    extra: dict = field(default_factory=dict)
    creepages: np.ndarray | None = None
    friction_rate: np.ndarray | None = None
    guide_u_m: np.ndarray | None = None
    friction_groups: dict[str, list[int]] = field(default_factory=dict)
    tgamma_wheel_N: np.ndarray | None = None
    tgamma_gauge_corner_N: np.ndarray | None = None
    rail_top_y_m: tuple[float, float] = (0.0, 0.0)
    rail_inclination_rad: float = 0.0
    #: each wheelset's distance behind the first [m] (``x_m`` is the first's position): the
    #: safety evaluation places each by its own position (empty: all at ``x_m``)
    wheelset_offsets_m: tuple[float, ...] = ()
    #: the state at every span boundary (times [s] (k,), states (k, n)) and the model they are
    #: states of: the samples of the time-domain yaw balance (:meth:`yaw_balance`)
    state_snapshots: tuple[np.ndarray, np.ndarray] | None = field(default=None, repr=False)
    model: Any = field(default=None, repr=False, compare=False)
    vehicle_model: Any = field(default=None, repr=False, compare=False)

    def _inside(self) -> np.ndarray:
        return (self.x_m >= self.measured_m[0]) & (self.x_m <= self.measured_m[1])

    def __repr__(self) -> str:
        """One line at the prompt (not the histories, issue 22)."""
        s = self.scenario
        try:
            w = f", wear {self.wear()['total']:.2f} N"
        except Exception:  # noqa: BLE001 - a repr never raises
            w = ""
        return (f"SimulationResult(R {s.radius_m:g} m, {s.speed_kmh:g} km/h, S "
                f"{s.superelevation_m:g} m, G {s.gauge_m:g} m, {s.rail_inclination}, "
                f"{s.vehicle}, {s.creep}; {self.t_s[-1]:.1f} s simulated in {self.wall_s:.1f} s"
                f"{w}{', derailed' if self.derailed else ''})")

    @property
    def outward_sign(self) -> float:
        """attack_outward = outward_sign * psi (``evaluation.attack_outward_sign``)."""
        return attack_outward_sign(self.outer_side)

    def yaw_balance(self) -> dict:
        """The time-domain yaw balance (issue 20 item 2): what turns each wheelset and bogie
        frame (``railwear.dynamics.yaw_balance``: the creep forces, each element group, the
        inertial and gyroscopic terms; outward sense, [N m]) at the states sampled every
        :data:`SPAN_S` whose leading wheelset is inside the measured zone, as the mean, min
        and max of each source over those samples. ``n_states`` 0 (and no bodies) when the run
        kept no samples inside the zone."""
        from railwear.dynamics.yaw_balance import yaw_balance

        cached = self.__dict__.get("_yaw_balance")  # once per result: --json and --plot share it
        if cached is not None:
            return cached
        if self.state_snapshots is None or self.model is None:
            return {"n_states": 0, "x_m": [], "bodies": []}
        t_s, states = self.state_snapshots
        x = np.interp(t_s, self.t_s, self.x_m)
        keep = np.flatnonzero((x >= self.measured_m[0]) & (x <= self.measured_m[1]))
        per_body: dict[str, dict[str, list[float]]] = {}
        for k in keep:
            for b in yaw_balance(states[k], self.model, self.vehicle_model, self.outer_side,
                                 float(t_s[k])):
                d = per_body.setdefault(b.body, {})
                for src, v in (*b.moments_Nm.items(), ("total", b.total_Nm)):
                    d.setdefault(src, []).append(v)
        n = int(keep.size)
        bodies = []
        for body, d in per_body.items():
            full = {src: np.array(v + [0.0] * (n - len(v))) for src, v in d.items()}
            stats = {name: {src: round(float(f(a)), 3) for src, a in full.items()}
                     for name, f in (("mean_outward_Nm", np.mean), ("min_outward_Nm", np.min),
                                     ("max_outward_Nm", np.max))}
            bodies.append({"body": body, **stats})
        out = {"n_states": n, "x_m": [round(float(v), 3) for v in x[keep]], "bodies": bodies}
        self.__dict__["_yaw_balance"] = out
        return out

    def rail_roll(self) -> dict:
        """The leading wheelset's rails' roll (docs/vehicle-track.md 4.5) at the states sampled
        every :data:`SPAN_S` inside the measured zone: per rail (inner, outer) the mean, min and
        max of its roll **outward** (its head away from the track centre) [mrad]; ``n_states``
        0 when the track holds its rails upright or no sample lies in the zone."""
        if (self.state_snapshots is None or self.model is None
                or self.model.track_params[K_PHI] <= 0.0):
            return {"n_states": 0}
        t_s, states = self.state_snapshots
        x = np.interp(t_s, self.t_s, self.x_m)
        keep = np.flatnonzero((x >= self.measured_m[0]) & (x <= self.measured_m[1]))
        if keep.size == 0:
            return {"n_states": 0}
        t0 = int(self.model.ws_i[0, 5])
        out: dict = {"n_states": int(keep.size)}
        outer = 1 if self.outer_side == "right" else 0
        for side in range(2):
            # a roll positive about x moves the head toward -y: outward on the right rail
            sg = 1.0 if side == 0 else -1.0
            r = -sg * states[keep, t0 + 7 + side] * 1e3
            out["outer" if side == outer else "inner"] = {
                "mean_outward_mrad": round(float(r.mean()), 4),
                "min_outward_mrad": round(float(r.min()), 4),
                "max_outward_mrad": round(float(r.max()), 4)}
        return out

    def wear_parts(self) -> dict[str, dict[str, float]]:
        """Every zone's wear number split into its longitudinal |Fx xi|, lateral |Fy eta| and
        spin |Mz phi| parts [N]; the wear number of the study (eq. 10) is longitudinal +
        lateral, the spin part is reported beside it, not added."""
        tgx = self.patches["tgamma_x_N"]
        parts = {"longitudinal": tgx, "lateral": np.maximum(self.patches["tgamma_N"] - tgx, 0.0),
                 "spin": self.patches["spin_work_N"]}
        per = {k: self._wear_of(v, self.scenario.wear_zone) for k, v in parts.items()}
        zones = ("inner_tread", "outer_tread", "outer_flange", "total")
        return {z: {k: per[k][z] for k in parts} for z in zones}

    def diagnostics(self) -> dict:
        """What an engineer reads first, over the measured zone: per wheelset the mean and
        range of the lateral displacement [mm] and of the angle of attack [mrad] (positive when
        the leading end points to the outer rail), per wheel (inner/outer) the mean creepages,
        the fraction of time each friction element slips (slider speed above
        ``SLIP_SPEED_THRESHOLD`` m/s, rad/s for the bowls) and each axlebox is off its guide;
        for the leading wheelset's wheels the contact counts (:meth:`_contact_counts`) and its
        place against the outer wheel's rigid two-point band (``two_point_band``: the band
        [mm, track-frame sign], the share of time inside it, the mean outward displacement past
        its start [mm]; ``WheelsetOnTrack.two_point_band_m``)."""
        inside = self._inside()
        if not inside.any():
            inside = np.ones_like(self.x_m, dtype=bool)
        ys = self.wheelset_y_m[inside] * 1e3
        att = self.outward_sign * self.angle_of_attack_rad[inside] * 1e3
        outer = 1 if self.outer_side == "right" else 0
        wheelsets = []
        for w in range(self.wheelset_y_m.shape[1]):
            wheels = []
            for side in (outer, 1 - outer):
                entry = {"side": "outer" if side == outer else "inner",
                         "rail": "right" if side == 1 else "left"}
                if self.creepages is not None:
                    c = self.creepages[inside, w, side]
                    entry.update({"mean_xi": float(c[:, 0].mean()),
                                  "mean_eta": float(c[:, 1].mean()),
                                  "mean_spin_per_m": float(c[:, 2].mean())})
                # guiding force (toward the track centre), as Y in Y/Q
                entry["mean_Y_N"] = float(GUIDE_SIGN[side] * self.Y_N[inside, w, side].mean())
                entry["mean_Q_N"] = float(self.Q_N[inside, w, side].mean())
                if w == 0:
                    entry["contacts"] = self._contact_counts(inside, side)
                wheels.append(entry)
            wheelsets.append({
                "index": w,
                "mean_lateral_mm": float(ys[:, w].mean()),
                "lateral_range_mm": [float(ys[:, w].min()), float(ys[:, w].max())],
                "mean_attack_outward_mrad": float(att[:, w].mean()),
                "attack_range_outward_mrad": [float(att[:, w].min()), float(att[:, w].max())],
                "wheels": wheels})
        band = self.extra.get("two_point_band_m")
        if band is not None:
            lo, hi = sorted(band)
            y0 = self.wheelset_y_m[inside, 0]
            # outward displacement (toward the outer rail) against the band's outward limits
            out_mm = self.outward_lateral_sign * ys[:, 0]
            wheelsets[0]["two_point_band"] = {
                "rigid_band_mm": [band[0] * 1e3, band[1] * 1e3],
                "share_inside": float(((y0 >= lo) & (y0 <= hi)).mean()),
                "mean_outward_mm_past_band_start": float(out_mm.mean() - abs(band[0]) * 1e3),
                "band_width_mm": abs(band[1] - band[0]) * 1e3}
        out: dict = {"wheelsets": wheelsets}
        if self.friction_rate is not None and self.friction_groups:
            slip = (self.friction_rate[inside] > SLIP_SPEED_THRESHOLD).mean(axis=0)
            out["friction_slip_fraction"] = {name: slip[rows].round(4).tolist()
                                             for name, rows in self.friction_groups.items()}
        if self.guide_u_m is not None and self.guide_u_m.shape[1]:
            out["axlebox_off_guide_fraction"] = (
                (self.guide_u_m[inside] > 0.0).mean(axis=0).round(4).tolist())
        return out

    @property
    def outward_lateral_sign(self) -> float:
        """+1 where a lateral displacement y > 0 moves a wheelset toward the outer rail (a
        curve to the right: outer = left), -1 on a curve to the left."""
        return 1.0 if self.outer_side == "left" else -1.0

    def _contact_counts(self, inside: np.ndarray, side: int) -> dict[str, float]:
        """The leading wheelset's contacts on wheel ``side`` over the samples ``inside``: the
        mean number of patches carrying load, the share of time with two or more (two-point
        contact) and with none (the wheel unloaded or lifted)."""
        fn = self.patches["normal_N"][inside, side * m.NC:(side + 1) * m.NC]
        n = (fn > 0.0).sum(axis=1)
        if n.size == 0:
            return {"mean_count": math.nan, "two_point_share": math.nan, "no_contact_share":
                    math.nan}
        return {"mean_count": float(n.mean()), "two_point_share": float((n >= 2).mean()),
                "no_contact_share": float((n == 0).mean())}

    def histories(self) -> dict[str, np.ndarray]:
        """The time histories as flat columns (all of length n): ``t_s``, ``x_m``; per
        wheelset w (0 leading) ``y_w{w}_m``, ``psi_w{w}_rad``, and per wheel
        (``left``/``right``) ``Y_w{w}_{side}_N``, ``Q_w{w}_{side}_N``; ``power_W``, the
        leading wheelset's patch fields ``patch{k}_{field}`` (k 0-3 left, 4-7 right)."""
        cols: dict[str, np.ndarray] = {"t_s": self.t_s, "x_m": self.x_m}
        for w in range(self.wheelset_y_m.shape[1]):
            cols[f"y_w{w}_m"] = self.wheelset_y_m[:, w]
            cols[f"psi_w{w}_rad"] = self.angle_of_attack_rad[:, w]
            for side, name in ((0, "left"), (1, "right")):
                cols[f"Y_w{w}_{name}_N"] = self.Y_N[:, w, side]
                cols[f"Q_w{w}_{name}_N"] = self.Q_N[:, w, side]
        cols["power_W"] = self.power_W[:, 0]
        for field_name, arr in self.patches.items():
            for k in range(arr.shape[1]):
                cols[f"patch{k}_{field_name}"] = arr[:, k]
        return cols

    def to_dataframe(self):
        """:meth:`histories` as a ``pandas.DataFrame`` (pandas is optional:
        ``pip install "railwear[dataframe]"``)."""
        from railwear.dataframes import to_dataframe

        return to_dataframe(self.histories())

    def _wear_of(self, tgamma_N: np.ndarray, rule: WearZoneRule) -> dict[str, float]:
        side = np.array([0] * m.NC + [1] * m.NC)
        return wear_numbers(self.x_m, tgamma_N, self.patches["angle_rad"], side,
                            self.measured_m, self.outer_side, rule,
                            wheel_s_m=self.patches["wheel_s_m"],
                            rail_inclination_rad=self.rail_inclination_rad)

    def wear(self, rule: WearZoneRule | None = None) -> dict[str, float]:
        """The leading wheelset's wear number per zone and total [N], zoned by ``rule``
        (default: the scenario's ``wear_zone_rule``; ``railwear.contact.wear_zones``)."""
        return self._wear_of(self.patches["tgamma_N"], rule or self.scenario.wear_zone)

    def wear_by_zone_rule(self) -> dict[str, dict[str, float]]:
        """The wear numbers under every tread/flange rule at its default boundary, side by
        side (issue 20 item 3): {rule: {inner_tread, outer_tread, outer_flange, inner_flange,
        total}}; the total is the same under every rule."""
        return {name: self.wear(WearZoneRule(name)) for name in WEAR_ZONE_RULES}

    def rail_wear(self) -> dict[str, float]:
        """Rail wear numbers [N] per rail zone and total: every wheelset's T-gamma on the
        outer rail's gauge corner and crown and the inner rail's crown, per vehicle passage
        (:func:`railwear.dynamics.evaluation.rail_wear_numbers`)."""
        if self.tgamma_wheel_N is None or self.tgamma_gauge_corner_N is None:
            raise InputError("rail wear: this result carries no per-wheel T-gamma")
        return rail_wear_numbers(self.x_m, self.tgamma_wheel_N, self.tgamma_gauge_corner_N,
                                 self.measured_m, self.outer_side)

    def rail_contact_y_m(self) -> np.ndarray:
        """(n, 8) lateral position of each leading-wheelset patch on its rail [m]: from the
        rail's top, negative toward the gauge side (``PlacedRail`` convention)."""
        top = np.array([self.rail_top_y_m[0]] * m.NC + [self.rail_top_y_m[1]] * m.NC)
        return self.patches["contact_y_m"] - top[None, :]

    def safety(self):
        return safety_summary(self.t_s, self.x_m, self.Y_N, self.Q_N, self.static_axle_load_N,
                              zone_m=self.measured_m,
                              offsets_m=(np.array(self.wheelset_offsets_m)
                                         if self.wheelset_offsets_m else None))

    def summary(self) -> dict:
        s = self.scenario
        try:
            out = wear_summary(self.wear())
            out["wear_zone_rule"] = {"rule": s.wear_zone.name,
                                     "boundary": s.wear_zone.boundary,
                                     "unit": s.wear_zone.spec.unit,
                                     "flange_when": s.wear_zone.label()}
            out["wear_number_by_zone_rule_N"] = {
                name: {k: w[k] for k in ("inner_tread", "outer_tread", "outer_flange", "total")}
                for name, w in self.wear_by_zone_rule().items()}
            if self.tgamma_wheel_N is not None:
                rw = self.rail_wear()
                out["rail_wear_number_N"] = {k: rw[k] for k in ("outer_gauge_corner",
                                                               "outer_crown", "inner_crown",
                                                               "total")}
            out.update(self.safety().summary())
        except InputError:
            if not self.derailed:
                raise
            # the run stopped (wheel off the contact table) before the measured zone filled
            out = {"wear_number_N": {k: math.nan for k in ("inner_tread", "outer_tread",
                                                           "outer_flange", "total")},
                   "rail_wear_number_N": {k: math.nan for k in ("outer_gauge_corner",
                                                                "outer_crown", "inner_crown",
                                                                "total")},
                   "max_Y_over_Q": math.nan, "max_sum_Y_2m_kN": math.nan,
                   "sum_Y_limit_kN": (10.0e3 + self.static_axle_load_N / 3.0) / 1e3,
                   "max_delta_Q_over_Q": math.nan}
        out["equilibrium_superelevation_m"] = s.equilibrium_superelevation_m
        out["simulated_s"] = float(self.t_s[-1])
        out["wall_s"] = self.wall_s
        out["dt_s"] = self.dt_s
        out["derailed"] = self.derailed
        inside = (self.x_m >= self.measured_m[0]) & (self.x_m <= self.measured_m[1])
        ws0 = self.wheelset_y_m[inside, 0]
        aoa = self.angle_of_attack_rad[inside, 0]
        out["leading_wheelset"] = {
            "mean_lateral_mm": float(ws0.mean() * 1e3) if ws0.size else math.nan,
            "mean_angle_of_attack_mrad": float(aoa.mean() * 1e3) if aoa.size else math.nan,
            "mean_attack_outward_mrad": (float(self.outward_sign * aoa.mean() * 1e3)
                                         if aoa.size else math.nan),
        }
        if ws0.size and "tgamma_x_N" in self.patches:
            out["wear_number_parts_N"] = self.wear_parts()
            out.update(self.diagnostics())
        out["timing"] = {k: (round(v, 4) if isinstance(v, float) else v)
                         for k, v in self.extra.items()
                         if k in ("build_s", "integrate_s", "steps")}
        out["provenance"] = provenance(s.to_dict(), seed=s.seed, parameter_set=s.vehicle) | {
            "creep_model": creep_model_name(s),
            "integrator": f"{self.extra.get('integrator', 'rk4')} at {self.dt_s:g} s",
            "rail": self.extra.get("rail", ""), "wheelset_spin": s.wheelset_spin}
        out["inputs"] = s.echo()
        return out


def creep_model_name(s: Scenario) -> str:
    """The creep model a scenario's simulation uses, as recorded in the provenance."""
    return CreepModel.of(s.creep).description(FASTSIM_GRID)


@lru_cache(maxsize=16)
def _tables(wheel: str, rail: str, gauge_m: float, inclination: str, r0: float, fb: float,
            nu: float, unit: str = "", content: tuple = (), outliers: str = "refuse"):
    """Contact tables of a profile pair, cached per (names, unit, file contents ``content``,
    geometry): an edited profile file is a new pair, never the cached tables of the old one."""
    u = unit or None
    geo = WheelsetOnTrack(resolve_profile(wheel, "wheel", u, outliers),
                          resolve_profile(rail, "rail", u, outliers),
                          gauge_m=gauge_m, rail_inclination_rad=parse_rail_inclination(inclination),
                          flange_back_distance_m=fb, wheel_radius_left_m=r0)
    left, right = wheelset_tables(geo, poisson_ratio=nu)
    return geo, left, right


def contact_tables(scenario: Scenario):
    """(geometry, left table, right table) of a scenario's profile pair, layout and vehicle
    (wheel radius, flange-back distance, Poisson ratio), as the simulation uses them: cached
    per process and on disk (``railwear.contact.table_cache``)."""
    s = scenario
    v = load_vehicle(s.vehicle)
    hashes = s.input_hashes()
    content = tuple(hashes[k]["sha256"] for k in ("wheel", "rail") if k in hashes)
    return _tables(s.wheel, s.rail, s.gauge_m, s.rail_inclination, v.wheel_radius_m,
                   v.wheelset_flange_back_distance_m, v.contact_poisson_ratio, s.profile_unit,
                   content, s.profile_outliers)


@lru_cache(maxsize=8)
def _irregularities_cached(irregularities: str, seed: int, length_m: float, lead_in_m: float,
                           wl_min: float, wl_max: float):
    probe = Scenario(irregularities=irregularities, seed=seed, lead_in_m=lead_in_m,
                     irregularity_min_wavelength_m=wl_min, irregularity_max_wavelength_m=wl_max)
    return for_scenario(probe.replace(curve_length_m=max(
        1.0, length_m - probe.total_length_m + probe.curve_length_m)))


def _irregularities(s: Scenario):
    """The scenario's irregularities; synthesised once per (level, seed, length, band) and
    reused (a study's cases share one track, the synthesis takes ~0.2 s)."""
    if s.irregularities not in ("erri-low", "erri-high"):
        return for_scenario(s)
    irr = _irregularities_cached(s.irregularities, s.seed, s.total_length_m, s.lead_in_m,
                                 s.irregularity_min_wavelength_m,
                                 s.irregularity_max_wavelength_m)
    return irr


def _track_model(s: Scenario, reference_model: bool) -> tuple[ComovingTrack, bool, str]:
    """The co-moving track of a scenario (rail mass ratio 1 for the reference model), whether
    it is rigid, and its description for the provenance."""
    if s.track == "rigid":
        return ComovingTrack.from_parameters(), True, "rigid track"
    tp = load_track(s.track)
    if reference_model:
        tp = replace(tp, rail_comoving_mass_ratio=1.0)
    rail = ("massless (quasi-static)" if tp.massless_rail else
            f"co-moving rail masses x {tp.rail_comoving_mass_ratio:g}")
    return ComovingTrack.from_parameters(tp), False, rail


def _check_start_on_straight(s: Scenario, lay, x_lead0_m: float) -> None:
    """The run starts from the vehicle's static equilibrium on straight, uncanted track (the
    initial state of :func:`build`), so every wheelset must stand on such track at t = 0: the
    rear wheelset starts 0.5 m into the track, the leading one at ``x_lead0_m``. A shorter
    lead-in starts the front wheelsets in the transition out of equilibrium: at the fast
    engine's step that start was unstable (derailed after a few milliseconds)."""
    x = np.linspace(0.0, x_lead0_m, 64)
    curv = np.interp(x, lay.nodes_x_m, lay.nodes_curvature_1pm)
    cant = np.interp(x, lay.nodes_x_m, lay.nodes_superelevation_m)
    if np.any(np.abs(curv) > 1e-12) or np.any(np.abs(cant) > 1e-9):
        raise InputError(
            f"lead_in_m: {s.lead_in_m:g} m is shorter than the vehicle needs: its wheelsets "
            f"start at 0.5-{x_lead0_m:g} m along the track, in static equilibrium on straight "
            f"track, so the lead-in must be at least {math.ceil(x_lead0_m):g} m for this vehicle")


def _static_rest(q0: float, trk: ComovingTrack, tab_l, y_tape: float, r0: float,
                 rigid_track: bool, rolls: bool) -> tuple[np.ndarray, float, np.ndarray]:
    """The static rest of a centred wheelset on straight track under its wheel load ``q0``
    [N]: the co-moving track's deflection (N_TRACK_DOF,), the wheelset's height [m] and the
    left wheel's main contact candidate. A fixed point: the rails deflect (and, with rail roll,
    roll about their feet) under the normal forces, which moves the wheels relative to their
    rails and so changes the contact; the right wheel is the left one's mirror image."""
    from railwear.contact.tables import taping_point

    qt = np.zeros(N_TRACK_DOF)
    y_f, z_f = trk.params[ROLL_CENTRE], trk.params[ROLL_CENTRE + 1]
    for _ in range(30):
        # the left wheel seen from its rail (rolled by qt[7] about its foot, with rail roll)
        a = qt[7] if rolls else 0.0
        y_loc, z_loc, phi_loc = (rail_frame(-qt[0], r0, 0.0, a, y_f, z_f) if rolls
                                 else (-qt[0], r0, 0.0))
        y_rel, _zr = taping_point(y_loc, z_loc, phi_loc, y_tape, r0)
        c0 = tab_l.lookup(y_rel, phi_loc)
        main = c0[int(np.argmin(c0[:, F_GAP]))]
        gam = main[F_ANGLE]
        dn0 = (q0 / math.cos(gam + a) / main[T_KH]) ** (2.0 / 3.0)
        dv0 = dn0 / math.cos(gam)
        n_force = q0 / math.cos(gam + a)
        if rigid_track:
            break
        m_roll = rail_roll_moment(1.0, a, main[F_Y], main[F_Z], y_f, z_f,
                                  n_force * math.sin(gam + a), -q0) if rolls else 0.0
        f_ext = np.array([n_force * math.sin(gam + a), -q0, -n_force * math.sin(gam + a), -q0,
                          0.0, 0.0, 0.0, m_roll, -m_roll])
        qt_new = trk.static_deflection(f_ext)
        if np.max(np.abs(qt_new - qt)) < 1e-10:
            qt = qt_new
            break
        qt = qt_new
    # penetration dv0 = -(gap + z_w - z_rail) at the centred wheelset; with rail roll the
    # table height over the rail is affine in z_w, with slope cos(a) in the rolled rail's frame
    z_w = qt[1] - main[F_GAP] - dv0
    if rolls:
        a = qt[7]
        z_rel_at0 = taping_point(*rail_frame(-qt[0], r0, 0.0, a, y_f, z_f), y_tape, r0)[1]
        z_w = (z_w - z_rel_at0) / math.cos(a)
    return qt, z_w, main


def build(scenario: Scenario, dt_s: float | None = None, *,
          reference_model: bool = False) -> Built:
    """Everything the integrator needs: the model and the initial state (:class:`Built`).

    ``reference_model``: build the reference model whatever the scenario says: the co-moving
    rail masses at ratio 1 and the dynamic spin. Its equilibria are those of the other models
    (every rate zero, the same balances), so the steady-curving solver, the linear modes and
    the stability analysis work on it with the eigenvalues of railwear <= 0.3."""
    s = scenario
    if reference_model:
        s = replace(s, wheelset_spin="dynamic")
    defaulted = dt_s is None
    if dt_s is None:
        dt_s = scenario_dt_s(s) if not reference_model else default_dt_s(s.speed_kmh)
    v = load_vehicle(s.vehicle)
    r0 = v.wheel_radius_m
    geo, tab_l, tab_r = contact_tables(s)
    lay = TrackLayout.from_scenario(s)
    irr = _irregularities(s)
    trk, rigid_track, rail = _track_model(s, reference_model)
    V = s.speed_kmh / 3.6
    vm = v.model()
    lay_s = vm.layout
    P = np.zeros(m.NPAR)
    P[m.P_V] = V
    P[m.P_R0] = r0
    P[m.P_MU] = s.friction_coefficient
    P[m.P_CC] = v.contact_damping_Ns_per_m
    nu = v.contact_poisson_ratio
    P[m.P_GMOD] = shear_modulus_pa(nu)
    P[m.P_NU] = nu
    P[m.P_CREEP] = float(CreepModel.of(s.creep))
    P[m.P_FNX], P[m.P_FNY] = FASTSIM_GRID
    P[m.P_GTAB] = s.gauge_m
    P[m.P_YTAPE] = geo.y_tape_m
    # exponent n of the friction sliders' regularisation (railwear.vehicle.force_elements): with
    # n = 8 the slider equation is stiff while sliding (its rate grows like 8 |du/dt| / e_slip)
    # and the default step is not converged (6 % change of the wear number on halving); with
    # n = 4 halving the step changes it by 0.35 %, at the price of more pre-sliding creep
    # (6 % of the sliding rate at half the friction limit instead of 0.4 %)
    P[m.P_NEXP] = FRICTION_EXPONENT
    # a contact is on the rail's gauge corner from this (signed, side-local) contact angle on:
    # the rail's own slope at the 60E1 R80/R13 tangent plus the rail inclination
    P[m.P_GCANG] = geo.rail_inclination_rad + RAIL_GAUGE_CORNER_SLOPE_RAD

    # the quasi-static rail and spin (railwear.dynamics.wheelset_contact): solved, not
    # integrated; their state slots keep the static values as the solver's cold start
    massless = (not rigid_track) and trk.massless_rail
    P[m.P_RAIL_QS] = 1.0 if massless else 0.0
    P[m.P_SPIN_QS] = 1.0 if (s.wheelset_spin == "quasi-static" and not reference_model) else 0.0
    P[m.P_YAWGEO] = 1.0 if s.contact_yaw == "envelope" else 0.0
    mass = vm.mass.copy()
    nw = lay_s.nw
    nt = N_TRACK_DOF
    for w in range(nw):
        mass[lay_s.tr + nt * w:lay_s.tr + nt * (w + 1)] = HELD_MASS if rigid_track else trk.mass
        if massless:
            mass[lay_s.tr + nt * w:lay_s.tr + nt * w + 4] = HELD_MASS
    # the rails' roll centres (their feet) in each side's frame, from the placed rails
    height = load_track(s.track).rail_height_m if not rigid_track else 0.172
    trk = trk.with_roll_centres(tuple(sd.rail.foot_centre(height) for sd in geo.sides))
    rolls = trk.rail_roll and not rigid_track

    # ---------------- static equilibrium on straight track
    qt, z_w, main = _static_rest(v.static_wheel_load_N, trk, tab_l, geo.y_tape_m, r0,
                                 rigid_track, rolls)
    x0 = np.zeros(lay_s.nstate)
    for w in range(nw):
        x0[lay_s.tr + nt * w:lay_s.tr + nt * (w + 1)] = qt
    for body in vm.bodies:
        if body.host < 0:
            x0[body.dofs[2]] = z_w
    # axleboxes at rest on their guide faces (the pusher preload balanced by the guide's
    # reaction, assembly): the wheelsets sit that far off their nominal positions
    for w in range(nw):
        x0[vm.ws_i[w, 4]] = vm.wheelset_x0_m[w]
    # every wheelset rolls without longitudinal creep: spin rate V / r_c at the centred
    # contact's rolling radius r_c (the taping point's contact on the inclined rail lies off the
    # nominal r0: starting at V / r0 gave each wheelset a 13.6 kN longitudinal creep force at
    # t = 0, a kick that rang the study's primary's lightly damped box-pitch modes)
    omega_p0 = V / float(main[F_RADIUS]) - V / r0
    for w in range(nw):
        x0[lay_s.spin + w] = omega_p0

    x_front = max(vm.wheelset_positions_m)
    span = x_front - min(vm.wheelset_positions_m)
    s_start = -min(vm.wheelset_positions_m) + 0.5  # the rear wheelset starts 0.5 m in
    x_lead0 = s_start + x_front
    t_end = (lay.length_m - x_lead0 - 0.5) / V
    if t_end <= 0:
        raise InputError("the track is shorter than the vehicle")
    if s.curve_length_m < span:
        raise InputError(f"curve_length_m: {s.curve_length_m:g} m is shorter than the vehicle "
                         f"({span:g} m between its outer wheelsets): no part of the curve has "
                         "the whole vehicle in it")
    _check_start_on_straight(s, lay, x_lead0)
    require_range("dt_s", dt_s, 1e-6, 2e-3, "s")
    n_steps = int(math.ceil(t_end / dt_s))
    rec_every = max(1, int(round(1.0 / (OUTPUT_HZ * dt_s))))
    # irregularities: zero under every wheelset at the start (the vehicle starts in static
    # equilibrium on ideal track), then a half-cosine ramp to full amplitude over the rest of
    # the lead-in (at most 20 m), so the run never starts with an impact
    rail_tab = np.ascontiguousarray(irr.rail_table()).copy()
    x_on = x_lead0 + 1.0
    ramp = max(1.0, min(20.0, s.lead_in_m - x_on))
    xi = irr.x_m
    win = np.clip((xi - x_on) / ramp, 0.0, 1.0)
    rail_tab *= 0.5 - 0.5 * np.cos(np.pi * win)
    tab_geo = np.array([[tab_l.y0, tab_l.dy, tab_l.roll0, tab_l.droll],
                        [tab_r.y0, tab_r.dy, tab_r.roll0, tab_r.droll]])
    model = m.Model(P, lay_s.as_array(), mass, vm.body_i, vm.body_f, vm.own_i, vm.own_f,
                    vm.ws_i, vm.elem_i, vm.elem_f, lay.nodes_x_m, lay.nodes_curvature_1pm,
                    lay.nodes_superelevation_m, lay.nodes_gauge_m, float(lay.cant_sign),
                    float(irr.x_m[0]), float(irr.x_m[1] - irr.x_m[0]), rail_tab,
                    tab_l.data, tab_l.count, tab_r.data, tab_r.count, tab_geo, trk.params,
                    float(s_start))
    checked = _spin_checked_dt(model, x0, dt_s, defaulted)
    if checked != dt_s:
        dt_s = checked
        n_steps = int(math.ceil(t_end / dt_s))
        rec_every = max(1, int(round(1.0 / (OUTPUT_HZ * dt_s))))
    return Built(x0, dt_s, n_steps, rec_every, model, lay, v, vm, lay_s, x_lead0, geo, rail)


def _spin_checked_dt(model: m.Model, x0: np.ndarray, dt_s: float, defaulted: bool) -> float:
    """The step [s] checked against the dynamic spin's mode at the static state ``x0``
    (:func:`spin_mode_rate`): a ``defaulted`` step is cut to SPIN_STEP_LIMIT / |lambda|; a
    given step beyond RK4's own limit is refused (InputError). The spin then oscillates,
    bounded by the creep's saturation: on 1 km of the normal track at 0.7 ms, dt |lambda| =
    3.35, the inner tread's wear came out 3.2 times the reference's, with nothing flagged.
    Unchanged for the quasi-static spin and the massless rail (no such mode)."""
    P = model.params
    if P[m.P_SPIN_QS] > 0.5 or P[m.P_RAIL_QS] > 0.5:
        return dt_s
    lam = spin_mode_rate(model, x0)
    if not defaulted and dt_s * lam > RK4_REAL_AXIS_LIMIT:
        raise InputError(
            f"dt_s: {dt_s:g} s is beyond RK4's stability limit on the dynamic spin's mode, "
            f"{RK4_REAL_AXIS_LIMIT / lam:.3g} s (|lambda| {lam:.3g} 1/s); give a smaller "
            "step, none (the default), or wheelset_spin = \"quasi-static\"")
    if defaulted and dt_s * lam > SPIN_STEP_LIMIT:
        cut = SPIN_STEP_LIMIT / lam
        if cut < 1e-5:
            raise InputError(
                f"wheelset_spin: the dynamic spin's mode (|lambda| {lam:.3g} 1/s, from the "
                f"wheelset's spin inertia and its patches) needs RK4 steps of {cut:.2g} s, "
                "below 1e-05 s; use wheelset_spin = \"quasi-static\"")
        return cut
    return dt_s


@dataclass(frozen=True, eq=False, repr=False)
class Built:
    """A scenario's model ready to run (:func:`build`): the static initial state ``x0``, the
    step ``dt_s`` [s] and ``n_steps`` of the run, the recording interval ``rec_every``
    (steps), the compiled :class:`~railwear.dynamics.model.Model`, the track layout, the
    vehicle's parameters and assembled model (``railwear.vehicle.assembly.VehicleModel``), the
    state layout, the leading wheelset's distance at t = 0 ``x_lead0_m`` [m], the wheelset-on-
    track contact geometry and the rail model's description."""

    x0: np.ndarray
    dt_s: float
    n_steps: int
    rec_every: int
    model: m.Model
    layout: TrackLayout
    vehicle: VehicleParameters
    vehicle_model: VehicleModel
    state: StateLayout
    x_lead0_m: float
    geometry: WheelsetOnTrack
    rail: str

    def __repr__(self) -> str:
        return (f"Built({self.model!r}, dt {self.dt_s:g} s, {self.n_steps} steps, "
                f"{self.rail})")


#: simulated time per span of the integration [s]: between spans the run reports its progress
#: and takes an interrupt (about 0.3-1 s of wall time per span on the reference model)
SPAN_S = 2.0


@contextmanager
def _deferred_interrupts():
    """SIGINT and SIGTERM held while compiled code runs and delivered at the next span boundary.

    A signal that arrives inside a numba function is otherwise turned into a KeyboardInterrupt
    at whatever point the function next touches the Python C API (the boxing of its results),
    which crashed the process (a segfault, issue 21 item 3). Here the handler only records the
    signal; :func:`_deliver` hands it to the handler that was installed before (the study's
    stop request, Python's KeyboardInterrupt) or raises KeyboardInterrupt. Outside the main
    thread (a Dask worker) signals are not ours to take: nothing is changed."""
    pending: list[int] = []
    if threading.current_thread() is not threading.main_thread():
        yield pending
        return
    old = {}

    def hold(signum, _frame):
        pending.append(signum)

    for sig in (signal.SIGINT, signal.SIGTERM):
        if signal.getsignal(sig) is signal.SIG_IGN:
            continue  # an ignored signal (a background job's SIGINT) stays ignored
        old[sig] = signal.signal(sig, hold)
    try:
        yield pending
    finally:
        for sig, handler in old.items():
            signal.signal(sig, handler)
        if pending:
            _deliver(pending[0], old.get(pending[0]))


def _deliver(signum: int, handler) -> None:
    """Hand a held signal to the handler it would have met (raise KeyboardInterrupt if none)."""
    if callable(handler):
        handler(signum, None)
    raise KeyboardInterrupt


def _integrate(b: Built, n_steps: int, progress=None, solver: Integrator | None = None):
    """The run's integration (``solver``, default :class:`ExplicitRK4`) in spans of
    :data:`SPAN_S` (the same numbers as one span, tests/dynamics/test_simulate.py), with
    ``progress(x_m, total_m)`` called after each span and SIGINT/SIGTERM taken between spans.
    Returns the record times and rows, the final state and the state at every span boundary
    (times (k,), states (k, n): the time-domain yaw balance's samples)."""
    solver = ExplicitRK4() if solver is None else solver
    run = Run.start(b.model, b.x0, b.dt_s, n_steps, b.rec_every)
    span = max(1, int(round(SPAN_S / b.dt_s)))
    V = b.model.speed_ms
    total = n_steps * b.dt_s * V
    snap_t, snap_x = [0.0], [np.array(b.x0, dtype=float)]
    with _deferred_interrupts() as pending:
        while not run.done and not pending:
            solver.advance(b.model, run, run.step + span)
            snap_t.append(run.step * b.dt_s)
            snap_x.append(np.array(run.x, dtype=float))
            if progress is not None:
                progress(run.step * b.dt_s * V, total)
    return run.times[:run.irec], run.recs[:run.irec], run.x, (np.array(snap_t),
                                                               np.stack(snap_x))


def wheelset_offsets(vm: VehicleModel) -> tuple[float, ...]:
    """Each wheelset's distance behind the first along the vehicle [m]."""
    front = max(vm.wheelset_positions_m)
    return tuple(float(front - p) for p in vm.wheelset_positions_m)


def simulate(scenario: Scenario | dict, *, dt_s: float | None = None,
             max_time_s: float | None = None, progress=None,
             solver: Integrator | None = None) -> SimulationResult:
    """Run one scenario; see the module docstring. ``dt_s`` defaults to
    :func:`default_dt_s`, cut on the dynamic spin's mode where it would exceed RK4's limit
    (:data:`SPIN_STEP_LIMIT`, :func:`build`); ``max_time_s`` truncates the run (tests);
    ``progress(x_m, total_m)``,
    if given, is called every :data:`SPAN_S` of simulated time with the distance covered;
    ``solver`` the time integrator (``railwear.dynamics.integrators``, default RK4)."""
    if isinstance(scenario, dict):
        scenario = Scenario.from_dict(scenario)
    t0 = time.perf_counter()
    b = build(scenario, dt_s)
    dt_s = b.dt_s
    n_steps = b.n_steps
    if max_time_s is not None:
        n_steps = min(n_steps, int(math.ceil(max_time_s / dt_s)))
    t1 = time.perf_counter()
    extra: dict = {}
    times, recs, _xf, snapshots = _integrate(b, n_steps, progress, solver)
    wall = time.perf_counter() - t0
    extra["build_s"] = t1 - t0
    extra["integrate_s"] = wall - (t1 - t0)
    extra["steps"] = int(n_steps)
    extra["massless_rail"] = bool(b.model.params[m.P_RAIL_QS] > 0.5)
    extra["integrator"] = (solver or ExplicitRK4()).name
    extra["rail"] = b.rail
    outer_i = 1 if b.layout.outer_side == "right" else 0
    extra["two_point_band_m"] = b.geometry.two_point_band_m(outer_i)
    L = b.state
    nw = L.nw
    derailed = bool(np.isnan(recs[-1, L.rec_power])) or not np.all(
        np.isfinite(recs[:, :L.rec_power]))
    V = scenario.speed_kmh / 3.6
    x_lead = b.x_lead0_m + V * times
    nt = times.size
    Y = recs[:, L.rec_y:L.rec_y + 2 * nw].reshape(nt, nw, 2)
    Q = recs[:, L.rec_q:L.rec_q + 2 * nw].reshape(nt, nw, 2)
    ws = recs[:, L.rec_ws:L.rec_ws + 2 * nw].reshape(nt, nw, 2)
    patch = recs[:, L.rec_patch:L.nrec].reshape(nt, 2 * m.NC, m.NPF)
    names = ("normal_N", "tgamma_N", "angle_rad", "wheel_s_m", "a_m", "b_m", "xi", "eta",
             "phi_per_m", "fx_N", "fy_N", "tgamma_x_N", "spin_work_N", "contact_y_m")
    patches = {nm: np.ascontiguousarray(patch[:, :, i]) for i, nm in enumerate(names)}
    lay = b.layout
    measured = lay.measured_m
    if x_lead[-1] < measured[1]:
        measured = (measured[0], float(x_lead[-1]))
    if measured[1] <= measured[0]:
        measured = (float(x_lead[0]), float(x_lead[-1]))
    creep = recs[:, L.rec_creep:L.rec_creep + 6 * nw].reshape(nt, nw, 2, 3)
    fric = np.ascontiguousarray(recs[:, L.rec_fric:L.rec_fric + L.nfric_elements])
    guide = np.ascontiguousarray(recs[:, L.rec_guide:L.rec_guide + L.nguides])
    groups = {name: recs_ for name, _st, recs_, _e in b.vehicle_model.friction_groups()}
    tg_wheel = recs[:, L.rec_tgw:L.rec_tgw + 2 * nw].reshape(nt, nw, 2)
    tg_corner = recs[:, L.rec_tgc:L.rec_tgc + 2 * nw].reshape(nt, nw, 2)
    geo = b.geometry
    rail_top = tuple(float(side.rail.y_top) for side in geo.sides)
    # each patch's position on its rail profile (the profile's own u, mirrored per side)
    rail_u = np.empty_like(patches["contact_y_m"])
    for side_i, sd in enumerate(geo.sides):
        sl = slice(side_i * m.NC, (side_i + 1) * m.NC)
        rail_u[:, sl] = sd.rail.profile_u(patches["contact_y_m"][:, sl])
    patches["rail_u_m"] = rail_u
    return SimulationResult(scenario, times, x_lead, Y, Q, ws[:, :, 0], ws[:, :, 1], patches,
                            recs[:, L.rec_power:L.rec_power + 3], measured, lay.outer_side,
                            b.vehicle.static_axle_load_N, wall, dt_s, derailed,
                            creepages=np.ascontiguousarray(creep), friction_rate=fric,
                            guide_u_m=guide, friction_groups=groups, extra=extra,
                            tgamma_wheel_N=np.ascontiguousarray(tg_wheel),
                            tgamma_gauge_corner_N=np.ascontiguousarray(tg_corner),
                            rail_top_y_m=rail_top,
                            rail_inclination_rad=float(geo.rail_inclination_rad),
                            wheelset_offsets_m=wheelset_offsets(b.vehicle_model),
                            state_snapshots=snapshots, model=b.model,
                            vehicle_model=b.vehicle_model)
