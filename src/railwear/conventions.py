"""Constants and notations shared by every layer of railwear (one value, one parser each).

- ``G_ACCEL`` = 9.80665 m/s^2, the standard acceleration of gravity (3rd CGPM 1901; ISO
  80000-3). The vehicle parameters' static preloads and the equations of motion use the same
  value, so the static state balances exactly (railwear 0.1 used 9.81 in the equations of
  motion and 9.80665 for the preloads).
- Steel of wheel and rail: ``STEEL_YOUNGS_MODULUS_PA`` = 2.1e11 Pa and
  ``STEEL_POISSON_RATIO`` = 0.28 (the study's Table 1 gives nu = 0.28; E = 210 GPa is the
  usual value for rail and wheel steel, EN 13674-1 / EN 13262 design data), and the shear
  modulus :func:`shear_modulus_pa` G = E / (2 (1 + nu)) = 8.20e10 Pa, used by the Hertz
  constants, the creep laws and the wear distribution alike.
- The rail inclination notation ``"1:N"`` (:func:`parse_rail_inclination`).
"""

from __future__ import annotations

import enum
import math
import re

from railwear.errors import InputError, require_range

__all__ = ["G_ACCEL", "STEEL_YOUNGS_MODULUS_PA", "STEEL_POISSON_RATIO",
           "STEEL_SHEAR_MODULUS_PA", "shear_modulus_pa", "parse_rail_inclination",
           "CreepModel", "CREEP_MODELS", "CREEP_ALIASES", "canonical_creep_model"]

G_ACCEL = 9.80665
#: Nominal distance between the rail centres (contact-point base) s0 [m] used to turn a cant
#: height into a cant angle, phi_t = asin(S / s0) (docs/nomenclature.md; EN 13803 defines cant
#: on a 1.500 m base for standard gauge).
CANT_BASE_M = 1.500
STEEL_YOUNGS_MODULUS_PA = 2.1e11
STEEL_POISSON_RATIO = 0.28


def shear_modulus_pa(nu: float = STEEL_POISSON_RATIO,
                     youngs_modulus_pa: float = STEEL_YOUNGS_MODULUS_PA) -> float:
    """G = E / (2 (1 + nu)) [Pa] (isotropic elasticity)."""
    return youngs_modulus_pa / (2.0 * (1.0 + nu))


STEEL_SHEAR_MODULUS_PA = shear_modulus_pa()

class CreepModel(enum.IntEnum):
    """The creep models, one registry of the vocabulary (issue 19 item 3): the member's name in
    lower case is the user's spelling (scenario ``creep``, ``--creep``), its value the code the
    compiled kernels dispatch on (``model.P_CREEP``; the wear distribution's own strip march
    uses the same codes). Listed in the order of the messages: FASTSIM (Kalker's simplified
    theory, the study's), FaStrip (Sichani et al. 2016), Polach's method (2005, the fast mode)
    and Kalker's linear theory (no saturation: small creepages only)."""

    FASTSIM = 1
    FASTRIP = 2
    POLACH = 0
    LINEAR = 3

    @property
    def label(self) -> str:
        """The user's spelling of the model."""
        return self.name.lower()

    def description(self, grid: tuple[int, int] = (10, 10)) -> str:
        """What the model is, as recorded in a result's provenance (``grid`` the strip grid
        of FASTSIM and FaStrip)."""
        g = f"{grid[0]}x{grid[1]}"
        return {CreepModel.POLACH: "polach (Kalker coefficients of the patch, kA = kS = 1)",
                CreepModel.FASTSIM: f"fastsim {g} (parabolic bound)",
                CreepModel.FASTRIP: f"fastrip {g}",
                CreepModel.LINEAR: "linear (Kalker's linear theory, no saturation)"}[self]

    @classmethod
    def of(cls, name: str) -> CreepModel:
        """The model of a (canonical or alias) name; an InputError for an unknown one."""
        return cls[canonical_creep_model(name).upper()]


#: The creep models' names (:class:`CreepModel`, in its order).
CREEP_MODELS = tuple(c.label for c in CreepModel)
#: Older names: ``fast`` (railwear 0.1's fast mode) is Polach.
CREEP_ALIASES = {"fast": "polach"}


def canonical_creep_model(name: str) -> str:
    """The creep model's name with aliases resolved; an InputError for an unknown one."""
    if not isinstance(name, str):
        raise InputError(f"creep: expected one of {', '.join(CREEP_MODELS)}, got {name!r}")
    key = name.strip().lower()
    key = CREEP_ALIASES.get(key, key)
    if key not in CREEP_MODELS:
        raise InputError(f"creep: {name!r} is not one of {', '.join(CREEP_MODELS)} (or 'fast', "
                         "an alias of 'polach')")
    return key


_INCL_RE = re.compile(r"^1\s*:\s*([0-9]+(?:\.[0-9]*)?(?:e[+-]?[0-9]+)?)$")


def parse_rail_inclination(value: str | float) -> float:
    """Rail inclination (rail cant) as an angle [rad] from ``"1:N"``, ``"vertical"`` or a float.

    ``"1:40"`` -> atan(1/40) = 0.024995 rad. N must lie in [5, 1000] (1:5 is steeper than any
    track uses; 1:1000 is practically vertical); ``"vertical"``, ``"none"``, ``"0"``,
    ``"1:inf"`` or 0 give 0 (an upright rail, or a rail file whose head is already inclined).
    A bare number is read as N (``40`` means 1:40), since an angle would be ambiguous in unit.
    """
    if isinstance(value, str):
        text = value.strip().lower()
        if text in ("vertical", "none", "0", "1:inf", "inf"):
            return 0.0
        m = _INCL_RE.match(text)
        if not m:
            raise InputError(
                f"rail_inclination: {value!r} is not of the form '1:N' (e.g. '1:40', '1:20') "
                "or 'vertical'"
            )
        n = float(m.group(1))
    elif isinstance(value, bool) or not isinstance(value, int | float):
        raise InputError(f"rail_inclination: expected '1:N' or 'vertical', got {value!r}")
    else:
        n = float(value)
        if n == 0.0 or math.isinf(n):
            return 0.0
    require_range("rail_inclination N (of 1:N)", n, 5.0, 1000.0,
                  hint="rail inclinations in use lie between 1:10 and 1:40; 'vertical' for none")
    return math.atan(1.0 / n)


#: the vehicle parameter sets shipped with railwear (``src/railwear/data/<name>.toml``)
BUNDLED_VEHICLES = ("sgnss_y25", "sgnss_y25_tare", "sgnss_y25_guided", "manchester_v1")
