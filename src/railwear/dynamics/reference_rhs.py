"""Readable NumPy right-hand side of the whole vehicle-track model: the oracle of the compiled one.

:func:`reference_rhs` computes dx/dt of the state of :func:`railwear.dynamics.model.rhs` (the
same model: the record ``build(scenario).model`` of :mod:`railwear.dynamics.simulate`) and the
recorded outputs, written apart from the kernel (issue 10 item 3): organised by physical concept,
with 3-vectors, cross products and rotation matrices, and calling only the lower-level physics
functions that have their own tests, in their readable versions where they exist: the element
laws :func:`railwear.vehicle.elements.element_forces_reference` (over the ``*_reference`` laws
of :mod:`railwear.vehicle.force_elements`), the layout
:func:`railwear.track.layout.track_lookup_reference`, the irregularities
:func:`railwear.track.irregularities.rail_lookup_reference`, the co-moving track
:func:`railwear.track.flexible.comoving_track_forces_reference`, the contact table's
:meth:`railwear.contact.tables.ContactTable.lookup` and the creep laws
:func:`railwear.contact.fastsim.fastsim_reference`,
:func:`railwear.contact.fastrip.fastrip_reference`,
:func:`railwear.contact.kalker.linear_forces_reference` and Polach's method written out here
(:func:`polach_with_coefficients`; it takes the patch's tabulated Kalker coefficients, which
:func:`railwear.contact.polach.polach_reference` cannot). It is slow (5-25 ms per call with
Polach, FASTSIM or the linear theory, 0.1-0.15 s with FaStrip's quadrature, against about 10 us
for the kernel) and meant for tests. It does not call the kernel or its ``py_func``.

Frames and signs: docs/nomenclature.md (track-following frame, x forward, y left, z up; roll
phi positive lifting +y, yaw psi positive turning the front end left; curvature k > 0 for a
left curve; signed cant angle phi_t of ``railwear.track.layout``). SI units throughout: m, s,
rad, kg, N, N m. Sources as the kernel's docstring cites them: the model of
docs/vehicle-track.md sections 10 and 12, the assembly of ``railwear.vehicle.assembly``, the
contact tables of ``railwear.contact.tables``, the creep laws' own modules (Kalker 1982 FASTSIM,
Sichani et al. 2016 FaStrip, Polach 2005, Kalker 1990 linear theory).

Equations
---------
**0. State** (``railwear.vehicle.assembly.StateLayout``): positions q (bodies, axlebox
pitches, the co-moving track, the wheelsets' x), their velocities v = dq/dt, the wheelset spin
perturbations omega_p (spin Omega = V/r0 + omega_p) and the friction sliders s.

**1. The track at each body.** The carbody reference runs at s_c(t) = s_start + V t [m]; body b
(reference at x_b along the vehicle) sits at s_b = s_c + x_b, where the layout gives k_b
[1/m], dk_b/ds [1/m^2], phi_t,b [rad], dphi_t,b/ds [rad/m], G_b [m], dG_b/ds [-]. Every body's
DOFs are relative to the track frame at s_b.

**2. A body point in the frame of an element's home.** A force element between body A (upper)
and B (lower) is evaluated in the track frame at B (its "home" h). For a body with translation
r = (x, y, z) (x = 0 without that DOF) and small rotation vector theta = (phi, theta, psi), a
point at rest position p (vehicle frame) has the arm a = p - (x_b, 0, z_b) and, seen from the
home frame,

    theta_h = theta - (phi_t,h - phi_t,b) e_x                     (cant difference of the frames)
    u       = r + theta_h x a + (k_b a_x a_y, -k_b a_x^2 / 2, 0)   displacement [m]
    du/dt   = dr/dt + dtheta/dt x a                                velocity [m/s]
    arm     = a + theta_h x a                                      moment arm [m]
    theta_p = theta_h - k_b a_x e_z                                rotation w.r.t. the tangent at p

The last term of u is the straight body over the curved track: the track at a_x ahead of the
body's reference has moved sideways by k a_x^2 / 2 and turned by k a_x, so the body's point sits
-k a_x^2/2 off it and, on an arm a_y, k a_x a_y ahead of the local normal (to first order in the
small quantities, with the curvature of the body's own station). The element's relative
motion is d = u_A - u_B, its rate, the relative rotation theta_p,A - theta_p,B and its rate.

**3. Force elements.** The law of the element's type (docs/vehicle-track.md 12.1) gives the force
F and moment M on A (in the home frame), its slider rates and a recorded quantity; a friction
face or guide takes as its normal-force basis the summed vertical force F_z of the load group it
names (``load_from``, per instance). A receives (F, arm_A x F + M), B the reaction
(-F, -arm_B x F - M), both by their home-frame components. A moment goes to the roll and yaw
DOFs by its x and z components and to the pitch DOF by its y component; the pitch of an
axlebox (hosted on its wheelset's roll phi_w and yaw psi_w) is about the rolled and yawed axle
e_axle ~ (-psi_w, 1, phi_w), so it takes e_axle . M (docs/vehicle-track.md 12.2).

**4. Inertial loads of the moving frame** (d'Alembert, per body station, m and I_z being the
generalised masses of the body's DOFs, i.e. including the axleboxes hosted by a wheelset)::

    F_y   += m (-g sin(phi_t) - V^2 k cos(phi_t))     gravity and centripetal, track-plane y
    F_z   += m (-g cos(phi_t) + V^2 k sin(phi_t))
    M_psi += -I_z V^2 dk/ds                            the frame's yaw acceleration

and for a wheelset, whose spin angular momentum H = I_wy Omega e_axle turns with the rates
(phi', 0, psi' + V k): dH/dt = I_wy Omega (-(psi' + V k), 0, phi'), so the gyroscopic loads
M_phi += I_wy Omega (psi' + V k) and M_psi += -I_wy Omega phi' (g = 9.80665 m/s^2,
``railwear.conventions``).

**5. Wheel-rail contact**, per wheel (side sigma = +1 left, -1 right):

- rail: lateral y_r = y_irr + y_defl + sigma (G - G_table)/2 (gauge change outward), vertical
  z_r = z_irr + z_defl; the rail material's velocity is the deflection rate plus the geometric
  rate V d(irregularity)/ds (the contact axes follow the irregular rail);
- the wheel in the side-local frame of its table: y_loc = sigma (y_w - y_r), z_loc = r0 + z_w -
  z_r, roll sigma phi_w; its taping point (y_tape, -r0) rotated by that roll gives the table
  coordinates (y_rel, z_rel);
- each candidate (gap, wheel position S, lead x_c, contact angle gamma, rolling radius r, K_H,
  a_1, b_1, C11, C22, C23, weight w) has the vertical penetration delta_v = -(gap + z_rel) and
  the normal approach delta_n = delta_v cos(gamma); in contact if delta_n > 0;
- axes: n = (0, -sigma sin gamma, cos gamma) (rail into wheel), t_x = e_x, t_y = n x t_x;
- contact point arm from the wheelset centre d = R_x(phi_w) (x_c, sigma (y_tape + S), -r);
- wheelset angular velocity omega = Omega R_z(psi_w) R_x(phi_w) e_y + (phi_w', 0, psi_w' + V k),
  centre velocity v_c = (V (1 - k y_w) + x_w', y_w', z_w'); slip velocity of the wheel material
  point relative to the rail v_rel = v_c + omega x d - (0, y_r', z_r') [m/s];
- Hertz with contact damping: N = max(0, K_H delta_n^1.5 - c_c v_rel . n) [N]; semi-axes
  a = a_1 sqrt(delta_n), b = b_1 sqrt(delta_n) [m];
- creepages xi = v_rel . t_x / V, eta = v_rel . t_y / V [-], spin phi = omega . n / V [1/m];
- creep forces (Fx, Fy, Mz) on the wheel in (t_x, t_y, n) from the scenario's model: Polach
  (with the tabulated C11, C22, C23), FASTSIM 10 x 10 with the parabolic bound, FaStrip or
  Kalker's linear theory; N, Fx, Fy, Mz are multiplied by the candidate's weight w (a contact
  fading in or out over one cell of the table);
- on the wheelset F = N n + Fx t_x + Fy t_y at d, moment d x F + Mz n: its x, y, z, roll, yaw and
  (by the y component) spin; on the co-moving rail -F_y, -F_z.

**6. Track**: the co-moving track's internal forces -K q_t - C q_t' (7 per wheelset).

**7. Assembly**: dq/dt = v, dv/dt = F / m (generalised forces over generalised masses),
d omega_p/dt = M_y / I_wy, ds/dt from the friction laws.

Recorded outputs (the kernel's ``rec``): per wheel Y = sum F_y and Q = sum F_z of its contacts
[N], the normal-force weighted creepages, T-gamma = sum |Fx xi| + |Fy eta| [N]; per wheelset y
and psi; the contact power -(F_t . v_rel + Mz omega . n) [W], V sum T-gamma and V sum (T-gamma +
|Mz phi|); the sliders' speeds |ds/dt| and relative displacements, the guides' displacement off
their faces; the leading wheelset's patches (2 sides x 4 slots x 14 fields, ``model.PF_*``).

Three terms the kernel's first formulation left out, found by this reference and added to the
kernel since (options, on by default; off, they measure each term's size, and
tests/dynamics/test_reference_rhs.py checks that each matters at its test state):

- ``layout_rates``: the element displacement u depends on time through the layout at the
  bodies' stations (k_b in the chord term, the cant difference phi_t,h - phi_t,b, k_b a_x in
  theta_p). With the option its rate is the full d/dt along the motion: du/dt gains
  V dk_b/ds (a_x a_y, -a_x^2/2, 0) - V (dphi_t,h/ds - dphi_t,b/ds) e_x x a and the rotation
  rate -V (dphi_t,h/ds - dphi_t,b/ds) e_x - V dk_b/ds a_x e_z. Without it a damper or a
  friction slider sees a velocity that is not the rate of the displacement it sees (on a
  transition: up to 16-41 mm/s and 12.6 mrad/s at the secondary suspension).
- ``gauge_rate``: the gauge change moves the rail sideways along the track as an irregularity
  does; with the option its geometric rate sigma V (dG/ds)/2 is added to the rail's lateral
  velocity (the irregularity's own rate is always there).
- ``frame_rotation``: the frames of A and of the home differ by the cant difference
  dphi = phi_t,h - phi_t,A, a roll about the track centre line at rail level. With the option
  A's reference point (z_b above the running table of its own frame) is turned by -dphi into
  the home frame, u_A += (R_x(-dphi) - 1)(r_A + z_b e_z), i.e. mainly dphi z_b sideways (and
  its rates), and the loads on A are turned into A's own frame, (F, M) -> R_x(dphi) (F, M),
  so that action and reaction are opposite in space: a support load F_z then has the lateral
  component -dphi F_z in A's frame. Without it (the kernel) the cant difference only rolls A
  about its own reference and A takes the home-frame components.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from railwear.contact.fastrip import fastrip_forces, fastrip_reference
from railwear.contact.fastsim import fastsim_forces, fastsim_reference
from railwear.contact.geometry import F_ANGLE, F_GAP, F_RADIUS, F_S, F_X, F_Y, F_Z
from railwear.contact.kalker import linear_forces_reference
from railwear.contact.tables import (
    T_A1,
    T_B1,
    T_C11,
    T_C22,
    T_C23,
    T_KH,
    T_WEIGHT,
    ContactTable,
    yaw_axle_shift,
    yaw_envelope_lowering,
)
from railwear.conventions import G_ACCEL, CreepModel
from railwear.dynamics.model import Model
from railwear.track.flexible import (
    K_PHI,
    N_TRACK_DOF,
    ROLL_CENTRE,
    ComovingTrack,
    comoving_track_forces_reference,
)
from railwear.track.irregularities import rail_lookup_reference
from railwear.track.layout import track_lookup_reference
from railwear.vehicle.assembly import (
    B_HOSTED,
    B_PHI,
    B_PSI,
    B_SLOT,
    B_THETA,
    B_X,
    B_Y,
    B_Z,
    E_A,
    E_B,
    E_DIR,
    E_FRIC_REC,
    E_GUIDE_REC,
    E_REG_IN,
    E_REG_OUT,
    E_STATE,
    E_TYPE,
    NC,
    NPF,
    StateLayout,
)
from railwear.vehicle.element_types import BY_CODE
from railwear.vehicle.elements import element_forces_reference

__all__ = ["reference_rhs", "pack_record", "element_motion", "polach_with_coefficients",
           "PATCH_FIELDS"]

#: the recorded fields of a patch of the leading wheelset, in the kernel's order (model.PF_*)
PATCH_FIELDS = ("normal_N", "tgamma_N", "angle_rad", "wheel_s_m", "a_m", "b_m", "xi", "eta",
                "phi_per_m", "fx_N", "fy_N", "tgamma_x_N", "spin_work_N", "contact_y_m")
assert len(PATCH_FIELDS) == NPF


# global parameter vector (railwear.dynamics.model.P_*: the argument layout, not the kernel)
(_P_V, _P_R0, _P_MU, _P_CC, _P_GMOD, _P_NU, _P_CREEP, _P_FNX, _P_FNY, _P_GTAB, _P_YTAPE,
 _P_NEXP, _P_GCANG) = range(13)
_P_YAWGEO = 15

E_X = np.array([1.0, 0.0, 0.0])
E_Y = np.array([0.0, 1.0, 0.0])
E_Z = np.array([0.0, 0.0, 1.0])


def _rot_x(a: float) -> np.ndarray:
    """Rotation about x by a (positive lifts +y to +z)."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _rot_z(a: float) -> np.ndarray:
    """Rotation about z by a (positive turns +x to +y)."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _cross_bound(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Componentwise bound of |a x b| by the magnitudes of its two products (round-off scale)."""
    aa, bb = np.abs(a), np.abs(b)
    return np.array([aa[1] * bb[2] + aa[2] * bb[1], aa[2] * bb[0] + aa[0] * bb[2],
                     aa[0] * bb[1] + aa[1] * bb[0]])


# ------------------------------------------------------------------------------ model data
@dataclass(frozen=True)
class _Body:
    """One body: DOF index per axis (x, y, z, phi, theta, psi; -1 none), station (slot),
    reference (x_b, z_b) at rest, and whether it shares its host's DOFs (an axlebox)."""

    dofs: tuple[int, int, int, int, int, int]
    slot: int
    x_ref: float
    z_ref: float
    hosted: bool


@dataclass(frozen=True)
class _Element:
    type: int
    body_a: int
    body_b: int
    point: np.ndarray
    params: np.ndarray
    direction: int
    state: int
    reg_out: int
    reg_in: int
    fric_rec: int
    guide_rec: int
    row: int = -1  # its row of the element tables


@dataclass(frozen=True)
class _Wheelset:
    iy: int
    iz: int
    iphi: int
    ipsi: int
    ix: int
    track0: int
    slot: int
    x_ref: float


@dataclass(frozen=True)
class _Model:
    """The argument tuple of the kernel, unpacked into named, readable pieces."""

    speed: float
    r0: float
    mu: float
    contact_damping: float
    shear_modulus: float
    poisson: float
    creep: str
    grid: tuple[int, int]
    gauge_table: float
    y_tape: float
    friction_exponent: float
    gauge_corner_angle: float
    layout: StateLayout
    mass: np.ndarray
    bodies: tuple[_Body, ...]
    elements: tuple[_Element, ...]
    wheelsets: tuple[_Wheelset, ...]
    slot_x: np.ndarray
    nodes: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, float]
    irregularity: tuple[float, float, np.ndarray]
    tables: tuple[ContactTable, ContactTable]
    track: ComovingTrack
    s_start: float
    #: the yawed wheel's second-order envelope terms (``Scenario.contact_yaw == "envelope"``)
    yaw_envelope: bool = False
    #: the creep forces from the compiled kernels (``fastsim_forces``, ``fastrip_forces``,
    #: held to the readable references by tests/contact) instead of the references: for
    #: diagnostics that evaluate the twin many times (the yaw balance)
    compiled_creep: bool = False
    #: whether the rails roll (their pad's roll stiffness > 0) and their feet's centres
    #: (side-local (y, z) [m] per side)
    rail_roll: bool = False
    roll_centres: tuple = (np.zeros(2), np.zeros(2))


def _model(compiled: Model) -> _Model:
    """The readable view of the compiled model's record (its arrays decoded by name)."""
    c = compiled
    P, L_arr, mass, body_i, body_f, ws_i = c.params, c.layout, c.mass, c.body_i, c.body_f, c.ws_i
    elem_i, elem_f, tab_geo, s_start = c.elem_i, c.elem_f, c.table_geometry, c.s_start_m
    lay = StateLayout(*(int(v) for v in L_arr))
    bodies = tuple(
        _Body(tuple(int(body_i[b, j]) for j in (B_X, B_Y, B_Z, B_PHI, B_THETA, B_PSI)),
              int(body_i[b, B_SLOT]), float(body_f[b, 0]), float(body_f[b, 1]),
              bool(body_i[b, B_HOSTED]))
        for b in range(body_i.shape[0]))
    # a station's position along the vehicle: that of the body that owns it (not hosted)
    slot_x = np.zeros(lay.nslot)
    for b in bodies:
        if not b.hosted:
            slot_x[b.slot] = b.x_ref
    elements = tuple(
        _Element(int(elem_i[e, E_TYPE]), int(elem_i[e, E_A]), int(elem_i[e, E_B]),
                 np.array(elem_f[e, :3], dtype=float), np.array(elem_f[e, 3:], dtype=float),
                 int(elem_i[e, E_DIR]), int(elem_i[e, E_STATE]), int(elem_i[e, E_REG_OUT]),
                 int(elem_i[e, E_REG_IN]), int(elem_i[e, E_FRIC_REC]),
                 int(elem_i[e, E_GUIDE_REC]), e)
        for e in range(elem_i.shape[0]))
    wheelsets = []
    for w in range(lay.nw):
        iy, iz, iphi, ipsi, ix, t0 = (int(v) for v in ws_i[w])
        owner = next(b for b in bodies if not b.hosted and b.dofs[1] == iy)
        wheelsets.append(_Wheelset(iy, iz, iphi, ipsi, ix, t0, owner.slot, owner.x_ref))

    def table(data, count, geo, side):
        return ContactTable(float(geo[0]), float(geo[1]), float(geo[2]), float(geo[3]), data,
                            count, side, float(P[_P_R0]), float(P[_P_GTAB]), math.nan)

    track_mass = np.asarray(mass[lay.tr:lay.tr + N_TRACK_DOF], dtype=float)
    return _Model(
        speed=float(P[_P_V]), r0=float(P[_P_R0]), mu=float(P[_P_MU]),
        contact_damping=float(P[_P_CC]), shear_modulus=float(P[_P_GMOD]),
        poisson=float(P[_P_NU]), creep=CreepModel(int(round(P[_P_CREEP]))).label,
        grid=(int(P[_P_FNX]), int(P[_P_FNY])), gauge_table=float(P[_P_GTAB]),
        y_tape=float(P[_P_YTAPE]), friction_exponent=float(P[_P_NEXP]),
        gauge_corner_angle=float(P[_P_GCANG]), layout=lay,
        mass=np.asarray(mass, dtype=float), bodies=bodies, elements=elements,
        wheelsets=tuple(wheelsets), slot_x=slot_x,
        nodes=(c.nodes_x_m, c.nodes_curvature_1pm, c.nodes_superelevation_m, c.nodes_gauge_m,
               float(c.cant_sign)),
        irregularity=(float(c.irr_x0_m), float(c.irr_dx_m), c.irr_table),
        tables=(table(c.table_left, c.count_left, tab_geo[0], 0),
                table(c.table_right, c.count_right, tab_geo[1], 1)),
        track=ComovingTrack(track_mass, np.asarray(c.track_params, dtype=float), "model"),
        s_start=float(s_start), yaw_envelope=bool(P[_P_YAWGEO] > 0.5),
        rail_roll=bool(c.track_params[K_PHI] > 0.0),
        roll_centres=(np.array(c.track_params[ROLL_CENTRE:ROLL_CENTRE + 2], dtype=float),
                      np.array(c.track_params[ROLL_CENTRE + 2:ROLL_CENTRE + 4], dtype=float)))


# ------------------------------------------------------------------------------ 1. track
@dataclass(frozen=True)
class _Station:
    """The layout at one body station: curvature [1/m] and its slope [1/m^2], signed cant
    angle [rad] and its slope [rad/m], gauge [m] and its slope [-]."""

    k: float
    dk: float
    phi: float
    dphi: float
    gauge: float
    dgauge: float


def _station(model: _Model, s: float) -> _Station:
    k, dk, _S, phi, dphi, g, dg = (float(v[0]) for v in track_lookup_reference(s, *model.nodes))
    return _Station(k, dk, phi, dphi, g, dg)


@dataclass(frozen=True)
class _Options:
    """The terms the kernel's formulation leaves out (:func:`reference_rhs`)."""

    layout_rates: bool = True
    gauge_rate: bool = True
    frame_rotation: bool = True


# ------------------------------------------------------------------------------ 2. kinematics
@dataclass(frozen=True)
class _Motion:
    """Translation r, rotation vector theta (phi, theta, psi) of a body and their rates."""

    r: np.ndarray
    theta: np.ndarray
    dr: np.ndarray
    dtheta: np.ndarray


def _motion(body: _Body, q: np.ndarray, v: np.ndarray) -> _Motion:
    def pick(arr, idx):
        return np.array([arr[i] if i >= 0 else 0.0 for i in idx])

    tr, rot = body.dofs[:3], body.dofs[3:]
    return _Motion(pick(q, tr), pick(q, rot), pick(v, tr), pick(v, rot))


@dataclass(frozen=True)
class _PointKinematics:
    u: np.ndarray       # displacement in the home frame [m]
    du: np.ndarray      # its rate [m/s]
    arm: np.ndarray     # moment arm from the body reference [m]
    theta: np.ndarray   # rotation relative to the home frame and the tangent at the point [rad]
    dtheta: np.ndarray  # its rate [rad/s]


def _point(body: _Body, motion: _Motion, p: np.ndarray, own: _Station, home: _Station,
           speed: float, opt: _Options) -> _PointKinematics:
    """Section 2 of the module docstring (and the options ``layout_rates``,
    ``frame_rotation`` of :func:`reference_rhs`)."""
    a = p - np.array([body.x_ref, 0.0, body.z_ref])
    cant_diff = home.phi - own.phi
    theta_h = motion.theta - cant_diff * E_X
    chord = np.array([own.k * a[0] * a[1], -0.5 * own.k * a[0] ** 2, 0.0])
    u = motion.r + np.cross(theta_h, a) + chord
    du = motion.dr + np.cross(motion.dtheta, a)
    theta_p = theta_h - own.k * a[0] * E_Z
    dtheta_p = motion.dtheta.copy()
    dcant = speed * (home.dphi - own.dphi)  # rate of the cant difference [rad/s]
    if opt.frame_rotation:
        # the body's reference point, at z_b over the rail level of its own frame, seen from
        # the home frame: rotated by -cant_diff about the track centre line
        turn = _rot_x(-cant_diff) - np.eye(3)
        ref = motion.r + body.z_ref * E_Z
        u = u + turn @ ref
        du = du + turn @ motion.dr
        if opt.layout_rates:
            du = du - np.cross(dcant * E_X, _rot_x(-cant_diff) @ ref)
    if opt.layout_rates:
        du = du + speed * own.dk * np.array([a[0] * a[1], -0.5 * a[0] ** 2, 0.0]) \
            - np.cross(dcant * E_X, a)
        dtheta_p = dtheta_p - dcant * E_X - speed * own.dk * a[0] * E_Z
    return _PointKinematics(u, du, a + np.cross(theta_h, a), theta_p, dtheta_p)


# ------------------------------------------------------------------------------ forces
class _GeneralisedForces:
    """Generalised forces on the velocity DOFs and, per DOF, the sum of the magnitudes of the
    contributions (the scale of its round-off: forces that cancel keep their scale)."""

    def __init__(self, n: int):
        self.f = np.zeros(n)
        self.scale = np.zeros(n)
        #: what is being added now ("inertial", "gyroscopic", "element:<row>", "contact",
        #: "track"), and the generalised forces by what they come from (the yaw balance)
        self.source = ""
        self.by_source: dict[str, np.ndarray] = {}

    def add(self, i: int, value: float, magnitude: float | None = None) -> None:
        if i < 0:
            return
        self.f[i] += value
        self.scale[i] += abs(value) if magnitude is None else magnitude
        part = self.by_source.get(self.source)
        if part is None:
            part = self.by_source[self.source] = np.zeros(self.f.size)
        part[i] += value


def _apply(gen: _GeneralisedForces, body: _Body, q: np.ndarray, force: np.ndarray,
           moment: np.ndarray, arm: np.ndarray, to_body: np.ndarray | None = None) -> None:
    """Force at the arm and a moment on a body (section 3 of the module docstring); with
    ``to_body`` (option ``frame_rotation``) both are first turned from the home frame into the
    body's own frame."""
    m_total = np.cross(arm, force) + moment
    m_scale = _cross_bound(arm, force) + np.abs(moment)
    if to_body is not None:
        force = to_body @ force
        m_total = to_body @ m_total
        m_scale = np.abs(to_body) @ m_scale
    ix, iy, iz, iphi, ith, ipsi = body.dofs
    gen.add(ix, force[0])
    gen.add(iy, force[1])
    gen.add(iz, force[2])
    gen.add(iphi, m_total[0], m_scale[0])
    gen.add(ipsi, m_total[2], m_scale[2])
    if ith >= 0:
        if body.hosted:
            e_axle = np.array([-q[ipsi], 1.0, q[iphi]])
            gen.add(ith, float(e_axle @ m_total), float(np.abs(e_axle) @ m_scale))
        else:
            gen.add(ith, m_total[1], m_scale[1])


def _inertial_loads(model: _Model, gen: _GeneralisedForces, stations: list[_Station],
                    x: np.ndarray, v: np.ndarray) -> None:
    """Section 4: gravity, centripetal and frame-rotation loads, wheelset gyroscopics."""
    V = model.speed
    lay = model.layout
    gen.source = "inertial"
    for body in model.bodies:
        if body.hosted:
            continue
        st = stations[body.slot]
        _, iy, iz, _, _, ipsi = body.dofs
        m = model.mass[iy]  # includes the hosted bodies (they share the translations)
        gen.add(iy, m * (-G_ACCEL * math.sin(st.phi) - V * V * st.k * math.cos(st.phi)),
                m * (G_ACCEL * abs(math.sin(st.phi)) + V * V * abs(st.k * math.cos(st.phi))))
        gen.add(iz, m * (-G_ACCEL * math.cos(st.phi) + V * V * st.k * math.sin(st.phi)),
                m * (G_ACCEL * abs(math.cos(st.phi)) + V * V * abs(st.k * math.sin(st.phi))))
        gen.add(ipsi, -model.mass[ipsi] * V * V * st.dk)
    gen.source = "gyroscopic"
    for w, ws in enumerate(model.wheelsets):
        st = stations[ws.slot]
        i_spin = model.mass[lay.npos + w]
        omega = V / model.r0 + x[lay.spin + w]
        gen.add(ws.iphi, i_spin * omega * (v[ws.ipsi] + V * st.k),
                i_spin * abs(omega) * (abs(v[ws.ipsi]) + abs(V * st.k)))
        gen.add(ws.ipsi, -i_spin * omega * v[ws.iphi])


def _element_motions(model: _Model, stations: list[_Station], q: np.ndarray, v: np.ndarray,
                     opt: _Options):
    """Per element (in table order): the element and the kinematics of its attachment point on
    A and on B in the home frame (section 2)."""
    motions = [_motion(b, q, v) for b in model.bodies]
    for el in model.elements:
        ba, bb = model.bodies[el.body_a], model.bodies[el.body_b]
        home = stations[bb.slot]
        ka = _point(ba, motions[el.body_a], el.point, stations[ba.slot], home, model.speed, opt)
        kb = _point(bb, motions[el.body_b], el.point, home, home, model.speed, opt)
        yield el, ka, kb


def _force_elements(model: _Model, gen: _GeneralisedForces, stations: list[_Station],
                    q: np.ndarray, v: np.ndarray, x: np.ndarray, dxdt: np.ndarray,
                    scale: np.ndarray, rec: dict, opt: _Options) -> None:
    """Section 3: every element of the tables, load-carrying groups first."""
    lay = model.layout
    loads = np.zeros(1 + max([e.reg_out for e in model.elements] + [0]))
    # the springs that carry a load register are evaluated before the faces and guides that
    # read it (the order of the others does not matter)
    kin = sorted(_element_motions(model, stations, q, v, opt),
                 key=lambda item: item[0].reg_in >= 0)
    for el, ka, kb in kin:
        gen.source = f"element:{el.row}"
        ba, bb = model.bodies[el.body_a], model.bodies[el.body_b]
        s1 = x[el.state] if el.state >= 0 else 0.0
        s2 = x[el.state + 1] if BY_CODE[el.type].states == 2 else 0.0
        q_load = loads[el.reg_in] if el.reg_in >= 0 else 0.0
        d = ka.u - kb.u
        force, moment, rates, out = element_forces_reference(
            el.type, el.direction, d, ka.du - kb.du, ka.theta - kb.theta,
            ka.dtheta - kb.dtheta, el.params, s1, s2, q_load, model.friction_exponent)
        force = np.asarray(force, dtype=float)
        moment = np.asarray(moment, dtype=float)
        to_a = None
        if opt.frame_rotation:  # home-frame components -> A's frame (cant difference)
            to_a = _rot_x(stations[bb.slot].phi - stations[ba.slot].phi)
        _apply(gen, ba, q, force, moment, ka.arm, to_a)
        _apply(gen, bb, q, -force, -moment, kb.arm)
        if el.reg_out >= 0:
            loads[el.reg_out] += force[2]
        if el.state >= 0:
            j = el.state - lay.fric
            nst = BY_CODE[el.type].states
            for k in range(nst):
                dxdt[el.state + k] = rates[k]
                scale[el.state + k] = abs(rates[k])
            if nst == 2:  # the friction face: a 2-D slider in its (y, z) plane
                rec["friction_u"][j:j + 2] = d[1:3]
                rec["friction_rate"][el.fric_rec] = math.hypot(rates[0], rates[1])
            else:
                rec["friction_u"][j] = out
                rec["friction_rate"][el.fric_rec] = abs(rates[0])
        if el.guide_rec >= 0:
            rec["guide_u_m"][el.guide_rec] = out


def element_motion(t: float, x: np.ndarray, compiled: Model, *, layout_rates: bool = True,
                   frame_rotation: bool = True) -> list[dict[str, np.ndarray]]:
    """The relative motion every element's law sees, in table order: displacement ``d`` [m],
    velocity ``v`` [m/s], rotation ``a`` [rad] and its rate ``w`` [rad/s] (section 2 of the
    module docstring; the options as in :func:`reference_rhs`)."""
    model = _model(compiled)
    lay = model.layout
    x = np.asarray(x, dtype=float)
    stations = [_station(model, model.s_start + model.speed * t + xs) for xs in model.slot_x]
    return [{"d": ka.u - kb.u, "v": ka.du - kb.du, "a": ka.theta - kb.theta,
             "w": ka.dtheta - kb.dtheta}
            for _el, ka, kb in _element_motions(model, stations, x[:lay.npos],
                                                x[lay.npos:2 * lay.npos],
                                                _Options(layout_rates, False, frame_rotation))]


# ------------------------------------------------------------------------------ 5. contact
def polach_with_coefficients(a: float, b: float, fn: float, g_mod: float, mu: float, xi: float,
                             eta: float, phi: float, c11: float, c22: float, c23: float
                             ) -> tuple[float, float, float]:
    """Polach's method (Polach 1999/2005, k_A = k_S = 1; ``railwear.contact.polach``) with the
    patch's Kalker coefficients given: creep forces on the wheel (Fx [N], Fy [N], Mz = 0).

    Lateral creepage corrected for spin eta_C = eta + phi a when that is larger in magnitude;
    s_C = |(xi, eta_C)|; the gradient of the tangential stress eps = (2/3) C pi a^2 b s_C /
    (Q mu) with the shear stiffness C = 3 G c_jj / (8 a), c_jj = |(C11 xi, C22 eta)| / |(xi, eta)|;
    F = (2 Q mu / pi) (eps / (1 + eps^2) + atan eps) against the slip; the spin's lateral force
    (9/16) a Q mu K_S K_M phi / s_C with K_S = 1 + 6.3 (1 - exp(-a/b)),
    eps_psi = (8/3) G b sqrt(ab) C23 |eta_C| / (Q mu K_S), delta = (eps_psi^2 - 1)/(eps_psi^2 + 1),
    K_M = |eps_psi| (delta^3/3 - delta^2/2 + 1/6) - (1 - delta^2)^(3/2) / 3.
    """
    if fn <= 0.0:
        return 0.0, 0.0, 0.0
    eta_c = eta + phi * a if abs(eta + phi * a) > abs(eta) else eta
    s_c = math.hypot(xi, eta_c)
    if s_c == 0.0:
        return 0.0, 0.0, 0.0
    s = math.hypot(xi, eta)
    fx = fy = 0.0
    if s > 0.0:
        c_jj = math.hypot(c11 * xi / s, c22 * eta / s)
        stiffness = 3.0 * g_mod * c_jj / (8.0 * a)
        eps = 2.0 / 3.0 * stiffness * math.pi * a * a * b * s_c / (fn * mu)
        f = 2.0 * fn * mu / math.pi * (eps / (1.0 + eps * eps) + math.atan(eps))
        fx, fy = -f * xi / s_c, -f * eta / s_c
    if phi != 0.0:
        k_s = 1.0 + 6.3 * (1.0 - math.exp(-a / b))
        e_psi = 8.0 / 3.0 * g_mod * b * math.sqrt(a * b) * c23 * abs(eta_c) / (fn * mu * k_s)
        delta = (e_psi ** 2 - 1.0) / (e_psi ** 2 + 1.0)
        k_m = (abs(e_psi) * (delta ** 3 / 3.0 - delta ** 2 / 2.0 + 1.0 / 6.0)
               - math.sqrt(max(0.0, 1.0 - delta ** 2) ** 3) / 3.0)
        fy += 9.0 / 16.0 * a * fn * mu * k_s * k_m * phi / s_c
    return fx, fy, 0.0


def _creep(model: _Model, cand: np.ndarray, a: float, b: float, fn: float, xi: float,
           eta: float, spin: float) -> tuple[float, float, float]:
    if fn <= 0.0:
        return 0.0, 0.0, 0.0
    G, nu, mu = model.shear_modulus, model.poisson, model.mu
    if model.creep == "polach":
        return polach_with_coefficients(a, b, fn, G, mu, xi, eta, spin, cand[T_C11],
                                        cand[T_C22], cand[T_C23])
    if model.creep == "fastsim":
        law = fastsim_forces if model.compiled_creep else fastsim_reference
        return law(a, b, fn, G, nu, mu, xi, eta, spin, *model.grid, False)
    if model.creep == "fastrip":
        law = fastrip_forces if model.compiled_creep else fastrip_reference
        return law(a, b, fn, G, nu, mu, xi, eta, spin, *model.grid)
    return linear_forces_reference(a, b, G, nu, xi, eta, spin)


def _empty_patch(angle: float = 0.0, s: float = 0.0, y: float = 0.0) -> np.ndarray:
    row = np.zeros(NPF)
    row[PATCH_FIELDS.index("angle_rad")] = angle
    row[PATCH_FIELDS.index("wheel_s_m")] = s
    row[PATCH_FIELDS.index("contact_y_m")] = y
    return row


def _rot2(a: float) -> np.ndarray:
    """2-D rotation by a in a side-local (y, z) plane (positive turns y toward z)."""
    return np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])


def _seen_from_rail(centre: np.ndarray, roll: float, a: float, foot: np.ndarray
                    ) -> tuple[np.ndarray, float]:
    """Section 5a: a wheel's centre and roll (side-local) seen from its rail rolled by a about
    its foot: centre turned by -a about the foot, roll less a (a table of an upright rail then
    applies)."""
    return foot + _rot2(-a) @ (centre - foot), roll - a


def _table_coordinates(model: _Model, centre: np.ndarray, roll: float, a: float,
                       foot: np.ndarray, z_rail: float, psi: float
                       ) -> tuple[float, float, float]:
    """Section 5: a wheel's table coordinates (y_rel, z_rel, roll) from its centre and roll
    (side-local, over the rail without its deflection ``z_rail``): seen from its rail rolled by
    a about its foot (section 5a; the deflection a translation after that), the taping point
    (y_tape, -r0) rolled, and with the yaw envelope the axle's projection
    (docs/vehicle-track.md 13.9)."""
    if a != 0.0:
        centre, roll = _seen_from_rail(centre, roll, a, foot)
    centre[1] -= z_rail
    c, s = math.cos(roll), math.sin(roll)
    taping = centre + np.array([[c, -s], [s, c]]) @ np.array([model.y_tape, -model.r0])
    y_rel, z_rel = taping[0] - model.y_tape, taping[1]
    if model.yaw_envelope:
        y_rel -= yaw_axle_shift(model.y_tape, roll, psi)
    return float(y_rel), float(z_rel), roll


def _vertical_penetration(model: _Model, cand: np.ndarray, z_rel: float, psi: float) -> float:
    """Section 5: a candidate's vertical penetration -(gap + z_rel) [m]; with the yaw envelope
    the yawed wheel reaches lower by r tan^2(gamma) psi^2 / 2 there (docs/vehicle-track.md
    13.9)."""
    delta_v = -(cand[F_GAP] + z_rel)
    if model.yaw_envelope:
        delta_v += yaw_envelope_lowering(cand[F_RADIUS], cand[F_ANGLE], psi)
    return float(delta_v)


def _rolling_rail_velocity(sg: float, phid_rail: float, y_point: float, foot: np.ndarray
                           ) -> np.ndarray:
    """Section 5a: the track-frame velocity (x, y, z) of the rail top at side-local lateral
    position ``y_point`` from the rail's roll rate: w x (point - foot), w = sg phi_r'."""
    w_loc = sg * phid_rail
    v_loc = np.array([-w_loc * (0.0 - foot[1]), w_loc * (y_point - foot[0])])
    return np.array([0.0, sg * v_loc[0], v_loc[1]])


def _moment_on_rail(sg: float, a: float, cand: np.ndarray, foot: np.ndarray,
                    force: np.ndarray) -> tuple[float, float]:
    """Section 5a: the moment (track frame, about x) about the rail's foot of the contact's
    force on the rail, -``force`` (track frame), at the candidate's point of the rail's frame
    turned by a into the track's side-local frame; and its round-off scale."""
    lever = _rot2(a) @ (np.array([cand[F_Y], cand[F_Z]]) - foot)
    f_loc = np.array([-sg * force[1], -force[2]])
    m_loc = lever[0] * f_loc[1] - lever[1] * f_loc[0]
    return sg * m_loc, float(np.abs(lever) @ np.abs(f_loc[::-1]))


def _contact(model: _Model, gen: _GeneralisedForces, stations: list[_Station], t: float,
             x: np.ndarray, q: np.ndarray, v: np.ndarray, rec: dict, opt: _Options) -> None:
    """Section 5 for every wheel, then the track (section 6)."""
    gen.source = "contact"
    V = model.speed
    lay = model.layout
    s_c = model.s_start + V * t
    power = np.zeros(3)
    for w, ws in enumerate(model.wheelsets):
        st = stations[ws.slot]
        irr, dirr = rail_lookup_reference(s_c + ws.x_ref, *model.irregularity)
        y_w, z_w, phi_w, psi_w = q[ws.iy], q[ws.iz], q[ws.iphi], q[ws.ipsi]
        omega_spin = V / model.r0 + x[lay.spin + w]
        e_axle = _rot_z(psi_w) @ _rot_x(phi_w) @ E_Y
        omega = omega_spin * e_axle + np.array([v[ws.iphi], 0.0, v[ws.ipsi] + V * st.k])
        v_centre = np.array([V * (1.0 - st.k * y_w) + v[ws.ix], v[ws.iy], v[ws.iz]])
        for side, sg in ((0, 1.0), (1, -1.0)):
            i_ry, i_rz = ws.track0 + 2 * side, ws.track0 + 2 * side + 1
            i_rphi = ws.track0 + 7 + side
            y_rail = irr[side] + q[i_ry] + sg * 0.5 * (st.gauge - model.gauge_table)
            rail_velocity = np.array([0.0, v[i_ry] + V * dirr[side],
                                      v[i_rz] + V * dirr[2 + side]])
            if opt.gauge_rate:
                rail_velocity[1] += sg * 0.5 * V * st.dgauge
            # the wheel in its table's side-local frame (its rolled taping point, seen from
            # its rail)
            centre_loc = np.array([sg * (y_w - y_rail), model.r0 + z_w - irr[2 + side]])
            a_roll = sg * q[i_rphi] if model.rail_roll else 0.0
            foot = model.roll_centres[side]
            y_rel, z_rel, roll_loc = _table_coordinates(model, centre_loc, sg * phi_w, a_roll,
                                                        foot, q[i_rz], psi_w)
            if model.rail_roll:
                rail_velocity += _rolling_rail_velocity(sg, v[i_rphi],
                                                        model.y_tape + y_rel, foot)
            try:
                cands = model.tables[side].lookup(y_rel, roll_loc)[:NC]
            except ValueError:
                cands = np.zeros((0, T_WEIGHT + 1))
                rec["derailed"] = True
            rec["jump_cell"][w, side] = bool(np.any(cands[:, T_WEIGHT] != 1.0))
            f_wheel = np.zeros(3)
            n_sum = xi_sum = eta_sum = spin_sum = tg_sum = tg_corner = 0.0
            for kk, cand in enumerate(cands):
                gam = cand[F_ANGLE]
                delta_n = _vertical_penetration(model, cand, z_rel, psi_w) * math.cos(gam)
                if delta_n <= 0.0:
                    if w == 0:
                        rec["patches"][side * NC + kk] = _empty_patch(gam, cand[F_S], cand[F_Y])
                    continue
                # the normal of the rail's frame turned with the rail's roll
                normal = np.array([0.0, -sg * math.sin(gam + a_roll), math.cos(gam + a_roll)])
                t_x = E_X
                t_y = np.cross(normal, t_x)
                arm = _rot_x(phi_w) @ np.array([cand[F_X], sg * (model.y_tape + cand[F_S]),
                                                -cand[F_RADIUS]])
                # yawed wheel (first order in psi, as the rest of the kinematics): the point
                # of the unyawed table turns with the wheelset (-psi times its lateral arm) and
                # the touching point moves along the wheel's circle by the lead r tan(gamma)
                # psi (the flange contact ahead of the axle on the wheel that attacks its rail)
                arm[0] += psi_w * (sg * cand[F_RADIUS] * math.tan(gam) - arm[1])
                v_rel = v_centre + np.cross(omega, arm) - rail_velocity
                fn = max(0.0, cand[T_KH] * delta_n ** 1.5
                         - model.contact_damping * float(v_rel @ normal))
                a = cand[T_A1] * math.sqrt(delta_n)
                b = cand[T_B1] * math.sqrt(delta_n)
                xi = float(v_rel @ t_x) / V
                eta = float(v_rel @ t_y) / V
                spin = float(omega @ normal) / V
                fx, fy, mz = _creep(model, cand, a, b, fn, xi, eta, spin)
                wk = cand[T_WEIGHT]
                fn, fx, fy, mz = wk * fn, wk * fx, wk * fy, wk * mz
                force = fn * normal + fx * t_x + fy * t_y
                moment = np.cross(arm, force) + mz * normal
                m_scale = _cross_bound(arm, force) + np.abs(mz * normal)
                f_scale = np.abs(fn * normal) + np.abs(fx * t_x) + np.abs(fy * t_y)
                gen.add(ws.ix, force[0], f_scale[0])
                gen.add(ws.iy, force[1], f_scale[1])
                gen.add(ws.iz, force[2], f_scale[2])
                gen.add(ws.iphi, moment[0], m_scale[0])
                gen.add(ws.ipsi, moment[2], m_scale[2])
                gen.add(lay.npos + w, moment[1], m_scale[1])  # spin: about the track y
                gen.add(i_ry, -force[1], f_scale[1])
                gen.add(i_rz, -force[2], f_scale[2])
                if model.rail_roll:
                    gen.add(i_rphi, *_moment_on_rail(sg, a_roll, cand, foot, force))
                f_wheel += force
                rec["n_contacts"][w, side] += 1
                tg = abs(fx * xi) + abs(fy * eta)
                n_sum += fn
                xi_sum += fn * xi
                eta_sum += fn * eta
                spin_sum += fn * spin
                tg_sum += tg
                if gam >= model.gauge_corner_angle:  # the rail's gauge corner
                    tg_corner += tg
                power += (-(fx * float(v_rel @ t_x) + fy * float(v_rel @ t_y) + mz * spin * V),
                          V * tg, V * (tg + abs(mz * spin)))
                if w == 0:
                    rec["patches"][side * NC + kk] = (fn, tg, gam, cand[F_S], a, b, xi, eta,
                                                      spin, fx, fy, abs(fx * xi),
                                                      abs(mz * spin), cand[F_Y])
            rec["Y_N"][w, side] = f_wheel[1]
            rec["Q_N"][w, side] = f_wheel[2]
            rec["tgamma_wheel_N"][w, side] = tg_sum
            rec["tgamma_gauge_corner_N"][w, side] = tg_corner
            if n_sum > 0.0:
                rec["creepages"][w, side] = (xi_sum / n_sum, eta_sum / n_sum, spin_sum / n_sum)
        # 6. the co-moving track under the wheelset
        it = slice(ws.track0, ws.track0 + N_TRACK_DOF)
        f_track = comoving_track_forces_reference(q[it], v[it], model.track)
        _, k_mat, c_mat = model.track.matrices()
        track_scale = np.abs(k_mat) @ np.abs(q[it]) + np.abs(c_mat) @ np.abs(v[it])
        gen.source = "track"
        for r in range(N_TRACK_DOF):
            gen.add(ws.track0 + r, f_track[r], track_scale[r])
        gen.source = "contact"
        rec["wheelset_y_m"][w] = y_w
        rec["wheelset_psi_rad"][w] = psi_w
    rec["power_W"][:] = power
    if rec["derailed"]:
        rec["power_W"][0] = math.nan


# ------------------------------------------------------------------------------ the RHS
def reference_rhs(t: float, x: np.ndarray, compiled: Model, *, layout_rates: bool = True,
                  gauge_rate: bool = True, frame_rotation: bool = True,
                  compiled_creep: bool = False) -> tuple[np.ndarray, dict]:
    """dx/dt of the whole model at time t [s] and state x, and the recorded outputs.

    ``compiled`` is the model record ``railwear.dynamics.simulate.build(scenario).model``
    (read here by its field names, not through the kernel); the equations are those
    of the module docstring (``layout_rates``, ``gauge_rate``, ``frame_rotation``: terms the
    kernel's formulation leaves out, all off by default; ``compiled_creep``: FASTSIM's and
    FaStrip's forces from their compiled kernels, for diagnostics, :class:`_Model`).

    Returns ``(dxdt, record)``: ``dxdt`` (nstate,) and a dict with ``Y_N``, ``Q_N``,
    ``tgamma_wheel_N`` (nw, 2), ``tgamma_gauge_corner_N`` (nw, 2) the part of it on the rail's
    gauge corner (contact angle >= the gauge-corner angle), ``creepages`` (nw, 2, 3),
    ``wheelset_y_m``,
    ``wheelset_psi_rad`` (nw,), ``power_W`` (3,), ``friction_rate`` (friction elements,),
    ``friction_u`` (sliders,), ``guide_u_m`` (guides,), ``patches`` (2 NC, NPF) of the leading
    wheelset (fields :data:`PATCH_FIELDS`), ``derailed`` (a wheel off its table),
    ``n_contacts`` (nw, 2) the loaded candidates of each wheel, ``jump_cell`` (nw, 2) whether
    the wheel's table lookup fell in a contact-jump cell (weights below 1), and ``dxdt_scale``
    (nstate,): per component the sum of the magnitudes of the terms that make it (forces over
    the generalised mass; |v| for a position; |rate| for a slider), the yardstick of its
    round-off, and ``generalised_by_source``: the generalised forces (nvel,) [N, N m] by what
    they come from, ``"inertial"``, ``"gyroscopic"``, ``"element:<row>"`` (a row of the
    element tables), ``"contact"`` (wheel-rail normal and creep forces, on the wheelsets and
    the rails) and ``"track"`` (the track's springs and dampers); they sum to the generalised
    forces (the yaw balance of ``railwear.dynamics.yaw_balance``). :func:`pack_record` lays
    the record out as the kernel's ``rec``.
    """
    model = _model(compiled)
    if compiled_creep:
        model = replace(model, compiled_creep=True)
    lay = model.layout
    x = np.asarray(x, dtype=float)
    q = x[:lay.npos]
    v = x[lay.npos:2 * lay.npos]
    stations = [_station(model, model.s_start + model.speed * t + xs) for xs in model.slot_x]
    rec = {
        "Y_N": np.zeros((lay.nw, 2)), "Q_N": np.zeros((lay.nw, 2)),
        "tgamma_wheel_N": np.zeros((lay.nw, 2)), "tgamma_gauge_corner_N": np.zeros((lay.nw, 2)),
        "creepages": np.zeros((lay.nw, 2, 3)),
        "wheelset_y_m": np.zeros(lay.nw), "wheelset_psi_rad": np.zeros(lay.nw),
        "power_W": np.zeros(3), "friction_rate": np.zeros(lay.nfric_elements),
        "friction_u": np.zeros(lay.nfric_states), "guide_u_m": np.zeros(lay.nguides),
        "patches": np.zeros((2 * NC, NPF)), "derailed": False,
        "n_contacts": np.zeros((lay.nw, 2), dtype=int),
        "jump_cell": np.zeros((lay.nw, 2), dtype=bool),
    }
    dxdt = np.zeros(lay.nstate)
    scale = np.zeros(lay.nstate)
    gen = _GeneralisedForces(lay.nvel)
    _inertial_loads(model, gen, stations, x, v)
    opt = _Options(layout_rates, gauge_rate, frame_rotation)
    _force_elements(model, gen, stations, q, v, x, dxdt, scale, rec, opt)
    _contact(model, gen, stations, t, x, q, v, rec, opt)
    # 7. assembly
    dxdt[:lay.npos] = v
    scale[:lay.npos] = np.abs(v)
    dxdt[lay.npos:lay.npos + lay.nvel] = gen.f / model.mass[:lay.nvel]
    scale[lay.npos:lay.npos + lay.nvel] = gen.scale / model.mass[:lay.nvel]
    rec["dxdt_scale"] = scale
    rec["generalised_by_source"] = gen.by_source
    return dxdt, rec


def pack_record(record: dict, layout: StateLayout) -> np.ndarray:
    """The record of :func:`reference_rhs` in the layout of the kernel's ``rec`` (nrec,)."""
    L = layout
    out = np.zeros(L.nrec)
    out[L.rec_y:L.rec_y + 2 * L.nw] = record["Y_N"].ravel()
    out[L.rec_q:L.rec_q + 2 * L.nw] = record["Q_N"].ravel()
    out[L.rec_ws:L.rec_ws + 2 * L.nw] = np.column_stack(
        (record["wheelset_y_m"], record["wheelset_psi_rad"])).ravel()
    out[L.rec_power:L.rec_power + 3] = record["power_W"]
    out[L.rec_creep:L.rec_creep + 6 * L.nw] = record["creepages"].ravel()
    out[L.rec_fric:L.rec_fric + L.nfric_elements] = record["friction_rate"]
    out[L.rec_guide:L.rec_guide + L.nguides] = record["guide_u_m"]
    out[L.rec_fu:L.rec_fu + L.nfric_states] = record["friction_u"]
    out[L.rec_tgw:L.rec_tgw + 2 * L.nw] = record["tgamma_wheel_N"].ravel()
    out[L.rec_tgc:L.rec_tgc + 2 * L.nw] = record["tgamma_gauge_corner_N"].ravel()
    out[L.rec_patch:L.nrec] = record["patches"].ravel()
    return out
