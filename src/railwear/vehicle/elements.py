"""Compiled force-element kernels, one per element type of ``railwear.vehicle.assembly``.

Each kernel maps the relative motion of its two bodies at the attachment point, expressed in the
track frame at body B (``d = r_A - r_B`` [m], its rate ``v`` [m/s]; the relative rotations
``a = (phi, theta, psi)_A - (...)_B`` [rad] and their rates ``w`` [rad/s]), its parameter row
``p`` (the order of ``element_types.ELEMENT_TYPES``, then the derived values the assembly adds), its
slider states ``s1, s2`` and, for the friction face and the guide, the vertical load ``q`` [N]
of the group it takes its normal force from, to

    (F_x, F_y, F_z, M_x, M_y, M_z, ds1/dt, ds2/dt, out)

the force [N] and moment [N m] on body A (the reaction acts on B), the slider rates and one
recorded quantity (the guide's displacement off its face). The force laws are those of
:mod:`railwear.vehicle.force_elements` (readable references there); this module only says which
law acts in which direction. ``element_forces`` dispatches on the type code;
``element_forces_reference`` is its plain-Python twin over the readable laws, and
tests/vehicle/test_elements.py holds the two together on random inputs.
"""

from __future__ import annotations

import math

from numba import njit

from railwear.vehicle.element_types import (
    T_BUMP_STOP,
    T_CENTRE_BOWL,
    T_FRICTION_FACE,
    T_GUIDE,
    T_NESTED_SPRING,
    T_ROTATIONAL_SPRING,
    T_SIDE_BEARER,
    T_SPRING_DAMPER,
    T_TABLE_STOP,
)
from railwear.vehicle.force_elements import (
    axlebox_guide,
    bump_stop,
    centre_bowl_roll_torque,
    friction_1d,
    friction_2d,
    nested_springs,
    side_bearer_vertical,
)

# type codes (railwear.vehicle.element_types, the registry)
_SD, _ROT, _NEST, _BUMP, _TAB = (T_SPRING_DAMPER, T_ROTATIONAL_SPRING, T_NESTED_SPRING,
                                 T_BUMP_STOP, T_TABLE_STOP)
_FACE, _GUIDE, _SB, _BOWL = T_FRICTION_FACE, T_GUIDE, T_SIDE_BEARER, T_CENTRE_BOWL


@njit(cache=True)
def table_stop_force(d, p):
    """Symmetric tabulated stop: p = (n, d_1..d_n, F_1..F_n); returns the force on A [N],
    -sign(d) F(|d|), linear between the points, zero below d_1 and extrapolated with the last
    segment's slope beyond d_n."""
    n = int(p[0])
    a = abs(d)
    if a <= p[1]:
        return 0.0
    f = 0.0
    if a >= p[n]:
        slope = (p[2 * n] - p[2 * n - 1]) / (p[n] - p[n - 1])
        f = p[2 * n] + slope * (a - p[n])
    else:
        for i in range(1, n):
            if a < p[1 + i]:
                t = (a - p[i]) / (p[1 + i] - p[i])
                f = p[n + i] + t * (p[n + 1 + i] - p[n + i])
                break
    return -f if d > 0.0 else f


@njit(cache=True, inline="always")
def element_forces(typ, direction, d0, d1, d2, v0, v1, v2, a0, a1, a2, w0, w1, w2, p, s1, s2,
                   q, nexp):
    """Forces, moments on A, slider rates and the recorded quantity of one element (module
    docstring); ``direction`` 0/1/2 (x/y/z) for the stops."""
    fx = 0.0
    fy = 0.0
    fz = 0.0
    mx = 0.0
    my = 0.0
    mz = 0.0
    r1 = 0.0
    r2 = 0.0
    out = 0.0
    if typ == _SD:
        # p: kx ky kz cx cy cz f0z
        fx = -p[0] * d0 - p[3] * v0
        fy = -p[1] * d1 - p[4] * v1
        fz = p[6] - p[2] * d2 - p[5] * v2
    elif typ == _ROT:
        # p: k_roll k_pitch k_yaw c_roll c_pitch c_yaw
        mx = -p[0] * a0 - p[3] * w0
        my = -p[1] * a1 - p[4] * w1
        mz = -p[2] * a2 - p[5] * w2
    elif typ == _NEST:
        # p: k_o k_i c_i smoothing k_os k_is c_v d0; compression = d0 - d_z
        fz, ksh = nested_springs(p[7] - d2, p[0], p[1], p[2], p[3], p[4], p[5])
        fz -= p[6] * v2
        fx = -ksh * d0
        fy = -ksh * d1
    elif typ == _BUMP:
        # p: clearance_neg clearance_pos k smoothing
        if direction == 0:
            fx = bump_stop(d0, v0, p[0], p[1], p[2], 0.0, 0.0, p[3])
        elif direction == 1:
            fy = bump_stop(d1, v1, p[0], p[1], p[2], 0.0, 0.0, p[3])
        else:
            fz = bump_stop(d2, v2, p[0], p[1], p[2], 0.0, 0.0, p[3])
    elif typ == _TAB:
        if direction == 0:
            fx = table_stop_force(d0, p)
        elif direction == 1:
            fy = table_stop_force(d1, p)
        else:
            fz = table_stop_force(d2, p)
    elif typ == _FACE:
        # p: mu alpha share e_slip f_coef(= mu share tan alpha); face normal to x
        fmax = p[4] * max(q, 0.0)
        fy, fz, r1, r2, _pw = friction_2d(d1, d2, s1, s2, v1, v2, max(fmax, 1e-3), p[3], nexp)
    elif typ == _GUIDE:
        # p: alpha share clearance k c smoothing n_coef(= share tan alpha) e_p
        e_p = p[7]
        u = -d0 * e_p
        f_box = axlebox_guide(u, -v0 * e_p, p[6] * max(q, 0.0), p[2], p[3], p[4], p[5])
        fx = -e_p * f_box
        out = u
    elif typ == _SB:
        # p: preload k clearance k_stop smoothing mu e_slip
        n_sb = side_bearer_vertical(-d2, -v2, p[0], p[1], p[2], p[3], p[4], 0.0)
        fx, r1, _pw = friction_1d(d0, s1, v0, max(p[5] * n_sb, 1e-3), p[6], nexp)
        fz = n_sb
        out = d0
    elif typ == _BOWL:
        # p: kz ky c clr_x k_x smoothing R k_roll mu e_slip N0
        n_cb = p[10] - p[0] * d2
        if n_cb < 0.0:
            n_cb = 0.0
        fy = -p[1] * d1 - p[2] * v1
        fz = n_cb - p[2] * v2
        fx = bump_stop(d0, v0, p[3], p[3], p[4], 0.0, 0.0, p[5])
        mx = centre_bowl_roll_torque(a0, n_cb, p[6], p[7])
        t_lim = p[8] * n_cb * (2.0 / 3.0) * p[6]
        e_rot = p[9] / (2.0 / 3.0 * p[6])
        mz, r1, _pw = friction_1d(a2, s1, w2, max(t_lim, 1e-3), e_rot, nexp)
        out = a2
    return fx, fy, fz, mx, my, mz, r1, r2, out


def element_forces_reference(typ, direction, d, v, a, w, p, s1, s2, q, nexp):
    """Plain-Python twin of :func:`element_forces` (vectors as sequences), for the readable
    right-hand side; same laws from ``force_elements``' readable references."""
    from railwear.vehicle import force_elements as fe

    F = [0.0, 0.0, 0.0]
    M = [0.0, 0.0, 0.0]
    rates = [0.0, 0.0]
    out = 0.0
    if typ == _SD:
        F = [-p[0] * d[0] - p[3] * v[0], -p[1] * d[1] - p[4] * v[1],
             p[6] - p[2] * d[2] - p[5] * v[2]]
    elif typ == _ROT:
        M = [-p[i] * a[i] - p[3 + i] * w[i] for i in range(3)]
    elif typ == _NEST:
        fz, ksh = fe.nested_springs_reference(p[7] - d[2], *p[:6])
        F = [-ksh * d[0], -ksh * d[1], fz - p[6] * v[2]]
    elif typ == _BUMP:
        F[direction] = fe.bump_stop_reference(d[direction], v[direction], p[0], p[1], p[2],
                                              0.0, 0.0, p[3])
    elif typ == _TAB:
        n = int(p[0])
        xs, fs = list(p[1:1 + n]), list(p[1 + n:1 + 2 * n])
        x = abs(d[direction])
        if x <= xs[0]:
            f = 0.0
        elif x >= xs[-1]:
            f = fs[-1] + (fs[-1] - fs[-2]) / (xs[-1] - xs[-2]) * (x - xs[-1])
        else:
            i = next(j for j in range(1, n) if x < xs[j])
            f = fs[i - 1] + (x - xs[i - 1]) / (xs[i] - xs[i - 1]) * (fs[i] - fs[i - 1])
        F[direction] = -math.copysign(f, d[direction]) if f else 0.0
    elif typ == _FACE:
        fmax = max(p[4] * max(q, 0.0), 1e-3)
        fy, fz, r1, r2, _ = fe.friction_2d_reference(d[1], d[2], s1, s2, v[1], v[2], fmax,
                                                     p[3], nexp)
        F = [0.0, fy, fz]
        rates = [r1, r2]
    elif typ == _GUIDE:
        e_p = p[7]
        u = -d[0] * e_p
        f_box = fe.axlebox_guide_reference(u, -v[0] * e_p, p[6] * max(q, 0.0), p[2], p[3],
                                           p[4], p[5])
        F = [-e_p * f_box, 0.0, 0.0]
        out = u
    elif typ == _SB:
        n_sb = fe.side_bearer_vertical_reference(-d[2], -v[2], p[0], p[1], p[2], p[3], p[4],
                                                 0.0)
        fx, r1, _ = fe.friction_1d_reference(d[0], s1, v[0], max(p[5] * n_sb, 1e-3), p[6],
                                             nexp)
        F = [fx, 0.0, n_sb]
        rates = [r1, 0.0]
        out = d[0]
    elif typ == _BOWL:
        n_cb = max(p[10] - p[0] * d[2], 0.0)
        F = [fe.bump_stop_reference(d[0], v[0], p[3], p[3], p[4], 0.0, 0.0, p[5]),
             -p[1] * d[1] - p[2] * v[1], n_cb - p[2] * v[2]]
        t_lim = max(p[8] * n_cb * (2.0 / 3.0) * p[6], 1e-3)
        mz, r1, _ = fe.friction_1d_reference(a[2], s1, w[2], t_lim, p[9] / (2.0 / 3.0 * p[6]),
                                             nexp)
        M = [fe.centre_bowl_roll_torque_reference(a[0], n_cb, p[6], p[7]), 0.0, mz]
        rates = [r1, 0.0]
        out = a[2]
    return F, M, rates, out
