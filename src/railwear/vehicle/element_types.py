"""The force-element types: one registry of the vocabulary (issue 19 item 3).

Each :class:`ElementType` says what the assembly (``railwear.vehicle.assembly``), the compiled
and the readable element laws (``railwear.vehicle.elements``) and the equations of motion
(``railwear.dynamics.model``) need of a type: its name in a vehicle file, its code in the
kernels, its parameters in kernel order (key, required, default), its slider states, whether
its law reads the relative rotations, which load register it writes or reads (the springs that
carry the static load write it; the friction face and the guide take their normal force from
it) and whether it carries the static preload in parallel with the springs (the guide's rest is
balanced against them). The kernels read the per-code arrays :data:`SLIDER_STATES` and
:data:`READS_ROTATIONS` built from the records, not bare codes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# ---------------------------------------------------------------- kernel codes
T_SPRING_DAMPER = 0
T_ROTATIONAL_SPRING = 1
T_NESTED_SPRING = 2
T_BUMP_STOP = 3
T_TABLE_STOP = 4
T_FRICTION_FACE = 5
T_GUIDE = 6
T_SIDE_BEARER = 7
T_CENTRE_BOWL = 8


@dataclass(frozen=True)
class ElementType:
    """One force-element type (module docstring). ``params``: (key, required, default) in
    kernel order; ``load_register``: ``"writes"`` (its vertical force is a load other elements
    read), ``"reads"`` (its normal force comes from the ``load_from`` group's load) or ``""``;
    ``static_parallel``: it acts in parallel with the load-carrying springs in the static
    state (the guide's rest balance, ``assembly._guide_rest_penetration``)."""

    name: str
    code: int
    params: tuple[tuple[str, bool, float | None], ...]
    doc: str
    states: int = 0
    reads_rotations: bool = False
    load_register: str = ""
    static_parallel: bool = False

    @property
    def has_friction(self) -> bool:
        """It carries friction sliders (a pre-slip displacement, a slip record)."""
        return self.states > 0


_TYPES = (
    ElementType("spring_damper", T_SPRING_DAMPER, (
        ("k_x", False, 0.0), ("k_y", False, 0.0), ("k_z", False, 0.0),
        ("c_x", False, 0.0), ("c_y", False, 0.0), ("c_z", False, 0.0)),
        "linear spring-damper in x, y, z: F_A = f0 - k d - c v (f0: the static vertical "
        "preload when k_z > 0)", load_register="writes", static_parallel=True),
    ElementType("rotational_spring", T_ROTATIONAL_SPRING, (
        ("k_roll", False, 0.0), ("k_pitch", False, 0.0), ("k_yaw", False, 0.0),
        ("c_roll", False, 0.0), ("c_pitch", False, 0.0), ("c_yaw", False, 0.0)),
        "torsion spring-damper on the relative rotations (anti-roll bar, yaw stiffness): "
        "M_A = -k theta_rel - c theta_rel'", reads_rotations=True),
    ElementType("nested_spring", T_NESTED_SPRING, (
        ("k_outer", True, None), ("k_inner", True, None), ("inner_clearance", True, None),
        ("smoothing", True, None), ("k_outer_shear", True, None),
        ("k_inner_shear", True, None), ("c_vertical", False, 0.0)),
        "two nested coils (force_elements.nested_springs) + vertical damper",
        load_register="writes", static_parallel=True),
    ElementType("bump_stop", T_BUMP_STOP, (
        ("clearance_negative", True, None), ("clearance_positive", True, None),
        ("stiffness", True, None), ("smoothing", True, None)),
        "stop with clearances along one direction (force_elements.bump_stop)",
        static_parallel=True),
    ElementType("table_stop", T_TABLE_STOP, (),
                "symmetric tabulated force-deflection stop along one direction",
                static_parallel=True),
    ElementType("friction_face", T_FRICTION_FACE, (
        ("friction_coefficient", True, None), ("link_angle", True, None),
        ("load_share", True, None), ("slip_displacement", True, None)),
        "Lenoir face: 2-D Coulomb friction in the plane normal to x, N = share Q tan(alpha) "
        "from the load of the group ``load_from``", states=2, load_register="reads"),
    ElementType("guide", T_GUIDE, (
        ("link_angle", True, None), ("load_share", True, None), ("clearance", True, None),
        ("stiffness", True, None), ("damping", True, None), ("smoothing", True, None)),
        "longitudinal guidance with clearance, held by the pusher force N = share Q "
        "tan(alpha) (force_elements.axlebox_guide)", load_register="reads"),
    ElementType("side_bearer", T_SIDE_BEARER, (
        ("preload", True, None), ("stiffness", True, None), ("clearance", True, None),
        ("stop_stiffness", True, None), ("smoothing", True, None),
        ("friction_coefficient", True, None), ("slip_displacement", True, None)),
        "sprung side bearer with longitudinal friction", states=1),
    ElementType("centre_bowl", T_CENTRE_BOWL, (
        ("vertical_stiffness", True, None), ("lateral_stiffness", True, None),
        ("damping", True, None), ("longitudinal_clearance", True, None),
        ("longitudinal_stiffness", True, None), ("smoothing", True, None),
        ("radius", True, None), ("roll_stiffness", True, None),
        ("friction_coefficient", True, None), ("slip_displacement", True, None)),
        "flat centre bowl: vertical contact, lateral pivot, longitudinal play, roll restraint "
        "to the edge torque, yaw friction", states=1, reads_rotations=True),
)

#: the element types by the name a vehicle file gives
ELEMENT_TYPES: dict[str, ElementType] = {t.name: t for t in _TYPES}
#: the element types by kernel code
BY_CODE: dict[int, ElementType] = {t.code: t for t in _TYPES}
assert sorted(BY_CODE) == list(range(len(_TYPES)))

#: per kernel code: the number of slider states (the compiled right-hand side reads these)
SLIDER_STATES = np.array([BY_CODE[c].states for c in range(len(_TYPES))], dtype=np.int64)
#: per kernel code: 1 if the law reads the relative rotations of its bodies
READS_ROTATIONS = np.array([int(BY_CODE[c].reads_rotations) for c in range(len(_TYPES))],
                           dtype=np.int64)
