"""Elastic multi-point contact tables: contact candidates tabulated once per profile pair,
gauge, inclination and wheel radius, read by a compiled lookup inside the simulation.

For one wheel on its rail (side-local frame, ``railwear.contact.geometry``) the table holds, on a
grid of the lateral displacement y of the wheel's **taping point** from its nominal position
(side-local, fine step, default 0.05 mm) and the roll angle phi (side-local, default step 2.5 mrad
over +-15 mrad; the wheel rotated about its taping point), every contact candidate (local
minimum of the vertical gap, up to ``n_candidates``), each with its vertical gap at the
reference height, position on wheel and rail, contact angle, rolling radius and principal
curvatures (the fields ``F_*`` of :mod:`railwear.contact.geometry`).

Tabulating against the taping point rather than the wheelset centre matters: a roll of 1 mrad
about the axle moves the wheel 0.46 mm sideways over the rail, which would make the candidates
jump between roll nodes; about the taping point the gap varies linearly with roll.

Use in a simulation: :func:`taping_point` maps the wheelset centre (y_c, z_c) and roll to the
table coordinates (y_rel, z_rel); with the rail raised by dz_rail, candidate k has the vertical
penetration

    delta_v,k = -(gap_k(y_rel, phi) + z_rel - dz_rail)         [m], in contact if > 0

and the normal approach delta_n,k = delta_v,k cos(angle_k) (locally parallel surfaces), which
goes into the Hertz force-approach law with the curvatures of the candidate. The right wheel uses
its own table (or the left one when both sides are equal) with y -> -y, phi -> -phi.

Interpolation: bilinear in (y, phi) when the four surrounding nodes hold the same candidates
(same count, wheel positions within 2 mm); otherwise the nearest node is used, so a candidate
never blends with a different one across a contact jump. The gap at a candidate at distance s
from the taping point varies by about s dphi between roll nodes, linearly, so the bilinear
interpolation error is of order |s| dphi^2 / 8 (below 0.05 um for 2.5 mrad), far below the
penetrations of 20-150 um of wheel-rail contact.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from railwear.contact.geometry import (
    N_FIELDS,
    WheelsetOnTrack,
    contact_candidates,
)
from railwear.errors import require_range


@njit(cache=True)
def taping_point(y_c, z_c, phi, y_tape, r0):
    """Side-local table coordinates of a wheel: the lateral displacement of its taping point
    from the nominal position and its height over the rail-top level [m, m], for the wheelset
    centre at (y_c, z_c) (nominal: (0, r0)) rolled by ``phi`` (side-local).

    Y_tp = y_c + y_tape cos(phi) + r0 sin(phi),  Z_tp = z_c + y_tape sin(phi) - r0 cos(phi).
    """
    y_rel = y_c + y_tape * math.cos(phi) + r0 * math.sin(phi) - y_tape
    z_rel = z_c + y_tape * math.sin(phi) - r0 * math.cos(phi)
    return y_rel, z_rel


@njit(cache=True)
def _build(s, f, f1, f2, r0, y_tape, ry0, rdy, rz, rz1, rz2, ys, rolls, prominence, window,
           data, count):
    buf = np.empty((4, s.size))
    tmp = np.empty((data.shape[2], data.shape[3]))
    for j in range(rolls.size):
        phi = rolls[j]
        for i in range(ys.size):
            # wheelset centre that puts the taping point at (y_tape + ys[i], 0)
            y_c = ys[i] + y_tape - (y_tape * math.cos(phi) + r0 * math.sin(phi))
            z_c = -(y_tape * math.sin(phi) - r0 * math.cos(phi))
            n = contact_candidates(s, f, f1, f2, r0, y_tape, ry0, rdy, rz, rz1, rz2,
                                   y_c, z_c, phi, 0.0, prominence, window, tmp, buf)
            count[j, i] = n
            for k in range(n):
                for q in range(tmp.shape[1]):
                    data[j, i, k, q] = tmp[k, q]


@njit(cache=True)
def table_lookup(data, count, y0, dy, roll0, droll, y, roll, out):
    """Contact candidates at (y, roll) from a contact table; returns their count, -1 if (y, roll)
    lies outside the table. ``out`` is (NC, N_FIELDS). Compiled; ~0.1 us per call."""
    nr, ny = count.shape
    ty = (y - y0) / dy
    tr = (roll - roll0) / droll
    if ty < 0.0 or ty > ny - 1 or tr < 0.0 or tr > nr - 1:
        return -1
    i = int(ty)
    j = int(tr)
    if i > ny - 2:
        i = ny - 2
    if j > nr - 2:
        j = nr - 2
    wy = ty - i
    wr = tr - j
    n = count[j, i]
    same = (count[j, i + 1] == n and count[j + 1, i] == n and count[j + 1, i + 1] == n)
    if same:
        for k in range(n):
            s0 = data[j, i, k, 1]
            if (abs(data[j, i + 1, k, 1] - s0) > 2e-3 or abs(data[j + 1, i, k, 1] - s0) > 2e-3
                    or abs(data[j + 1, i + 1, k, 1] - s0) > 2e-3):
                same = False
                break
    if same:
        w00 = (1.0 - wy) * (1.0 - wr)
        w01 = wy * (1.0 - wr)
        w10 = (1.0 - wy) * wr
        w11 = wy * wr
        for k in range(n):
            for q in range(data.shape[3]):
                out[k, q] = (w00 * data[j, i, k, q] + w01 * data[j, i + 1, k, q]
                             + w10 * data[j + 1, i, k, q] + w11 * data[j + 1, i + 1, k, q])
        return n
    ii = i + 1 if wy >= 0.5 else i
    jj = j + 1 if wr >= 0.5 else j
    n = count[jj, ii]
    for k in range(n):
        for q in range(data.shape[3]):
            out[k, q] = data[jj, ii, k, q]
    return n


@dataclass(frozen=True, eq=False)
class ContactTable:
    """The contact table of one wheel/rail pair (see the module docstring).

    ``data[j, i, k, :]`` holds candidate k at roll ``roll0 + j droll`` and lateral displacement
    ``y0 + i dy``; ``count[j, i]`` the number of candidates there.
    """

    y0: float
    dy: float
    roll0: float
    droll: float
    data: np.ndarray
    count: np.ndarray
    side: int
    r0: float
    gauge_m: float
    rail_inclination_rad: float

    @property
    def y_range(self) -> tuple[float, float]:
        return self.y0, self.y0 + self.dy * (self.count.shape[1] - 1)

    @property
    def roll_range(self) -> tuple[float, float]:
        return self.roll0, self.roll0 + self.droll * (self.count.shape[0] - 1)

    def lookup(self, y_m: float, roll_rad: float) -> np.ndarray:
        """Candidates (n, N_FIELDS) at the side-local taping-point displacement ``y_m`` and roll
        (Python entry;
        inside compiled code call :func:`table_lookup` on ``data``/``count`` directly)."""
        out = np.empty((self.data.shape[2], N_FIELDS))
        n = table_lookup(self.data, self.count, self.y0, self.dy, self.roll0, self.droll,
                         float(y_m), float(roll_rad), out)
        if n < 0:
            (a, b), (c, d) = self.y_range, self.roll_range
            raise ValueError(
                f"contact table: (y, roll) = ({y_m * 1e3:.3f} mm, {roll_rad * 1e3:.3f} mrad) "
                f"outside the table [{a * 1e3:g}, {b * 1e3:g}] mm x [{c * 1e3:g}, {d * 1e3:g}] mrad"
            )
        return out[:n].copy()


def build_contact_table(geometry: WheelsetOnTrack, side: int, *,
                        y_max_m: float | None = None, dy_m: float = 5e-5,
                        roll_max_rad: float = 0.015, droll_rad: float = 0.0025,
                        n_candidates: int = 4, window_m: float = 1e-3,
                        prominence_m: float = 5e-6) -> ContactTable:
    """Tabulate the contact candidates of wheel ``side`` (0 left, 1 right) of ``geometry``.

    The lateral range is +-``y_max_m`` (default: the larger of 15 mm and half the flangeway
    play + 6 mm, so that flange contact is inside the table for any gauge), step ``dy_m``.
    """
    if y_max_m is None:
        y_max_m = max(0.015, 0.5 * geometry.flangeway_play_m() + 0.006)
    require_range("y_max_m", y_max_m, 1e-3, 0.05, "m")
    require_range("dy_m", dy_m, 1e-6, 1e-3, "m")
    require_range("roll_max_rad", roll_max_rad, 0.0, 0.05, "rad")
    require_range("droll_rad", droll_rad, 1e-5, 0.01, "rad")
    ny = int(round(2 * y_max_m / dy_m)) + 1
    ys = -y_max_m + dy_m * np.arange(ny)
    nr = max(int(round(2 * roll_max_rad / droll_rad)) + 1, 2)
    rolls = -roll_max_rad + droll_rad * np.arange(nr) if roll_max_rad > 0 else np.array(
        [-droll_rad / 2, droll_rad / 2])
    sd = geometry.sides[side]
    data = np.full((nr, ny, n_candidates, N_FIELDS), np.nan)
    count = np.zeros((nr, ny), np.int64)
    _build(sd.wheel.s, sd.wheel.f, sd.wheel.f1, sd.wheel.f2, sd.r0, sd.y_tape,
           sd.rail.y0, sd.rail.dy, sd.rail.z, sd.rail.z1, sd.rail.z2, ys, rolls,
           prominence_m, window_m, data, count)
    return ContactTable(float(ys[0]), dy_m, float(rolls[0]), float(rolls[1] - rolls[0]), data,
                        count, side, sd.r0, geometry.gauge_m, geometry.rail_inclination_rad)


def build_wheelset_tables(geometry: WheelsetOnTrack, **options) -> tuple[ContactTable,
                                                                          ContactTable]:
    """Both wheels' tables; the right one is the left one when the two sides are identical."""
    left = build_contact_table(geometry, 0, **options)
    same = (geometry.wheel_left is geometry.wheel_right
            and geometry.rail_left is geometry.rail_right
            and geometry.wheel_radius_left_m == geometry.wheel_radius_right_m)
    right = left if same else build_contact_table(geometry, 1, **options)
    return left, right


def main_candidate(c: np.ndarray) -> np.ndarray:
    """The candidate with the lowest gap (the one a rigid analysis would report)."""
    return c[int(np.argmin(c[:, 0]))]


