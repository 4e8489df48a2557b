"""Post-processing of simulated histories: EN 14363 safety quantities and the study's wear number.

Inputs are time histories sampled at a **constant time step** dt [s] with the distance travelled
x(t) [m] (increasing). Nothing here knows the equations of motion: the dynamics module passes
arrays, this module returns numbers.

Safety (EN 14363 / UIC 518 practice [EN14363] [UIC518], docs/references.md; [L] for the
standard's text):

1. Low-pass at 20 Hz: a 4th-order Butterworth filter applied forward and backward
   (``scipy.signal.sosfiltfilt``), i.e. **zero phase**, combined magnitude |H|^2 = 1 /
   (1 + (f/20 Hz)^8): -6 dB at 20 Hz, 0.999 at 8.3 Hz, 1.5e-5 at 80 Hz. The standard asks for a
   low-pass of at least 20 Hz; zero phase keeps peaks in place along the track.
2. Y/Q per wheel is formed from the filtered Y and Q (Q floored at 1 kN against wheel lift).
3. 2 m sliding mean over **distance**: windows of 2 m, stepped by 0.5 m, fully inside the
   evaluated zone; the mean is the exact integral of the linearly interpolated signal over the
   window divided by 2 m.
4. Maxima over the windows: max (Y/Q)_2m over the wheels, max |sum Y|_2m over the wheelsets, and
   the limit (sum Y)_2m <= alpha (10 kN + P0/3) (study eq. 13 with alpha = 1).

Force signs: ``lateral_force_N[..., side]`` is the lateral force **of the rail on the wheel**
along the track y axis (left positive, docs/nomenclature.md); side 0 = left, 1 = right. The
guiding force of a wheel is the component that pushes the wheel away from its rail, toward the
track centre: Y_guide,L = -F_y,L, Y_guide,R = +F_y,R; the derailment quotient is
Y_guide / Q (positive when the flange or tread pushes the wheel toward the track centre).
sum-Y of a wheelset is F_y,L + F_y,R (the track-shifting force, sign kept; its maximum is taken
in absolute value).

Wear number (study eq. 11, read as an average over distance as docs/nomenclature.md states: the
printed ``(1/s_t) int T-gamma dt`` is dimensionally ``int T-gamma ds / s_t`` with ds = v dt)::

    f_wear = 1 / (x1 - x0) * int_{x0}^{x1} sum_patches T-gamma(x) dx      [N]

over the measured zone [x0, x1] (trapezoid rule in x, the zone ends interpolated). Per contact
zone the sum runs over the patches classified in that zone at each instant.

Zone rule: a patch is a **flange** patch or a **tread** patch by a selectable tread/flange rule
(``railwear.contact.wear_zones``: by the contact angle, the default, |delta| >= 0.2371 rad, the
slope of S1002 at its tread/flange-root breakpoint S = -26 mm; by the wheel profile coordinate
S < -26 mm; or by the rail region, the rail's gauge corner); the study's Figure 1 regions A
"wheel tread - rail head" and B "wheel flange - gauge corner". Contacts on the flange root
against the rail's gauge corner (the two-point tread + flange-root contact of a leading
wheelset in a 375 m curve, |delta| = 0.25-0.35 rad) are flange contacts by every rule, tread
contacts on the rail crown (|delta| < 0.12 rad) by none.
With the outer side from the layout (the right wheel on a curve to the left): zones
``inner_tread``, ``outer_tread``, ``outer_flange`` and ``inner_flange`` (rare: back-of-flange or
cant-excess contact; counted in ``total`` only in the summary, as the study has no such zone).

Rail wear numbers (issue 12; the rail's side of the same contacts): the frictional work of a
contact is dissipated in the one interface, so a patch's T-gamma [N = J/m] is the rail's as
much as the wheel's. What differs is the bookkeeping. A rail point sees every wheelset of a
passing vehicle, so the rail wear number sums the T-gamma of **all wheelsets** (per vehicle
passage), averaged like the wheel's over the distance the leading wheelset runs in the measured
zone (the trailing wheelsets over the same time window, i.e. up to the vehicle's length behind;
exact where the wear is uniform along the curve). The zones are the rail's: a contact is on the
**gauge corner** when the rail's own surface slope there, the signed contact angle less the rail
inclination, is at least ``RAIL_GAUGE_CORNER_SLOPE_RAD`` (0.2311 rad: 60E1 at the tangent point
of its R80 shoulder and R13 gauge-corner arcs, |u| = 25.988 mm [EN13674-1]), otherwise on the
**crown** (the head's R300 and R80 arcs). Zones ``outer_gauge_corner``, ``outer_crown``,
``inner_crown`` and ``inner_gauge_corner`` (rare; in ``total`` only). The compiled kernel
splits each wheel's T-gamma at this angle (``dynamics.model``, ``P_GCANG``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.signal import butter, sosfiltfilt

from railwear.contact.wear_zones import WEAR_ZONE_RULES, WearZoneRule, flange_mask
from railwear.errors import InputError

__all__ = [
    "RAIL_ZONES",
    "ZONES",
    "classify_zones",
    "rail_wear_numbers",
    "lowpass",
    "safety_summary",
    "sliding_mean",
    "wear_numbers",
]

#: Zone codes returned by :func:`classify_zones`.
ZONES = ("inner_tread", "outer_tread", "outer_flange", "inner_flange")
#: the default rule's boundary: atan of the S1002 slope at S = -26 mm (tread/root)
DEFAULT_FLANGE_ANGLE_RAD = WEAR_ZONE_RULES["contact_angle"].default
#: Rail contact zones of :func:`rail_wear_numbers`.
RAIL_ZONES = ("inner_crown", "outer_crown", "outer_gauge_corner", "inner_gauge_corner")
#: The rail's own surface slope [rad] from which a contact is on its gauge corner: that of 60E1
#: at the tangent point of its R80 and R13 arcs, |u| = 25.988 mm ([EN13674-1]; railwear's 60E1
#: head, ``profiles.standard``, has atan(dh/du) = 0.23111 rad there; the arcs' own geometry gives
#: asin((25.988 - 7.700) / 80) = 0.2306).
RAIL_GAUGE_CORNER_SLOPE_RAD = 0.2311
Q_FLOOR_N = 1.0e3
#: guiding force Y of a wheel from the rail's lateral force on it along track y, per side
#: (0 left, 1 right): the rail pushes a wheel toward the track centre (docs/nomenclature.md)
GUIDE_SIGN = np.array([-1.0, 1.0])


def attack_outward_sign(outer_side: str) -> float:
    """Factor turning a wheelset yaw psi (relative to the track tangent, positive to the left)
    into the angle of attack toward the outer rail: -1 on a left-hand curve (outer rail on the
    right), +1 on a right-hand curve (docs/nomenclature.md)."""
    if outer_side not in ("left", "right"):
        raise InputError(f"outer_side: {outer_side!r} is not 'left' or 'right'")
    return -1.0 if outer_side == "right" else 1.0


# ---------------------------------------------------------------------- filtering
def _check_dt(t_s: np.ndarray) -> float:
    t = np.asarray(t_s, dtype=np.float64)
    if t.ndim != 1 or t.size < 2:
        raise InputError("t_s: expected at least two time samples")
    d = np.diff(t)
    dt = float(d.mean())
    if dt <= 0.0 or np.max(np.abs(d - dt)) > 1e-6 * dt:
        raise InputError("t_s: samples must be equally spaced in time (constant output step)")
    return dt


def lowpass(signal: np.ndarray, dt_s: float, cutoff_hz: float = 20.0, order: int = 4,
            axis: int = 0) -> np.ndarray:
    """Zero-phase Butterworth low-pass (module docstring, step 1) along ``axis``.

    ``dt_s`` the sample step [s]; the sampling rate must exceed 2.5 x ``cutoff_hz``, otherwise
    an :class:`InputError` (a coarser output cannot represent the filtered signal).
    """
    fs = 1.0 / dt_s
    if fs <= 2.5 * cutoff_hz:
        raise InputError(
            f"dt_s: {dt_s:g} s (sampling {fs:g} Hz) is too coarse for a {cutoff_hz:g} Hz "
            f"low-pass; output at least every {1.0 / (2.5 * cutoff_hz):g} s"
        )
    x = np.asarray(signal, dtype=np.float64)
    sos = butter(order, cutoff_hz, btype="low", fs=fs, output="sos")
    padlen = min(3 * (2 * len(sos) + 1), x.shape[axis] - 1)
    return sosfiltfilt(sos, x, axis=axis, padlen=padlen)


# ---------------------------------------------------------------------- sliding mean
def sliding_mean(x_m: np.ndarray, signal: np.ndarray, window_m: float = 2.0,
                 step_m: float = 0.5, zone_m: tuple[float, float] | None = None
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Sliding mean over distance (module docstring, step 3); returns (centres [m], means).

    ``signal`` has the distance as its first axis (further axes are kept). Windows
    [a, a + window_m] start at zone start + k step_m and lie fully inside ``zone_m`` (default:
    the whole x range). Raises if the zone is shorter than one window.
    """
    x = np.asarray(x_m, dtype=np.float64)
    f = np.asarray(signal, dtype=np.float64)
    if np.any(np.diff(x) <= 0.0):
        raise InputError("x_m: distance must increase strictly along the history")
    lo, hi = (x[0], x[-1]) if zone_m is None else (max(zone_m[0], x[0]), min(zone_m[1], x[-1]))
    if hi - lo < window_m - 1e-9:
        raise InputError(
            f"zone_m: {hi - lo:g} m of history in the zone is shorter than the {window_m:g} m "
            "window"
        )
    n_win = int(math.floor((hi - lo - window_m) / step_m + 1e-9)) + 1
    starts = lo + step_m * np.arange(n_win)
    # cumulative trapezoid integral, exact for the piecewise-linear interpolant
    inc = 0.5 * (f[1:] + f[:-1]) * np.diff(x).reshape((-1,) + (1,) * (f.ndim - 1))
    cum = np.concatenate((np.zeros((1,) + f.shape[1:]), np.cumsum(inc, axis=0)), axis=0)
    ia = _integral_at(x, f, cum, starts)
    ib = _integral_at(x, f, cum, starts + window_m)
    return starts + 0.5 * window_m, (ib - ia) / window_m


def _integral_at(x, f, cum, xq):
    """int_{x[0]}^{xq} f dx of the linear interpolant (vectorised over xq)."""
    i = np.clip(np.searchsorted(x, xq, side="right") - 1, 0, len(x) - 2)
    h = x[i + 1] - x[i]
    t = ((xq - x[i]) / h).reshape((-1,) + (1,) * (f.ndim - 1))
    dx = (xq - x[i]).reshape(t.shape)
    fx = f[i] + t * (f[i + 1] - f[i])
    return cum[i] + 0.5 * (f[i] + fx) * dx


# ---------------------------------------------------------------------- safety
@dataclass(frozen=True)
class SafetyResult:
    """EN 14363-style results. Arrays per wheelset w and side (0 left, 1 right).

    ``max_Y_over_Q`` max over wheels of (Y_guide/Q)_2m; ``max_sum_Y_2m_N`` max over wheelsets of
    |sum Y|_2m; ``sum_Y_limit_N`` alpha (10 kN + P0/3); ``max_Y_over_Q_per_wheel`` (n_ws, 2);
    ``max_sum_Y_2m_per_wheelset_N`` (n_ws,); ``max_guiding_force_N`` (n_ws, 2) of the 20 Hz
    filtered Y_guide (no mean); ``window_centres_m`` and the 2 m series
    ``y_over_q_2m`` (n_win, n_ws, 2), ``sum_y_2m_N`` (n_win, n_ws); ``max_delta_Q_over_Q`` the
    largest wheel unloading (Q0 - Q)/Q0 of the 20 Hz filtered Q in the zone, Q0 = P0/2 the static
    wheel load (per wheel in ``delta_Q_over_Q_per_wheel``, (n_ws, 2)); EN 14363 limits the
    unloading to 0.6 on twisted track, as commonly quoted ([EN14363] [L]): on a curve it is the
    inner wheel's share of the cant excess and the dynamic unloading.
    """

    max_Y_over_Q: float
    max_sum_Y_2m_N: float
    sum_Y_limit_N: float
    max_Y_over_Q_per_wheel: np.ndarray
    max_sum_Y_2m_per_wheelset_N: np.ndarray
    max_guiding_force_N: np.ndarray
    window_centres_m: np.ndarray
    y_over_q_2m: np.ndarray
    sum_y_2m_N: np.ndarray
    max_delta_Q_over_Q: float = float("nan")
    delta_Q_over_Q_per_wheel: np.ndarray | None = None

    def summary(self) -> dict[str, float]:
        """The safety part of ``SimulationResult.summary()`` (team contract)."""
        return {"max_Y_over_Q": float(self.max_Y_over_Q),
                "max_sum_Y_2m_kN": float(self.max_sum_Y_2m_N) / 1e3,
                "sum_Y_limit_kN": float(self.sum_Y_limit_N) / 1e3,
                "max_delta_Q_over_Q": float(self.max_delta_Q_over_Q)}


def _as_wheel_array(name: str, a: np.ndarray, n_t: int) -> np.ndarray:
    a = np.asarray(a, dtype=np.float64)
    if a.ndim == 2:
        a = a[:, None, :]
    if a.ndim != 3 or a.shape[0] != n_t or a.shape[2] != 2:
        raise InputError(f"{name}: expected shape (n_t, n_wheelsets, 2) or (n_t, 2) with n_t = "
                         f"{n_t}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise InputError(f"{name}: contains non-finite values")
    return a


def safety_summary(t_s: np.ndarray, x_m: np.ndarray, lateral_force_N: np.ndarray,
                   vertical_force_N: np.ndarray, static_axle_load_N: float,
                   zone_m: tuple[float, float] | None = None, alpha: float = 1.0,
                   cutoff_hz: float = 20.0, offsets_m: np.ndarray | None = None
                   ) -> SafetyResult:
    """Y/Q and sum-Y per EN 14363 practice (module docstring, steps 1-4).

    ``lateral_force_N`` and ``vertical_force_N``: (n_t, n_wheelsets, 2) or (n_t, 2) forces of
    the rails on the wheels [N] (lateral along track y, vertical Q >= 0 upward on the wheel);
    ``static_axle_load_N`` P0 [N]; ``zone_m`` the evaluated zone (default all). ``x_m`` is the
    position of the first wheelset; ``offsets_m`` (n_wheelsets,) the distance of each wheelset
    behind it [m] (default 0): every wheelset is evaluated where it is, its 2 m windows placed
    by its own position x_m - offset (EN 14363 evaluates a wheelset's forces at its own track
    position; placing all by the first wheelset put a bogie's rear wheelsets, 16 m behind, in
    the transition while the first was in the curve). The windows are those of the part of
    the zone that every wheelset covers; a history too short for that (a truncated run) is
    evaluated by the first wheelset's position.
    """
    dt = _check_dt(t_s)
    n_t = len(t_s)
    fy = _as_wheel_array("lateral_force_N", lateral_force_N, n_t)
    q = _as_wheel_array("vertical_force_N", vertical_force_N, n_t)
    nw = fy.shape[1]
    off = np.zeros(nw) if offsets_m is None else np.asarray(offsets_m, dtype=np.float64)
    if off.shape != (nw,) or not np.all(np.isfinite(off)) or np.any(off < 0.0):
        raise InputError(f"offsets_m: expected {nw} finite distances >= 0 [m], got {off!r}")
    fy_f = lowpass(fy, dt, cutoff_hz)
    q_f = lowpass(q, dt, cutoff_hz)
    guide = fy_f * GUIDE_SIGN
    yq = guide / np.maximum(q_f, Q_FLOOR_N)
    sum_y = fy_f.sum(axis=2)
    x = np.asarray(x_m, dtype=np.float64)
    lo = x[0] if zone_m is None else zone_m[0]
    hi = x[-1] if zone_m is None else zone_m[1]
    zone = (max(lo, x[0] - off.min()), min(hi, x[-1] - off.max()))
    if zone[1] - zone[0] < 2.0 and np.any(off > 0.0):
        # a history too short for every wheelset to cover a window of the zone (a truncated
        # run): each evaluated by the first wheelset's position, as a whole-history check
        off = np.zeros(nw)
        zone = (max(lo, x[0]), min(hi, x[-1]))
    yq2, sy2, peak, unload = [], [], [], []
    centres = np.zeros(0)
    q0 = 0.5 * static_axle_load_N
    for w in range(nw):
        xw = x - off[w]
        centres, yq2_w = sliding_mean(xw, yq[:, w], zone_m=zone)
        _, sy2_w = sliding_mean(xw, sum_y[:, w], zone_m=zone)
        yq2.append(yq2_w)
        sy2.append(sy2_w)
        inside = (xw >= zone[0]) & (xw <= zone[1])
        peak.append(guide[inside, w].max(axis=0))
        unload.append((q0 - q_f[inside, w].min(axis=0)) / q0 if q0 > 0.0 else np.full(2, np.nan))
    yq2 = np.stack(yq2, axis=1)
    sy2 = np.stack(sy2, axis=1)
    per_wheel = yq2.max(axis=0)
    per_ws = np.abs(sy2).max(axis=0)
    return SafetyResult(
        max_Y_over_Q=float(per_wheel.max()),
        max_sum_Y_2m_N=float(per_ws.max()),
        sum_Y_limit_N=alpha * (10.0e3 + static_axle_load_N / 3.0),
        max_Y_over_Q_per_wheel=per_wheel,
        max_sum_Y_2m_per_wheelset_N=per_ws,
        max_guiding_force_N=np.stack(peak),
        window_centres_m=centres,
        y_over_q_2m=yq2,
        sum_y_2m_N=sy2,
        max_delta_Q_over_Q=float(np.max(unload)),
        delta_Q_over_Q_per_wheel=np.stack(unload),
    )


# ---------------------------------------------------------------------- wear number
def classify_zones(contact_angle_rad: np.ndarray, patch_side: np.ndarray,
                   outer_side: str = "right", rule: WearZoneRule | None = None, *,
                   wheel_s_m: np.ndarray | None = None,
                   rail_inclination_rad: float = 0.0) -> np.ndarray:
    """Zone code (index into :data:`ZONES`) of every patch sample (module docstring rule).

    ``contact_angle_rad`` (n_t, n_patch) signed (> 0 toward the wheel's flange side);
    ``patch_side`` (n_patch,) 0 = left wheel, 1 = right wheel; ``outer_side`` "right" (curve to
    the left) or "left"; ``rule`` the tread/flange rule (default: contact angle >= 0.2371 rad),
    with ``wheel_s_m`` (n_t, n_patch) and ``rail_inclination_rad`` where the rule needs them.
    """
    ang = np.asarray(contact_angle_rad, dtype=np.float64)
    side = np.asarray(patch_side)
    if side.ndim != 1 or ang.ndim != 2 or ang.shape[1] != side.size:
        raise InputError(f"patch_side: expected shape (n_patch,) matching contact_angle_rad "
                         f"(n_t, n_patch); got {side.shape} and {ang.shape}")
    if not np.all(np.isin(side, (0, 1))):
        raise InputError("patch_side: entries must be 0 (left wheel) or 1 (right wheel)")
    if outer_side not in ("left", "right"):
        raise InputError(f"outer_side: {outer_side!r} is not one of 'left', 'right'")
    outer = side == (1 if outer_side == "right" else 0)
    flange = flange_mask(rule or WearZoneRule(), ang, wheel_s_m, rail_inclination_rad)
    code = np.where(outer, np.where(flange, 2, 1), np.where(flange, 3, 0))
    return code.astype(np.int64)


def zone_average(x_m: np.ndarray, values: np.ndarray, zone_m: tuple[float, float]
                 ) -> np.ndarray:
    """Mean over distance (1/(x1-x0)) int_{x0}^{x1} values dx (trapezoid; ends interpolated).

    ``values`` has the distance as its first axis.
    """
    x = np.asarray(x_m, dtype=np.float64)
    v = np.asarray(values, dtype=np.float64)
    x0, x1 = zone_m
    if not (x[0] <= x0 < x1 <= x[-1] + 1e-9):
        raise InputError(f"zone_m: ({x0:g}, {x1:g}) m must lie inside the history "
                         f"{x[0]:g}-{x[-1]:g} m with start < end")
    x1 = min(x1, x[-1])
    inc = 0.5 * (v[1:] + v[:-1]) * np.diff(x).reshape((-1,) + (1,) * (v.ndim - 1))
    cum = np.concatenate((np.zeros((1,) + v.shape[1:]), np.cumsum(inc, axis=0)), axis=0)
    ints = _integral_at(x, v, cum, np.array([x0, x1]))
    return (ints[1] - ints[0]) / (x1 - x0)


def wear_numbers(x_m: np.ndarray, tgamma_N: np.ndarray, contact_angle_rad: np.ndarray,
                 patch_side: np.ndarray, zone_m: tuple[float, float], outer_side: str = "right",
                 rule: WearZoneRule | None = None, *, wheel_s_m: np.ndarray | None = None,
                 rail_inclination_rad: float = 0.0) -> dict[str, float]:
    """Wear number f_wear [N] per zone and total (study eq. 11, module docstring).

    ``tgamma_N`` (n_t, n_patch) T-gamma of each patch slot of the leading wheelset [N] (0 when
    the slot has no contact), ``contact_angle_rad`` (n_t, n_patch), ``patch_side`` (n_patch,);
    ``zone_m`` the measured zone [m]; ``rule``, ``wheel_s_m``, ``rail_inclination_rad`` the
    tread/flange rule and what it reads (:func:`classify_zones`). Returns {"inner_tread",
    "outer_tread", "outer_flange", "inner_flange", "total"}; ``total`` is the zone-independent
    average of the sum over all patches (equal to the sum of the four zones).
    """
    tg = np.asarray(tgamma_N, dtype=np.float64)
    if tg.shape != np.shape(contact_angle_rad):
        raise InputError(f"tgamma_N: shape {tg.shape} differs from contact_angle_rad "
                         f"{np.shape(contact_angle_rad)}")
    if tg.shape[0] != len(x_m):
        raise InputError(f"tgamma_N: {tg.shape[0]} samples but x_m has {len(x_m)}")
    if np.any(tg < -1e-9 * max(1.0, float(np.max(np.abs(tg))))):
        raise InputError("tgamma_N: T-gamma must be >= 0 (creep forces oppose the creepages)")
    code = classify_zones(contact_angle_rad, patch_side, outer_side, rule, wheel_s_m=wheel_s_m,
                          rail_inclination_rad=rail_inclination_rad)
    per_zone = np.stack([np.where(code == z, tg, 0.0).sum(axis=1) for z in range(len(ZONES))],
                        axis=1)
    means = zone_average(x_m, per_zone, zone_m)
    out = {name: float(means[i]) for i, name in enumerate(ZONES)}
    out["total"] = float(zone_average(x_m, tg.sum(axis=1), zone_m))
    return out


def rail_wear_numbers(x_m: np.ndarray, tgamma_wheel_N: np.ndarray,
                      tgamma_gauge_corner_N: np.ndarray, zone_m: tuple[float, float],
                      outer_side: str = "right") -> dict[str, float]:
    """Rail wear numbers [N = J per metre of rail, per vehicle passage] per rail zone and total
    (module docstring: all wheelsets, the rail's gauge corner and crown).

    ``tgamma_wheel_N`` (n_t, n_ws, 2) every wheel's T-gamma (side 0 left, 1 right),
    ``tgamma_gauge_corner_N`` (n_t, n_ws, 2) its part with the contact on the rail's gauge
    corner; ``x_m`` the leading wheelset's position, ``zone_m`` the measured zone. Returns
    {"inner_crown", "outer_crown", "outer_gauge_corner", "inner_gauge_corner", "total"}.
    """
    tg = np.asarray(tgamma_wheel_N, dtype=np.float64)
    gc = np.asarray(tgamma_gauge_corner_N, dtype=np.float64)
    if tg.ndim != 3 or tg.shape[2] != 2 or gc.shape != tg.shape:
        raise InputError(f"tgamma_wheel_N: expected (n_t, n_wheelsets, 2) arrays of the same "
                         f"shape, got {tg.shape} and {gc.shape}")
    if tg.shape[0] != len(x_m):
        raise InputError(f"tgamma_wheel_N: {tg.shape[0]} samples but x_m has {len(x_m)}")
    scale = max(1.0, float(np.max(np.abs(tg))) if tg.size else 1.0)
    if np.any(gc < -1e-9 * scale) or np.any(gc > tg + 1e-9 * scale):
        raise InputError("tgamma_gauge_corner_N: must lie in [0, tgamma_wheel_N] (a part of "
                         "each wheel's T-gamma)")
    if outer_side not in ("left", "right"):
        raise InputError(f"outer_side: {outer_side!r} is not one of 'left', 'right'")
    outer = 1 if outer_side == "right" else 0
    corner = gc.sum(axis=1)  # (n_t, 2): all wheelsets
    crown = np.maximum(tg - gc, 0.0).sum(axis=1)
    per = np.column_stack([crown[:, 1 - outer], crown[:, outer], corner[:, outer],
                           corner[:, 1 - outer]])
    means = zone_average(x_m, per, zone_m)
    out = {name: float(means[i]) for i, name in enumerate(RAIL_ZONES)}
    out["total"] = float(zone_average(x_m, tg.sum(axis=(1, 2)), zone_m))
    return out


def wear_summary(wear: dict[str, float]) -> dict[str, dict[str, float]]:
    """The wear part of ``SimulationResult.summary()``: {"wear_number_N": {inner_tread,
    outer_tread, outer_flange, total}} (inner-flange wear is included in total only)."""
    keys = ("inner_tread", "outer_tread", "outer_flange", "total")
    return {"wear_number_N": {k: float(wear[k]) for k in keys}}
