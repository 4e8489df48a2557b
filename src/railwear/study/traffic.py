"""Mixed traffic: a layout simulated for every member of the traffic that runs on the curve.

A study file may list ``[[traffic]]`` members (name, vehicle parameter set, speed, share of the
annual tonnage, and the cant deficiency / excess its line category allows). Each layout is then
simulated once per member (:class:`TrafficEvaluator`, wrapping the simulation evaluator), and
its responses are

- the **tonnage-weighted** wear numbers, ``wear_number_N = sum_m w_m f_m`` with
  w_m = share_m / sum(shares) (likewise every zone's wheel and rail wear number): the
  shares are of the annual tonnage, each member's wear number is per passage of one vehicle;
- per member ``<response>@<member>``: its own wear number and its safety quantities
  (``max_Y_over_Q``, ``max_sum_Y_2m_kN``, ``sum_Y_limit_kN`` with its own axle load), and
  ``cant_deficiency_mm@<member>`` = (S_eq(v_m) - S) [mm], ``cant_excess_mm@<member>`` = its
  negative, S_eq = 11.8 v^2 / R (study eq. 9).

The study's ``[[constraints]]`` on a safety response hold for **each** member
(:func:`expand_constraints`: ``max_Y_over_Q <= 0.8`` becomes ``max_Y_over_Q@m <= 0.8`` for
every member, ``max_sum_Y_2m_kN <= sum_Y_limit_kN`` each member's own limit), and every member
adds its cant deficiency and excess limits. Default limits, EN 13803 [EN13803] as commonly
quoted for mixed-traffic lines up to 200 km/h ([L]: the standard's tables could not be opened):
cant deficiency 150 mm (limiting value; 130 mm recommended), cant excess 110 mm (recommended;
the freight trains that run below the balancing speed are what it limits). A member's own
values override them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from railwear.errors import InputError
from railwear.study.evaluators import RAIL_RESPONSES, SIMULATION_RESPONSES, Evaluator

__all__ = ["TrafficMember", "TrafficEvaluator", "expand_constraints", "member_responses",
           "WEIGHTED", "PER_MEMBER", "DEFAULT_MAX_CANT_DEFICIENCY_MM",
           "DEFAULT_MAX_CANT_EXCESS_MM"]

#: EN 13803 limits as commonly quoted for mixed traffic up to 200 km/h [EN13803] ([L]).
DEFAULT_MAX_CANT_DEFICIENCY_MM = 150.0
DEFAULT_MAX_CANT_EXCESS_MM = 110.0
#: responses combined over the members by the tonnage shares (additive wear numbers)
WEIGHTED = tuple(r for r in SIMULATION_RESPONSES + RAIL_RESPONSES
                 if r.endswith("_N") and "wear" in r)
#: responses kept per member (``<response>@<member>``)
PER_MEMBER = ("wear_number_N", "max_Y_over_Q", "max_sum_Y_2m_kN", "sum_Y_limit_kN",
              "cant_deficiency_mm", "cant_excess_mm")
#: safety responses whose constraints hold for each member
SAFETY = ("max_Y_over_Q", "max_sum_Y_2m_kN", "sum_Y_limit_kN")


@dataclass(frozen=True)
class TrafficMember:
    """One kind of train on the curve: ``name`` (no ``@``), ``vehicle`` (bundled name or
    file; None: the study's), ``speed_kmh``, ``share`` of the annual tonnage (> 0; shares
    are normalised), and its cant deficiency / excess limits [mm]."""

    name: str
    vehicle: str | None
    speed_kmh: float
    share: float
    max_cant_deficiency_mm: float = DEFAULT_MAX_CANT_DEFICIENCY_MM
    max_cant_excess_mm: float = DEFAULT_MAX_CANT_EXCESS_MM

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "vehicle": self.vehicle, "speed_kmh": self.speed_kmh,
                "share": self.share, "max_cant_deficiency_mm": self.max_cant_deficiency_mm,
                "max_cant_excess_mm": self.max_cant_excess_mm}


def member_responses(members: list[TrafficMember]) -> tuple[str, ...]:
    """Every response a traffic study can model: the weighted ones, then per member."""
    return WEIGHTED + tuple(f"{r}@{m.name}" for m in members for r in PER_MEMBER)


def weights(members: list[TrafficMember]) -> dict[str, float]:
    """Normalised tonnage shares w_m = share_m / sum(shares)."""
    total = sum(m.share for m in members)
    return {m.name: m.share / total for m in members}


def cant_deficiency_mm(speed_kmh: float, radius_m: float, superelevation_m: float) -> float:
    """I = S_eq - S [mm] with S_eq = 11.8 v^2 / R [mm] (study eq. 9; 0 on straight track)."""
    s_eq = 0.0 if math.isinf(radius_m) else 11.8 * speed_kmh ** 2 / radius_m
    return s_eq - 1000.0 * superelevation_m


class TrafficEvaluator(Evaluator):
    """The simulation evaluator run for every traffic member; responses as the module says.
    Picklable (it travels to worker processes like the evaluator it wraps)."""

    name = "simulation"
    inputs = None
    option_defaults: dict[str, Any] = {}

    def __init__(self, inner: Evaluator, members: list[TrafficMember]) -> None:
        self.inner = inner
        self.members = list(members)
        self.options = dict(inner.options)
        self.base_dir = inner.base_dir
        self.responses = member_responses(self.members)

    def identity(self) -> dict[str, Any]:
        return {**self.inner.identity(), "traffic": [m.to_dict() for m in self.members]}

    def check_available(self) -> None:
        getattr(self.inner, "check_available", lambda: None)()

    def member_case(self, case: dict[str, Any], m: TrafficMember) -> dict[str, Any]:
        """The case as member ``m`` runs it: its speed, its vehicle (if it names one)."""
        sub = dict(case, speed_kmh=m.speed_kmh)
        if m.vehicle is not None:
            sub["vehicle"] = m.vehicle
        return sub

    def check_inputs(self, cases: list[dict[str, Any]]) -> None:
        """The inner evaluator's check over every member's version of the cases (each
        member's vehicle file included)."""
        self.inner.check_inputs([self.member_case(c, m) for c in cases for m in self.members])

    def case_inputs(self, case: dict[str, Any]) -> dict[str, dict[str, str]]:
        """The case's own files and, per member with its own vehicle, that vehicle file's
        content hash (``vehicle@<member>``): editing a member's vehicle makes every case new
        and ``study status`` names it (issue 21 item 1)."""
        from railwear.scenario import Scenario

        out = self.inner.case_inputs(case)
        for m in self.members:
            if m.vehicle is not None:
                member = Scenario.from_dict(self.member_case(case, m)).input_hashes()
                out[f"vehicle@{m.name}"] = member["vehicle"]
        return out

    def __call__(self, case: dict[str, Any], want_history: bool = False) -> dict[str, Any]:
        w = weights(self.members)
        out: dict[str, Any] = {r: 0.0 for r in WEIGHTED}
        lead = max(self.members, key=lambda m: m.share)
        for m in self.members:
            sub = self.member_case(case, m)
            try:
                res = self.inner(sub, want_history=want_history and m is lead)
            except Exception as exc:  # noqa: BLE001 - re-raised with the member named
                raise RuntimeError(f"traffic member {m.name!r}: {exc}") from exc
            for r in WEIGHTED:
                if r in res:
                    out[r] += w[m.name] * float(res[r])
            for r in PER_MEMBER[:4]:
                if r in res:
                    out[f"{r}@{m.name}"] = float(res[r])
            cd = cant_deficiency_mm(m.speed_kmh, float(case["radius_m"]),
                                    float(case["superelevation_m"]))  # a full scenario
            out[f"cant_deficiency_mm@{m.name}"] = cd
            out[f"cant_excess_mm@{m.name}"] = -cd
            if "_patch_history" in res:
                out["_patch_history"] = res["_patch_history"]
        return out


def expand_constraints(constraints: list[Any], members: list[TrafficMember],
                       constraint_type: Any) -> list[Any]:
    """The study's constraints for a traffic study: a constraint on a safety response holds
    for each member (its own ``max_from`` limit), any other is kept; each member adds its cant
    deficiency and excess limits."""
    out = []
    for c in constraints:
        if c.response in SAFETY:
            for m in members:
                out.append(constraint_type(
                    f"{c.response}@{m.name}", c.max,
                    f"{c.max_from}@{m.name}" if c.max_from else None,
                    f"{c.label or c.describe()} ({m.name})"))
        else:
            out.append(c)
    for m in members:
        out.append(constraint_type(f"cant_deficiency_mm@{m.name}", m.max_cant_deficiency_mm,
                                   None, f"cant deficiency <= {m.max_cant_deficiency_mm:g} mm "
                                   f"({m.name}, EN 13803)"))
        out.append(constraint_type(f"cant_excess_mm@{m.name}", m.max_cant_excess_mm, None,
                                   f"cant excess <= {m.max_cant_excess_mm:g} mm ({m.name}, "
                                   "EN 13803)"))
    return out


def check_members(members: list[TrafficMember]) -> None:
    names = [m.name for m in members]
    if len(set(names)) != len(names):
        raise InputError(f"traffic: repeated member name in {names}")
    for i, m in enumerate(members):
        if "@" in m.name or not m.name.strip():
            raise InputError(f"traffic[{i}].name: {m.name!r} must be a non-empty name without "
                             "'@'")
