"""The Sgnss/Y25 vehicle on flexible track: state layout, parameters, compiled equations of motion.

Frame (docs/nomenclature.md): every body is described in the **track-following frame at its own
position along the track**, x forward, y left, z up (normal to the canted track plane), with
small rotations roll phi, pitch theta, yaw psi relative to that frame. The vehicle runs at
constant speed V; the frame of a body at distance s has curvature k(s), cant angle phi_t(s)
(signed track roll, ``railwear.track.layout``).

Degrees of freedom (75, the study has 55):

======================  ==========================  =====
carbody                 y, z, phi, theta, psi           5
bogie frames 0, 1       y, z, phi, theta, psi          10
wheelsets 0..3          y, z, phi, psi, spin omega_p   20  (omega_p: spin rate - V/r0)
axleboxes (8)           pitch about the axle            8
co-moving track (x4)    y_rL, z_rL, y_rR, z_rR,        28  (railwear.track.flexible)
                        y_s, z_s, phi_s
wheelsets 0..3          x (longitudinal)                4
======================  ==========================  =====

plus 22 first-order friction states (sliders of the 8 two-dimensional Lenoir faces (lateral y
and vertical z: the pusher presses along x on the axlebox's vertical wear plate,
vehicle-facts.md §2.2 as corrected 2026-12-14), the 4 side bearers and the 2 centre bowls,
``railwear.vehicle.force_elements``). The axleboxes follow their wheelset in x, y, z, roll and
yaw (their mass and inertia are added to it). Longitudinally each axlebox sits between its
guide face and the Lenoir pusher (``axlebox_guide``: the pusher's preload N = Q_s tan(alpha)
holds the box on its guide; it leaves the guide only under a force above N, by at most the
pusher travel, then bears on steel); the pushers are taken on the bogie-centre side of the
boxes (by symmetry the yaw restraint of a wheelset is the same on either side).

Equations of a body of mass m (track-plane frame, Newton-Euler, small angles):

    m y''   = sum F_y + m (-g sin(phi_t) - V^2 k cos(phi_t))       centripetal and gravity
    m z''   = sum F_z + m (-g cos(phi_t) + V^2 k sin(phi_t))
    I_x phi'' = sum M_x (+ I_wy Omega (psi' + V k) for a wheelset: gyroscopic)
    I_y theta'' = sum M_y
    I_z psi'' = sum M_z - I_z V^2 dk/dx (- I_wy Omega phi' for a wheelset)
    I_wy omega_p' = sum M_y (wheelset spin)

Connection geometry: a body point at longitudinal offset p_x from the body's centre is seen in
the track frame at that point with the lateral offset -k p_x^2 / 2 (the body is straight, the
track curves), the yaw -k p_x and the roll -(phi_t(s + p_x) - phi_t(s)); the moment arms are the
rest positions rotated by the body's small rotations (so that gravity acting on a rolled body
gives its overturning moment).

Wheel-rail contact per wheel: the contact table (``railwear.contact.tables``) gives every
candidate; with the rail displaced by its deflection (track DOFs), the irregularities and the
gauge change of the layout, the normal approach delta_n of each candidate gives its Hertz force
N = K_H delta_n^1.5 plus contact damping c_c (delta_n)', ellipse a, b ~ sqrt(delta_n); the
creepages are the projections of the slip velocity of the wheel material point on the contact
axes (t_x = track x, t_y = n x t_x, n the contact normal), divided by V; the creep forces come
from Polach (fast mode) or FASTSIM (reference mode). The contact force acts on the wheelset at
the contact point and, reversed, on the co-moving rail.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from railwear.contact.fastrip import fastrip_forces
from railwear.contact.fastsim import fastsim_forces
from railwear.contact.geometry import F_ANGLE, F_GAP, F_RADIUS, F_S, F_X
from railwear.contact.kalker import linear_forces
from railwear.contact.polach import polach_forces_kalker
from railwear.contact.tables import (
    T_A1,
    T_B1,
    T_C11,
    T_C22,
    T_C23,
    T_KH,
    T_WEIGHT,
    table_lookup_fields,
    taping_point,
)
from railwear.conventions import G_ACCEL
from railwear.track.flexible import comoving_track_forces
from railwear.track.irregularities import rail_lookup
from railwear.track.layout import track_lookup
from railwear.vehicle.force_elements import (
    axlebox_guide,
    bump_stop,
    centre_bowl_roll_torque,
    friction_1d,
    friction_2d,
    nested_springs,
    side_bearer_vertical,
)

# ---------------------------------------------------------------- state layout
CB = 0  # carbody y, z, phi, theta, psi
FR = 5  # frames: 5 + 5 i
WS = 15  # wheelsets: 15 + 4 w: y, z, phi, psi
AB = 31  # axlebox pitch: 31 + 2 w + side
TR = 39  # track: 39 + 7 w
WSX = 67  # wheelset longitudinal x: 67 + w
NPOS = 71
NVEL = NPOS + 4  # + wheelset spin
SPIN = 2 * NPOS  # index of omega_p of wheelset 0 in the state
FRIC = 2 * NPOS + 4  # friction states
LEN_S = FRIC  # Lenoir: 2 per axlebox (lateral y, vertical z) = 16
SB_S = FRIC + 16  # side bearers: 4
CBW_S = FRIC + 20  # centre bowls: 2
NSTATE = FRIC + 22
NC = 4  # candidates per wheel
#: the contact-table columns the equations of motion use (the lookup interpolates only these)
DYN_FIELDS = np.array([F_GAP, F_S, F_X, F_ANGLE, F_RADIUS, T_KH, T_A1, T_B1, T_C11, T_C22, T_C23],
                      dtype=np.int64)
NWORK = NVEL + 37  # scratch of the right-hand side
NCAND_COLS = T_WEIGHT + 1  # columns of the contact-candidate scratch (fields, then weight)

# ---------------------------------------------------------------- parameter vector P
(P_V, P_MC, P_ICX, P_ICY, P_ICZ, P_HC, P_MB, P_IBX, P_IBY, P_IBZ, P_HB, P_MW, P_IWX, P_IWY,
 P_IWZ, P_R0, P_MA, P_IAY, P_ASTAR, P_APLUS, P_BP, P_OFF, P_HSPR, P_HBOWL, P_BSB,
 P_KO, P_KI, P_CI, P_KOS, P_KIS, P_D0, P_SMOOTH,
 P_LEN_MUTAN, P_LEN_SHARE, P_LEN_E,
 P_STX, P_STY, P_STZ, P_KSTOP,
 P_SB_PRE, P_SB_K, P_SB_MU, P_SB_CLR, P_SB_KSTOP, P_FR_E,
 P_CB_R, P_CB_MU, P_CB_KROLL, P_CB_CLRX, P_CB_KSTOP, P_CB_N0, P_CB_KZ, P_CB_KY, P_CSEC,
 P_MU, P_CC, P_GMOD, P_NU, P_CREEP, P_FNX, P_FNY,
 P_GTAB, P_YTAPE, P_NEXP, P_CB_E,
 P_LEN_TAN, P_GK, P_GC, P_GSM) = range(69)
NPAR = 69

# ---------------------------------------------------------------- recorded outputs
# per wheel (4 wheelsets x 2 sides): Y (lateral force of the rail on the wheel, track y), Q
REC_Y = 0
REC_Q = 8
REC_WS = 16  # wheelset y, psi (angle of attack) x 4 = 8
REC_POWER = 24  # contact power from vectors (all wheels), sum of V T-gamma, sum V Tg+spin
# per wheel (2 w + side): normal-force-weighted creepages xi, eta, spin [-, -, 1/m]
REC_CREEP = 27
# friction sliders: |ds/dt| of the 8 Lenoir faces [m/s], 4 side bearers [m/s], 2 bowls [rad/s]
REC_FRIC = 51
NFRIC = 14
# axlebox guides (2 w + side): displacement u off the guide face toward the pusher [m]
REC_GUIDE = 65
# friction elements' relative displacements u (the sliders' driving coordinates), in state order:
# Lenoir (u_y, u_z) x 8 [m], side bearers u_x x 4 [m], centre bowls psi_rel x 2 [rad]
REC_FU = 73
# per wheel (2 w + side): T-gamma summed over its patches [N]
REC_TGW = 95
NREC_BASE = 103
# per patch of the leading wheelset: 2 sides x NC slots x fields
(PF_N, PF_TG, PF_ANG, PF_S, PF_A, PF_B, PF_XI, PF_ETA, PF_PHI, PF_FX, PF_FY, PF_TGX,
 PF_TGS) = range(13)
NPF = 13
REC_PATCH = NREC_BASE
NREC = NREC_BASE + 2 * NC * NPF


@njit(cache=True)
def _body_point(q, v, i0, xb, hb, px, py, pz, k, has_pitch):
    """Small-angle displacement and velocity (3,) + (3,) of a body point.

    Body DOFs at q[i0:]: y, z, phi, (theta), psi; rest CoG at (xb, 0, hb); point at rest
    (px, py, pz) (vehicle frame). Includes the straight-body-on-curve offset -k dx^2/2.
    Returns (dx, dy, dz, vx, vy, vz, rx, ry, rz): displacement, velocity, moment arm (rotated).
    The displacement is expressed in the track frame at the point: lateral offset -k dx^2/2 of
    the straight body from the curved track, yaw relative to the track tangent there psi - k dx.
    """
    ax = px - xb
    ay = py
    az = pz - hb
    y = q[i0]
    z = q[i0 + 1]
    phi = q[i0 + 2]
    if has_pitch:
        th = q[i0 + 3]
        psi = q[i0 + 4]
        thd = v[i0 + 3]
        psid = v[i0 + 4]
    else:
        th = 0.0
        psi = q[i0 + 3]
        thd = 0.0
        psid = v[i0 + 3]
    yd = v[i0]
    zd = v[i0 + 1]
    phid = v[i0 + 2]
    # in the track frame at the point: the track tangent there is turned by k ax
    dx = th * az - (psi - k * ax) * ay
    dy = y + psi * ax - phi * az - 0.5 * k * ax * ax
    dz = z + phi * ay - th * ax
    vx = thd * az - psid * ay
    vy = yd + psid * ax - phid * az
    vz = zd + phid * ay - thd * ax
    rx = ax + (th * az - psi * ay)
    ry = ay + (psi * ax - phi * az)
    rz = az + (phi * ay - th * ax)
    return dx, dy, dz, vx, vy, vz, rx, ry, rz


@njit(cache=True)
def _apply(f, i0, has_pitch, fx, fy, fz, rx, ry, rz):
    """Add force (fx, fy, fz) at arm (rx, ry, rz) to the generalised forces of a body."""
    f[i0] += fy
    f[i0 + 1] += fz
    f[i0 + 2] += ry * fz - rz * fy
    if has_pitch:
        f[i0 + 3] += rz * fx - rx * fz
        f[i0 + 4] += rx * fy - ry * fx
    else:
        f[i0 + 3] += rx * fy - ry * fx


@njit(cache=True)
def rhs(t, x, dxdt, P, mass, lay_x, lay_k, lay_s, lay_g, cant_sign, irr_x0, irr_dx, irr_tab,
        tabL, cntL, tabR, cntR, tab_geo, trk_par, trk_mass, s_start, rec, record, work, cand):
    """Compiled right-hand side dx/dt of the full model (module docstring).

    ``x`` state (NSTATE,), ``dxdt`` output, ``P`` parameters (NPAR,), ``mass`` (NVEL,)
    generalised masses, layout nodes, irregularity table, contact tables (left, right) with
    ``tab_geo`` = (y0, dy, roll0, droll) of each (2, 4), track parameters/masses, ``s_start``
    the carbody's distance at t = 0; when ``record`` is true the outputs are written to ``rec``.
    ``work`` (NWORK,) and ``cand`` (NC, table fields) are scratch arrays (no allocation here).
    """
    V = P[P_V]
    q = x[:NPOS]
    v = x[NPOS:2 * NPOS]
    f = work[0:NVEL]
    for i in range(NVEL):
        f[i] = 0.0
    kf = work[NVEL:NVEL + 2]
    phif = work[NVEL + 2:NVEL + 4]
    dkf = work[NVEL + 4:NVEL + 6]
    kw = work[NVEL + 6:NVEL + 10]
    phiw = work[NVEL + 10:NVEL + 14]
    dkw = work[NVEL + 14:NVEL + 18]
    gw = work[NVEL + 18:NVEL + 22]
    rv = work[NVEL + 22:NVEL + 26]
    rd = work[NVEL + 26:NVEL + 30]
    trk_f = work[NVEL + 30:NVEL + 37]
    s_c = s_start + V * t
    a_star = P[P_ASTAR]
    a_plus = P[P_APLUS]
    r0 = P[P_R0]
    hc = P[P_HC]
    hb = P[P_HB]
    bogie_x = (a_star, -a_star)
    ws_x = (a_star + a_plus, a_star - a_plus, -a_star + a_plus, -a_star - a_plus)
    # -------- track at the carbody, frames, wheelsets
    kc, dkc, _sc, phic, _dphic, _gc, _dgc = track_lookup(s_c, lay_x, lay_k, lay_s, lay_g,
                                                         cant_sign)
    for i in range(2):
        kk, dk, _s, ph, _dph, _g, _dg = track_lookup(s_c + bogie_x[i], lay_x, lay_k, lay_s,
                                                     lay_g, cant_sign)
        kf[i] = kk
        phif[i] = ph
        dkf[i] = dk
    for w in range(4):
        kk, dk, _s, ph, _dph, gg, _dg = track_lookup(s_c + ws_x[w], lay_x, lay_k, lay_s,
                                                     lay_g, cant_sign)
        kw[w] = kk
        phiw[w] = ph
        dkw[w] = dk
        gw[w] = gg
    # -------- inertial (centripetal + gravity) loads and frame-rotation terms
    mc = P[P_MC]
    f[CB] += mc * (-G_ACCEL * math.sin(phic) - V * V * kc * math.cos(phic))
    f[CB + 1] += mc * (-G_ACCEL * math.cos(phic) + V * V * kc * math.sin(phic))
    f[CB + 4] -= P[P_ICZ] * V * V * dkc
    mb = P[P_MB]
    for i in range(2):
        i0 = FR + 5 * i
        f[i0] += mb * (-G_ACCEL * math.sin(phif[i]) - V * V * kf[i] * math.cos(phif[i]))
        f[i0 + 1] += mb * (-G_ACCEL * math.cos(phif[i]) + V * V * kf[i] * math.sin(phif[i]))
        f[i0 + 4] -= P[P_IBZ] * V * V * dkf[i]
    mwt = P[P_MW] + 2.0 * P[P_MA]
    iwz = P[P_IWZ] + 2.0 * P[P_MA] * P[P_BP] ** 2
    for w in range(4):
        i0 = WS + 4 * w
        f[i0] += mwt * (-G_ACCEL * math.sin(phiw[w]) - V * V * kw[w] * math.cos(phiw[w]))
        f[i0 + 1] += mwt * (-G_ACCEL * math.cos(phiw[w]) + V * V * kw[w] * math.sin(phiw[w]))
        f[i0 + 3] -= iwz * V * V * dkw[w]
        omega = V / r0 + x[SPIN + w]
        f[i0 + 2] += P[P_IWY] * omega * (v[i0 + 3] + V * kw[w])
        f[i0 + 3] -= P[P_IWY] * omega * v[i0 + 2]
    # -------- primary suspension (per axlebox): spring sets, Lenoir, stops
    for w in range(4):
        ib = 0 if w < 2 else 1
        fi0 = FR + 5 * ib
        wi0 = WS + 4 * w
        xw = ws_x[w]
        xf = bogie_x[ib]
        for side in range(2):
            sg = 1.0 if side == 0 else -1.0
            ia = AB + 2 * w + side
            th_a = q[ia]
            thd_a = v[ia]
            fz_box = 0.0
            for j in range(2):
                offx = P[P_OFF] if j == 0 else -P[P_OFF]
                px = xw + offx
                py = sg * P[P_BP]
                pz = P[P_HSPR]
                # frame point
                fdx, fdy, fdz, fvx, fvy, fvz, frx, fry, frz = _body_point(
                    q, v, fi0, xf, hb, px, py, pz, kf[ib], True)
                # axlebox point (wheelset motion + axlebox pitch)
                bdx, bdy, bdz, bvx, bvy, bvz, brx, bry, brz = _body_point(
                    q, v, wi0, xw, r0, px, py, pz, 0.0, False)
                bdx += q[WSX + w]
                bvx += v[WSX + w]
                az = pz - r0
                bdx += th_a * az
                bdz -= th_a * offx
                bvx += thd_a * az
                bvz -= thd_a * offx
                ddx = fdx - bdx
                ddy = fdy - bdy
                ddz = fdz - bdz
                comp = P[P_D0] - ddz
                fz_s, kshear = nested_springs(comp, P[P_KO], P[P_KI], P[P_CI], P[P_SMOOTH],
                                              P[P_KOS], P[P_KIS])
                fx_s = -kshear * ddx
                fy_s = -kshear * ddy
                _apply(f, fi0, True, fx_s, fy_s, fz_s, frx, fry, frz)
                _apply(f, wi0, False, -fx_s, -fy_s, -fz_s, brx, bry, brz)
                f[WSX + w] -= fx_s
                # axlebox pitch moment: arm (offx, az) about the axle
                f[ia] += az * (-fx_s) - offx * (-fz_s)
                fz_box += fz_s
            # Lenoir link: it carries the load Q_s = share x (spring load of the box) and presses
            # the pusher horizontally (along x) on the axlebox's vertical wear plate with
            # N = Q_s tan(alpha); the friction face is normal to x, so the friction mu N is a
            # 2-D Coulomb element in the lateral-vertical (y, z) plane (vehicle-facts.md 2.2,
            # corrected 2026-12-14). Face at the axle height.
            px = xw
            py = sg * P[P_BP]
            pz = r0
            fdx, fdy, fdz, fvx, fvy, fvz, frx, fry, frz = _body_point(
                q, v, fi0, xf, hb, px, py, pz, kf[ib], True)
            bdx, bdy, bdz, bvx, bvy, bvz, brx, bry, brz = _body_point(
                q, v, wi0, xw, r0, px, py, pz, 0.0, False)
            bdx += q[WSX + w]
            bvx += v[WSX + w]
            ddx = fdx - bdx
            ddy = fdy - bdy
            ddz = fdz - bdz
            dvx = fvx - bvx
            dvy = fvy - bvy
            dvz = fvz - bvz
            q_link = P[P_LEN_SHARE] * max(fz_box, 0.0)
            fmax = P[P_LEN_MUTAN] * q_link
            il = LEN_S + 2 * (2 * w + side)
            f1, f2, r1, r2, _pw = friction_2d(ddy, ddz, x[il], x[il + 1], dvy, dvz,
                                              max(fmax, 1e-3), P[P_LEN_E], P[P_NEXP])
            dxdt[il] = r1
            dxdt[il + 1] = r2
            # longitudinal guidance: pusher (preload N) on the bogie-centre side, guide face
            # on the other; e_p points from the guide to the pusher
            e_p = -1.0 if xw > xf else 1.0
            u_g = -ddx * e_p
            f_box = axlebox_guide(u_g, -dvx * e_p, P[P_LEN_TAN] * q_link, P[P_STX], P[P_GK],
                                  P[P_GC], P[P_GSM])
            # lateral and vertical stops
            sy = bump_stop(ddy, dvy, P[P_STY], P[P_STY], P[P_KSTOP], 0.0, 0.0, P[P_SMOOTH])
            sz = bump_stop(ddz, dvz, P[P_STZ], 1.0, P[P_KSTOP], 0.0, 0.0, P[P_SMOOTH])
            fx_t = -e_p * f_box
            fy_t = f1 + sy
            fz_t = f2 + sz
            _apply(f, fi0, True, fx_t, fy_t, fz_t, frx, fry, frz)
            _apply(f, wi0, False, -fx_t, -fy_t, -fz_t, brx, bry, brz)
            f[WSX + w] -= fx_t
            if record:
                rec[REC_FU + il - LEN_S] = ddy
                rec[REC_FU + il - LEN_S + 1] = ddz
                rec[REC_FRIC + 2 * w + side] = math.sqrt(r1 * r1 + r2 * r2)
                rec[REC_GUIDE + 2 * w + side] = u_g
    # -------- secondary: centre bowls, side bearers, dampers
    for i in range(2):
        fi0 = FR + 5 * i
        xf = bogie_x[i]
        # relative roll from the cant difference between carbody centre and bogie
        dphi_t = phif[i] - phic
        px = xf
        pz = P[P_HBOWL]
        cdx, cdy, cdz, cvx, cvy, cvz, crx, cry, crz = _body_point(q, v, CB, 0.0, hc, px, 0.0,
                                                                  pz, kc, True)
        cdy -= -dphi_t * (pz - hc)  # carbody rolled relative to the bogie's track frame
        bdx, bdy, bdz, bvx, bvy, bvz, brx, bry, brz = _body_point(q, v, fi0, xf, hb, px, 0.0,
                                                                  pz, kf[i], True)
        ddx = cdx - bdx
        ddy = cdy - bdy
        ddz = cdz - bdz
        dvx = cvx - bvx
        dvy = cvy - bvy
        dvz = cvz - bvz
        n_cb = P[P_CB_N0] - P[P_CB_KZ] * ddz
        if n_cb < 0.0:
            n_cb = 0.0
        fy_c = -P[P_CB_KY] * ddy - P[P_CSEC] * dvy
        fz_c = n_cb - P[P_CSEC] * dvz
        fx_c = bump_stop(ddx, dvx, P[P_CB_CLRX], P[P_CB_CLRX], P[P_CB_KSTOP], 0.0, 0.0,
                         P[P_SMOOTH])
        _apply(f, CB, True, fx_c, fy_c, fz_c, crx, cry, crz)
        _apply(f, fi0, True, -fx_c, -fy_c, -fz_c, brx, bry, brz)
        # roll restraint and yaw friction of the bowl
        phi_rel = (q[CB + 2] - dphi_t) - q[fi0 + 2]
        t_roll = centre_bowl_roll_torque(phi_rel, n_cb, P[P_CB_R], P[P_CB_KROLL])
        psi_rel = (q[CB + 4] - kc * xf) - q[fi0 + 4]
        psid_rel = v[CB + 4] - v[fi0 + 4]
        t_lim = P[P_CB_MU] * n_cb * (2.0 / 3.0) * P[P_CB_R]
        icb = CBW_S + i
        t_yaw, rate, _pw = friction_1d(psi_rel, x[icb], psid_rel, max(t_lim, 1e-3),
                                       P[P_CB_E], P[P_NEXP])
        dxdt[icb] = rate
        if record:
            rec[REC_FRIC + 12 + i] = abs(rate)
            rec[REC_FU + 20 + i] = psi_rel
        f[CB + 2] += t_roll
        f[fi0 + 2] -= t_roll
        f[CB + 4] += t_yaw
        f[fi0 + 4] -= t_yaw
        # side bearers
        for j in range(2):
            sg = 1.0 if j == 0 else -1.0
            py = sg * P[P_BSB]
            cdx, cdy, cdz, cvx, cvy, cvz, crx, cry, crz = _body_point(q, v, CB, 0.0, hc, px,
                                                                      py, pz, kc, True)
            cdz += -dphi_t * py
            cdy -= -dphi_t * (pz - hc)
            bdx, bdy, bdz, bvx, bvy, bvz, brx, bry, brz = _body_point(q, v, fi0, xf, hb, px,
                                                                      py, pz, kf[i], True)
            ddx = cdx - bdx
            ddz = cdz - bdz
            dvx = cvx - bvx
            dvz = cvz - bvz
            n_sb = side_bearer_vertical(-ddz, -dvz, P[P_SB_PRE], P[P_SB_K], P[P_SB_CLR],
                                        P[P_SB_KSTOP], P[P_SMOOTH], 0.0)
            isb = SB_S + 2 * i + j
            # longitudinal sliding from the relative yaw: u = d_x at the bearer
            fxs, rate, _pw = friction_1d(ddx, x[isb], dvx,
                                         max(P[P_SB_MU] * n_sb, 1e-3), P[P_FR_E], P[P_NEXP])
            dxdt[isb] = rate
            if record:
                rec[REC_FRIC + 8 + 2 * i + j] = abs(rate)
                rec[REC_FU + 16 + 2 * i + j] = ddx
            _apply(f, CB, True, fxs, 0.0, n_sb, crx, cry, crz)
            _apply(f, fi0, True, -fxs, 0.0, -n_sb, brx, bry, brz)
    # -------- wheel-rail contact and track
    p_vec = 0.0
    p_tg = 0.0
    p_tgs = 0.0
    for w in range(4):
        wi0 = WS + 4 * w
        ti0 = TR + 7 * w
        s_w = s_c + ws_x[w]
        rail_lookup(s_w, irr_x0, irr_dx, irr_tab, rv, rd)
        y_w = q[wi0]
        z_w = q[wi0 + 1]
        phi_w = q[wi0 + 2]
        psi_w = q[wi0 + 3]
        yd_w = v[wi0]
        zd_w = v[wi0 + 1]
        phid_w = v[wi0 + 2]
        psid_w = v[wi0 + 3]
        omega = V / r0 + x[SPIN + w]
        dg_half = 0.5 * (gw[w] - P[P_GTAB])
        fwy = 0.0
        fwz = 0.0
        for side in range(2):
            sg = 1.0 if side == 0 else -1.0
            # rail position: irregularity + deflection + gauge change (outward)
            y_rail = rv[side] + q[ti0 + 2 * side] + sg * dg_half
            z_rail = rv[2 + side] + q[ti0 + 2 * side + 1]
            # rail surface velocity seen by the contact: deflection rate plus the geometric
            # rate V d(irregularity)/dx (the contact runs along the irregular rail, so the
            # slip is measured relative to the rail surface, not to a straight rail)
            yd_rail = v[ti0 + 2 * side] + V * rd[side]
            zd_rail = v[ti0 + 2 * side + 1] + V * rd[2 + side]
            y_loc = sg * (y_w - y_rail)
            phi_loc = sg * phi_w
            cph = math.cos(phi_w)
            sph = math.sin(phi_w)
            y_rel, z_rel = taping_point(y_loc, r0 + z_w - z_rail, phi_loc, P[P_YTAPE], r0)
            if side == 0:
                n = table_lookup_fields(tabL, cntL, tab_geo[0, 0], tab_geo[0, 1],
                                        tab_geo[0, 2], tab_geo[0, 3], y_rel, phi_loc, cand,
                                        DYN_FIELDS)
            else:
                n = table_lookup_fields(tabR, cntR, tab_geo[1, 0], tab_geo[1, 1],
                                        tab_geo[1, 2], tab_geo[1, 3], y_rel, phi_loc, cand,
                                        DYN_FIELDS)
            if n < 0:
                # outside the table: derailment-like state; stop the contact (flagged)
                if record:
                    rec[REC_POWER] = math.nan
                n = 0
            fqy = 0.0
            fqz = 0.0
            wn = 0.0
            wxi = 0.0
            weta = 0.0
            wphi = 0.0
            wtg = 0.0
            for k in range(n):
                dv_ = -(cand[k, F_GAP] + z_rel)
                gam = cand[k, F_ANGLE]
                cg = math.cos(gam)
                sgm = math.sin(gam)
                dn = dv_ * cg
                slot = REC_PATCH + (side * NC + k) * NPF
                if dn <= 0.0:
                    if record and w == 0:
                        for qq in range(NPF):
                            rec[slot + qq] = 0.0
                        rec[slot + PF_ANG] = gam
                        rec[slot + PF_S] = cand[k, F_S]
                    continue
                nx_ = 0.0
                ny_ = -sg * sgm
                nz_ = cg
                # contact point arm from the wheelset centre (track frame)
                yw_ = sg * (P[P_YTAPE] + cand[k, F_S])
                rc = cand[k, F_RADIUS]
                d_x = cand[k, F_X]
                d_y = yw_ * cph + rc * sph
                d_z = yw_ * sph - rc * cph
                # angular velocity of the wheelset: spin Omega about the axle, which is yawed
                # by psi and rolled by phi: e_axle = (-sin psi cos phi, cos psi cos phi,
                # sin phi); plus the roll rate and the yaw rate of wheelset and frame
                wx = phid_w - omega * math.sin(psi_w) * cph
                wy = omega * math.cos(psi_w) * cph
                wz = psid_w + V * kw[w] + omega * sph
                vx = V * (1.0 - kw[w] * y_w) + (wy * d_z - wz * d_y) + v[WSX + w]
                vy = yd_w + (wz * d_x - wx * d_z)
                vz = zd_w + (wx * d_y - wy * d_x)
                # relative to the rail material point
                rvx = vx
                rvy = vy - yd_rail
                rvz = vz - zd_rail
                vn = rvx * nx_ + rvy * ny_ + rvz * nz_
                fn = cand[k, T_KH] * dn ** 1.5 - P[P_CC] * vn
                if fn < 0.0:
                    fn = 0.0
                a_ = cand[k, T_A1] * math.sqrt(dn)
                b_ = cand[k, T_B1] * math.sqrt(dn)
                # contact axes: t_x = e_x, t_y = n x e_x = (0, n_z, -n_y)
                tyy = nz_
                tyz = -ny_
                xi = rvx / V
                eta = (rvy * tyy + rvz * tyz) / V
                spin = (wx * nx_ + wy * ny_ + wz * nz_) / V
                if fn > 0.0:
                    # creep model (P_CREEP): 0 Polach, 1 FASTSIM, 2 FaStrip, 3 Kalker linear
                    if P[P_CREEP] < 0.5:
                        fx, fy, mz = polach_forces_kalker(
                            a_, b_, fn, P[P_GMOD], P[P_MU], xi, eta, spin, 1.0, 1.0,
                            cand[k, T_C11], cand[k, T_C22], cand[k, T_C23])
                    elif P[P_CREEP] < 1.5:
                        fx, fy, mz = fastsim_forces(a_, b_, fn, P[P_GMOD], P[P_NU], P[P_MU],
                                                    xi, eta, spin, int(P[P_FNX]),
                                                    int(P[P_FNY]), False)
                    elif P[P_CREEP] < 2.5:
                        fx, fy, mz = fastrip_forces(a_, b_, fn, P[P_GMOD], P[P_NU], P[P_MU],
                                                    xi, eta, spin, int(P[P_FNX]),
                                                    int(P[P_FNY]))
                    else:
                        fx, fy, mz = linear_forces(a_, b_, P[P_GMOD], P[P_NU], xi, eta, spin)
                else:
                    fx = 0.0
                    fy = 0.0
                    mz = 0.0
                # a contact fading in or out across a contact-jump cell of the table carries
                # its weight of the forces (railwear.contact.tables.table_lookup_fields)
                wk = cand[k, T_WEIGHT]
                if wk != 1.0:
                    fn *= wk
                    fx *= wk
                    fy *= wk
                    mz *= wk
                # force on the wheel (track frame)
                Fx = fn * nx_ + fx
                Fy = fn * ny_ + fy * tyy
                Fz = fn * nz_ + fy * tyz
                Mx = d_y * Fz - d_z * Fy + mz * nx_
                My = d_z * Fx - d_x * Fz + mz * ny_
                Mz = d_x * Fy - d_y * Fx + mz * nz_
                f[wi0] += Fy
                f[wi0 + 1] += Fz
                f[wi0 + 2] += Mx
                f[wi0 + 3] += Mz
                f[NPOS + w] += My
                f[WSX + w] += Fx
                f[ti0 + 2 * side] -= Fy
                f[ti0 + 2 * side + 1] -= Fz
                fqy += Fy
                fqz += Fz
                tg = abs(fx * xi) + abs(fy * eta)
                if record:
                    wn += fn
                    wxi += fn * xi
                    weta += fn * eta
                    wphi += fn * spin
                    wtg += tg
                    # dissipated power from the vectors: -(F . v_rel + M . w_rel)
                    p_vec += -(fx * rvx + fy * (rvy * tyy + rvz * tyz) + mz * spin * V)
                    p_tg += V * tg
                    p_tgs += V * (tg + abs(mz * spin))
                    if w == 0:
                        rec[slot + PF_N] = fn
                        rec[slot + PF_TG] = tg
                        rec[slot + PF_ANG] = gam
                        rec[slot + PF_S] = cand[k, F_S]
                        rec[slot + PF_A] = a_
                        rec[slot + PF_B] = b_
                        rec[slot + PF_XI] = xi
                        rec[slot + PF_ETA] = eta
                        rec[slot + PF_PHI] = spin
                        rec[slot + PF_FX] = fx
                        rec[slot + PF_FY] = fy
                        rec[slot + PF_TGX] = abs(fx * xi)
                        rec[slot + PF_TGS] = abs(mz * spin)
            if record:
                rec[REC_Y + 2 * w + side] = fqy
                rec[REC_Q + 2 * w + side] = fqz
                rec[REC_TGW + 2 * w + side] = wtg
                ic = REC_CREEP + 3 * (2 * w + side)
                if wn > 0.0:
                    rec[ic] = wxi / wn
                    rec[ic + 1] = weta / wn
                    rec[ic + 2] = wphi / wn
                else:
                    rec[ic] = 0.0
                    rec[ic + 1] = 0.0
                    rec[ic + 2] = 0.0
                if w == 0:
                    for k in range(n, NC):
                        slot = REC_PATCH + (side * NC + k) * NPF
                        for qq in range(NPF):
                            rec[slot + qq] = 0.0
            fwy += fqy
            fwz += fqz
        # track internal forces
        comoving_track_forces(q[ti0:ti0 + 7], v[ti0:ti0 + 7], trk_par, trk_f)
        for r in range(7):
            f[ti0 + r] += trk_f[r]
        if record:
            rec[REC_WS + 2 * w] = y_w
            rec[REC_WS + 2 * w + 1] = psi_w
    if record:
        rec[REC_POWER] = p_vec if not math.isnan(rec[REC_POWER]) else math.nan
        rec[REC_POWER + 1] = p_tg
        rec[REC_POWER + 2] = p_tgs
    # -------- assemble
    for i in range(NPOS):
        dxdt[i] = v[i]
    for i in range(NVEL):
        dxdt[NPOS + i] = f[i] / mass[i]


@njit(cache=True)
def integrate_rk4(x0, dt, n_steps, rec_every, P, mass, lay_x, lay_k, lay_s, lay_g, cant_sign,
                  irr_x0, irr_dx, irr_tab, tabL, cntL, tabR, cntR, tab_geo, trk_par,
                  trk_mass, s_start):
    """Classical fixed-step Runge-Kutta 4; returns (times, records, final state).

    Outputs are recorded every ``rec_every`` steps by an extra evaluation of the right-hand
    side at the recorded state (it does not influence the solution).
    """
    n = x0.size
    x = x0.copy()
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    xt = np.empty(n)
    n_rec = n_steps // rec_every + 1
    recs = np.zeros((n_rec, NREC))
    times = np.zeros(n_rec)
    scratch = np.zeros(NREC)
    dummy = np.empty(n)
    work = np.empty(NWORK)
    cand = np.empty((NC, NCAND_COLS))
    irec = 0
    for step in range(n_steps + 1):
        t = step * dt
        if step % rec_every == 0 and irec < n_rec:
            for i in range(NREC):
                scratch[i] = 0.0
            rhs(t, x, dummy, P, mass, lay_x, lay_k, lay_s, lay_g, cant_sign, irr_x0, irr_dx,
                irr_tab, tabL, cntL, tabR, cntR, tab_geo, trk_par, trk_mass, s_start,
                scratch, True, work, cand)
            for i in range(NREC):
                recs[irec, i] = scratch[i]
            times[irec] = t
            irec += 1
            if math.isnan(scratch[REC_POWER]):
                return times[:irec], recs[:irec], x
        if step == n_steps:
            break
        rhs(t, x, k1, P, mass, lay_x, lay_k, lay_s, lay_g, cant_sign, irr_x0, irr_dx, irr_tab,
            tabL, cntL, tabR, cntR, tab_geo, trk_par, trk_mass, s_start, scratch, False, work,
            cand)
        for i in range(n):
            xt[i] = x[i] + 0.5 * dt * k1[i]
        rhs(t + 0.5 * dt, xt, k2, P, mass, lay_x, lay_k, lay_s, lay_g, cant_sign, irr_x0,
            irr_dx, irr_tab, tabL, cntL, tabR, cntR, tab_geo, trk_par, trk_mass, s_start,
            scratch, False, work, cand)
        for i in range(n):
            xt[i] = x[i] + 0.5 * dt * k2[i]
        rhs(t + 0.5 * dt, xt, k3, P, mass, lay_x, lay_k, lay_s, lay_g, cant_sign, irr_x0,
            irr_dx, irr_tab, tabL, cntL, tabR, cntR, tab_geo, trk_par, trk_mass, s_start,
            scratch, False, work, cand)
        for i in range(n):
            xt[i] = x[i] + dt * k3[i]
        rhs(t + dt, xt, k4, P, mass, lay_x, lay_k, lay_s, lay_g, cant_sign, irr_x0, irr_dx,
            irr_tab, tabL, cntL, tabR, cntR, tab_geo, trk_par, trk_mass, s_start, scratch,
            False, work, cand)
        for i in range(n):
            x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    return times[:irec], recs[:irec], x
