"""The yaw balance of the running gear: what turns each wheelset and bogie frame (issue 20
item 2).

At a state of the model, the generalised force on a body's yaw DOF psi (about the track-frame z
axis at the body, [N m]) is split by what it comes from, using the readable right-hand side's
ledger (``reference_rhs``'s ``generalised_by_source``):

    M_z = M_contact + sum_groups M_group + M_inertial + M_gyroscopic

``M_contact`` the wheel-rail normal and creep forces (on a wheelset only), ``M_group`` each
force-element group acting on the body (an axlebox's elements act on its wheelset's yaw: the
primary springs' shear, the Lenoir faces, the guide or the longitudinal stops; on a frame the
primary's reactions, the side bearers and the centre bowl), ``M_inertial`` the frame-rotation
term -I_z V^2 dk/dx (zero on a constant curve) and ``M_gyroscopic`` the spinning wheelset's
-I_y Omega phi'. In a steady state they cancel (the total is the equilibrium residual). Each
moment is also given in the outward sense: positive turns the body's leading end toward the
outer rail (the sign of the angle of attack, docs/nomenclature.md), so a steering moment of
the creep forces on an over-yawed leading wheelset is negative.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from railwear.dynamics.evaluation import attack_outward_sign
from railwear.dynamics.model import Model
from railwear.dynamics.reference_rhs import reference_rhs
from railwear.vehicle.assembly import VehicleModel

#: the bodies whose yaw balance is reported
BALANCED_KINDS = ("wheelset", "bogie_frame")


@dataclass(frozen=True)
class YawBalance:
    """One body's yaw balance (module docstring): ``moments_Nm`` by source (``contact``, each
    element group by name, ``inertial``, ``gyroscopic``), in the outward sense, and their sum
    ``total_Nm`` (the residual)."""

    body: str
    moments_Nm: dict[str, float]
    total_Nm: float

    def to_dict(self) -> dict:
        return {"body": self.body, "yaw_moment_outward_Nm": dict(self.moments_Nm),
                "total_outward_Nm": self.total_Nm}


def yaw_balance(state: np.ndarray, model: Model, vehicle_model: VehicleModel,
                outer_side: str, t_s: float = 0.0) -> list[YawBalance]:
    """The yaw balance of every wheelset and bogie frame at ``state`` (time ``t_s`` [s]) of
    ``model``, whose element rows are those of ``vehicle_model`` (module docstring)."""
    sign = attack_outward_sign(outer_side)
    _dxdt, rec = reference_rhs(t_s, state, model, compiled_creep=True)
    parts = rec["generalised_by_source"]
    group_of = {int(row): g.name for g in vehicle_model.groups for row in g.rows}
    out = []
    for body in vehicle_model.bodies:
        if body.kind not in BALANCED_KINDS:
            continue
        ipsi = body.dofs[5]
        moments: dict[str, float] = {}
        for source, vec in parts.items():
            value = float(vec[ipsi])
            if value == 0.0:
                continue
            if source.startswith("element:"):
                name = group_of[int(source.split(":", 1)[1])]
            elif source == "track":
                continue  # the track's forces act on its own DOFs
            else:
                name = source
            moments[name] = moments.get(name, 0.0) + sign * value
        out.append(YawBalance(body.name, {k: round(v, 3) for k, v in moments.items()},
                              round(sum(moments.values()), 3)))
    return out
