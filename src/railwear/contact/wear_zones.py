"""The tread/flange boundary of the wheel's wear zones: which contacts are "flange" contacts.

The study splits the leading wheelset's wear number into contact regions (its Figure 1): region
A "wheel tread - rail head" (WT-RH) and region B "wheel flange - gauge corner" (WF-GC); its
Figure 8 shows, in the 375 m curve, one WT-RH contact on the inner wheel and two on the outer
wheel, an outer WT-RH and an outer WF-GC contact, and its Table 3 reports inner tread, outer
tread and outer flange wear. It does not say where it draws the line between A and B. The
regions are named by a wheel part *and* a rail part, so a boundary can be drawn on either body;
each rule below is one reading, with its boundary in its own unit:

- ``contact_angle`` (default): a patch is a flange patch when its contact angle |delta| >= the
  boundary [rad]; default 0.2371 rad, the slope of S1002 where its definition passes from the
  tread polynomial (section B) to the flange root (section C) at S = -26 mm ([EN13715]:
  dF/dS = -0.24169 there; railwear <= 0.3 used 0.2197 rad, atan 0.2234, a miscomputed slope,
  which put the tread between S = -26 and -25.1 mm in the flange zone).
- ``wheel_coordinate``: a flange patch when its position on the wheel profile S < the boundary
  [m] (S negative toward the flange, docs/nomenclature.md); default -0.026 m, the same S1002
  B/C breakpoint. Equal to ``contact_angle`` for S1002 up to the wheelset's roll (a few mrad),
  it differs on worn or measured wheels, whose slope at a given S is not S1002's.
- ``rail_region``: a flange patch when it is on the rail's **gauge corner**: the rail's own
  surface slope at the contact, the signed contact angle less the rail inclination, >= the
  boundary [rad]; default 0.2311 rad, 60E1 at the tangent point of its R80 shoulder and R13
  gauge-corner arcs ([EN13674-1]), the rule of the rail wear numbers
  (``railwear.dynamics.evaluation.rail_wear_numbers``). A contact on the flange root against
  the rail's R80 shoulder is a tread contact by this rule.

The default is chosen on the study's words, not by fit: the wear it reports is the wheel's
(WT-wear, WF-wear, "the wear distribution over the wheel profile"), so the boundary is drawn on
the wheel; of the two wheel-side rules the contact angle needs no profile-specific breakpoint
(it applies unchanged to a measured wheel, where "S = -26 mm" means nothing) and equals the
S1002 breakpoint on the study's own wheel. All three are reported side by side
(``SimulationResult.summary()["wear_number_by_zone_rule_N"]``); docs/vehicle-track.md 13.3.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from railwear.errors import InputError, require_choice, require_range

__all__ = ["WEAR_ZONE_RULES", "WearZoneRule", "ZoneRuleSpec", "flange_mask"]


@dataclass(frozen=True)
class ZoneRuleSpec:
    """One tread/flange rule of the registry: its name, the unit and default of its boundary,
    the allowed range of the boundary and what the rule compares."""

    name: str
    unit: str
    default: float
    lo: float
    hi: float
    description: str


#: the tread/flange rules (module docstring), by name
WEAR_ZONE_RULES: dict[str, ZoneRuleSpec] = {
    spec.name: spec for spec in (
        ZoneRuleSpec("contact_angle", "rad", 0.2371, 0.05, 1.2,
                     "flange when |contact angle| >= boundary (S1002 tread/root: 0.2371 rad)"),
        ZoneRuleSpec("wheel_coordinate", "m", -0.026, -0.070, 0.0,
                     "flange when the wheel profile coordinate S < boundary (S1002 tread/root: "
                     "-0.026 m; negative toward the flange)"),
        ZoneRuleSpec("rail_region", "rad", 0.2311, 0.05, 1.2,
                     "flange when on the rail's gauge corner: rail surface slope (contact angle "
                     "less the rail inclination) >= boundary (60E1 R80/R13: 0.2311 rad)"),
    )
}


@dataclass(frozen=True)
class WearZoneRule:
    """A tread/flange rule and its boundary (``None``: the rule's default), validated."""

    name: str = "contact_angle"
    boundary: float | None = None

    def __post_init__(self) -> None:
        require_choice("wear_zone_rule", self.name, tuple(WEAR_ZONE_RULES))
        spec = WEAR_ZONE_RULES[self.name]
        if self.boundary is None:
            object.__setattr__(self, "boundary", spec.default)
        else:
            object.__setattr__(self, "boundary", require_range(
                "wear_zone_boundary", self.boundary, spec.lo, spec.hi, spec.unit,
                hint=f"the boundary of the rule {self.name!r}: {spec.description}"))

    @property
    def spec(self) -> ZoneRuleSpec:
        return WEAR_ZONE_RULES[self.name]

    def label(self) -> str:
        """e.g. ``contact_angle >= 0.2371 rad``."""
        op = "<" if self.name == "wheel_coordinate" else ">="
        return f"{self.name} {op} {self.boundary:g} {self.spec.unit}"


def flange_mask(rule: WearZoneRule, contact_angle_rad: np.ndarray,
                wheel_s_m: np.ndarray | None = None,
                rail_inclination_rad: float = 0.0) -> np.ndarray:
    """True where a patch is in the flange zone under ``rule`` (module docstring).

    ``contact_angle_rad`` the signed contact angle of each patch sample (> 0 toward the flange
    side of its wheel), ``wheel_s_m`` its position on the wheel profile S [m] (same shape; needed
    by ``wheel_coordinate``), ``rail_inclination_rad`` the rail's inclination [rad] (needed by
    ``rail_region``)."""
    ang = np.asarray(contact_angle_rad, dtype=np.float64)
    if rule.name == "contact_angle":
        return np.abs(ang) >= rule.boundary
    if rule.name == "rail_region":
        return ang - rail_inclination_rad >= rule.boundary
    if wheel_s_m is None:
        raise InputError("wear_zone_rule: 'wheel_coordinate' needs the patches' wheel "
                         "coordinate (wheel_s_m)")
    s = np.asarray(wheel_s_m, dtype=np.float64)
    if s.shape != ang.shape:
        raise InputError(f"wheel_s_m: shape {s.shape} differs from contact_angle_rad "
                         f"{ang.shape}")
    return s < rule.boundary
