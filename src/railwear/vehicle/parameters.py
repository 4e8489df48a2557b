"""Vehicle and flexible-track parameter sets: cited TOML data files -> validated frozen dataclasses.

File format (src/railwear/data/sgnss_y25.toml, track_flexible.toml)::

    [section]
    key_<unit> = { value = <number>, source = "<citation or reasoning>", estimate = true?,
                   note = "..."? }

Every key carries its SI unit as a suffix (kg, kgm2, m, N, N_per_m, Ns_per_m, Nm_per_rad, Nm2,
kg_per_m, rad, ratio) and every value a non-empty ``source``; ``estimate = true`` marks values not
taken from a publication (the source then states the reasoning). The loader flattens
``[section] key`` to the field ``section_key`` of :class:`VehicleParameters` /
:class:`TrackParameters`, rejects a missing, unknown, non-numeric or out-of-range entry with an
:class:`~railwear.errors.InputError` naming it, and keeps the sources in ``.sources`` and the
estimate flags in ``.estimates``.

Derived quantities are computed from the masses, never typed in: the static axle load
P0 = M g / 4 and the EN 14363 / study eq. 13 lateral-force limit 10 kN + P0/3 (vehicle-facts.md
§4: (sum Y)_2m <= alpha (10 + P0/3) kN, P0 in kN; the study uses alpha = 1 and quotes 74.9 kN).
"""

from __future__ import annotations

import dataclasses
import math
import re
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from railwear.conventions import BUNDLED_VEHICLES, G_ACCEL
from railwear.errors import InputError

__all__ = [
    "TrackParameters",
    "VehicleParameters",
    "load_track",
    "load_vehicle",
    "override_parameter_text",
    "read_parameter_file",
]

UNIT_SUFFIXES = ("kgm2", "kg_per_m", "kg", "Nm_per_rad", "Ns_per_m", "N_per_m", "Nm2", "N",
                 "rad", "ratio", "m")


@dataclass(frozen=True)
class Entry:
    """One parameter: value [SI unit of its key], source text, estimate flag, note."""

    value: float
    source: str
    estimate: bool = False
    note: str = ""
    calibrated: str = ""


def _load_toml(p: Path) -> dict[str, Any]:
    try:
        with p.open("rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError:
        raise InputError(f"parameter file: {str(p)!r} not found") from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"parameter file {str(p)!r}: not valid TOML ({exc})") from None


def read_parameter_file(path: str | Path, skip: tuple[str, ...] = ("structure", "element")
                        ) -> tuple[dict[str, str], dict[str, Entry]]:
    """Parse a parameter TOML into (meta, {section_key: Entry}) with format checks only;
    the top-level tables in ``skip`` (a vehicle's structure) are left out."""
    p = Path(path)
    raw = _load_toml(p)
    meta = {k: str(v) for k, v in raw.pop("meta", {}).items()}
    for k in skip:
        raw.pop(k, None)
    entries: dict[str, Entry] = {}
    for section, table in raw.items():
        if not isinstance(table, dict):
            raise InputError(f"{p.name}: top-level key {section!r} must be a [section] table")
        for key, item in table.items():
            name = f"{section}_{key}"
            if not any(key == u or key.endswith("_" + u) for u in UNIT_SUFFIXES):
                raise InputError(
                    f"{p.name}: [{section}] {key!r} does not end in a unit suffix "
                    f"({', '.join(UNIT_SUFFIXES)})"
                )
            if not isinstance(item, dict) or "value" not in item:
                raise InputError(f"{p.name}: [{section}] {key}: expected {{ value = ..., "
                                 "source = \"...\" }")
            src = item.get("source", "")
            if not isinstance(src, str) or not src.strip():
                raise InputError(f"{p.name}: [{section}] {key}: every value needs a source")
            v = item["value"]
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise InputError(f"{p.name}: [{section}] {key}: value {v!r} is not a finite "
                                 "number")
            extra = set(item) - {"value", "source", "estimate", "note", "calibrated"}
            if extra:
                raise InputError(f"{p.name}: [{section}] {key}: unknown field(s) "
                                 f"{', '.join(sorted(extra))}")
            entries[name] = Entry(float(v), src, bool(item.get("estimate", False)),
                                  str(item.get("note", "")), str(item.get("calibrated", "")))
    return meta, entries


_LINE_KEY = re.compile(r"^(\s*)([A-Za-z0-9_]+)(\s*=\s*\{)(.*)\}(\s*(#.*)?)$")
_VALUE = re.compile(r"(\bvalue\s*=\s*)([-+0-9.eE_]+|inf|nan)")


def override_parameter_text(text: str, values: dict[str, float], *,
                            calibrated: str | None = None,
                            meta_name: str | None = None) -> str:
    """A parameter file's text with some values replaced, everything else (sources, comments,
    layout) kept: ``values`` maps "section.key" to the new value [SI unit of the key]. With
    ``calibrated``, each replaced entry gains ``calibrated = "<calibrated>"`` beside its
    source (the original source stays: it states where the value range came from); with
    ``meta_name`` the [meta] name is replaced. Every key must exist in the text, on one line
    (the bundled files' layout); a missing one is an :class:`InputError` naming it."""
    lines = text.splitlines()
    section = ""
    todo = dict(values)
    for i, line in enumerate(lines):
        stripped = line.strip()
        if stripped.startswith("[") and stripped.endswith("]"):
            section = stripped[1:-1].strip()
            continue
        if section == "meta" and meta_name is not None and stripped.startswith("name"):
            lines[i] = f'name = "{meta_name}"'
            continue
        mt = _LINE_KEY.match(line)
        if not mt:
            continue
        dotted = f"{section}.{mt.group(2)}"
        if dotted not in todo:
            continue
        v = float(todo.pop(dotted))
        if not math.isfinite(v):
            raise InputError(f"{dotted}: value {v!r} is not finite")
        body = mt.group(4)
        if not _VALUE.search(body):
            raise InputError(f"{dotted}: no 'value = ...' on its line")
        new = repr(v)
        body = _VALUE.sub(lambda g, new=new: g.group(1) + new, body, count=1)
        if calibrated is not None:
            body = re.sub(r',\s*calibrated\s*=\s*"[^"]*"', "", body)
            body = body.rstrip() + f', calibrated = "{calibrated}" '
        lines[i] = f"{mt.group(1)}{mt.group(2)}{mt.group(3)}{body}}}{mt.group(5) or ''}"
    if todo:
        raise InputError(f"parameter file: no entry {', '.join(sorted(todo))} (expected "
                         "'section.key' of an existing one-line entry)")
    return "\n".join(lines) + "\n"


def _check_value(name: str, v: float, allow_zero: frozenset[str]) -> None:
    if name.endswith("angle_rad"):
        ok, rng = 0.0 < v < 1.4, "(0, 1.4) rad"
    elif name.endswith("ratio"):
        ok, rng = 0.0 < v <= 1.0, "(0, 1]"
    elif name in allow_zero or _zero_ok(name):
        ok, rng = v >= 0.0, "[0, inf)"
    else:
        ok, rng = v > 0.0, "(0, inf)"
    if not ok:
        raise InputError(f"{name}: {v:g} is outside the allowed range {rng}")


def _zero_ok(name: str) -> bool:
    """Entries that may be zero: dampings, clearances, preloads, offsets, progressive terms."""
    return any(w in name for w in ("damping", "clearance", "preload", "offset"))


#: keys of older parameter files and what took their place (named in the error message)
_REPLACED = {
    "primary_stops_longitudinal_clearance_m":
        "the [axlebox_guide] section (clearance_m, stiffness_N_per_m, damping_Ns_per_m, "
        "smoothing_m): since issue 8 the Y25's longitudinal guidance by the Lenoir pusher, "
        "see the bundled sgnss_y25.toml",
}


def _build(cls, path: Path, allow_zero: frozenset[str]):
    meta, entries = read_parameter_file(path)
    names = [f.name for f in dataclasses.fields(cls) if f.init and f.name not in
             ("name", "sources", "estimates", "path")]
    missing = [n for n in names if n not in entries]
    unknown = [n for n in entries if n not in names]
    if missing:
        raise InputError(f"{path.name}: missing parameter(s) {', '.join(missing)}")
    if unknown:
        raise InputError(f"{path.name}: unknown parameter(s) {', '.join(unknown)}; valid: "
                         f"{', '.join(names)}")
    for n in names:
        _check_value(n, entries[n].value, allow_zero)
    return cls(
        name=meta.get("name", path.stem),
        path=str(path),
        sources={n: entries[n].source for n in names},
        estimates=frozenset(n for n in names if entries[n].estimate),
        **{n: entries[n].value for n in names},
    )


def _data_path(name_or_path: str, default_dir_file: str) -> Path:
    p = Path(name_or_path)
    if p.suffix == ".toml" or p.exists():
        return p
    return Path(str(resources.files("railwear") / "data" / f"{name_or_path}.toml"))


#: entries every vehicle file must have (the bodies, the bogie geometry and the contact)
VEHICLE_CORE = (
    "carbody_mass_kg", "carbody_roll_inertia_kgm2", "carbody_pitch_inertia_kgm2",
    "carbody_yaw_inertia_kgm2", "carbody_cog_height_m",
    "bogie_frame_mass_kg", "bogie_frame_roll_inertia_kgm2", "bogie_frame_pitch_inertia_kgm2",
    "bogie_frame_yaw_inertia_kgm2", "bogie_frame_cog_height_m",
    "wheelset_mass_kg", "wheelset_roll_inertia_kgm2", "wheelset_spin_inertia_kgm2",
    "wheelset_yaw_inertia_kgm2", "wheelset_wheel_diameter_m", "wheelset_flange_back_distance_m",
    "geometry_pivot_distance_m", "geometry_wheelbase_m",
    "contact_friction_coefficient_ratio", "contact_poisson_ratio", "contact_damping_Ns_per_m",
)
AXLEBOX_CORE = ("axlebox_mass_kg", "axlebox_roll_inertia_kgm2", "axlebox_pitch_inertia_kgm2",
                "axlebox_yaw_inertia_kgm2")


@dataclass(frozen=True, eq=False)
class VehicleParameters:
    """A vehicle parameter set: cited entries and the structure that assembles them.

    ``entries`` maps ``section_key`` (``[section] key`` of the file) to its
    :class:`Entry`; every entry is also an attribute (``v.carbody_mass_kg``). ``structure`` is
    the file's ``[structure]`` with its ``[[element]]`` list (``railwear.vehicle.assembly``).
    Every file has the :data:`VEHICLE_CORE` entries (and :data:`AXLEBOX_CORE` when its
    structure has axlebox bodies); what else it holds is what its elements name. Load with
    :func:`load_vehicle`; :meth:`model` assembles it.
    """

    entries: dict[str, Entry]
    structure: dict[str, Any]
    name: str = ""
    path: str = ""

    def __getattr__(self, item: str) -> float:
        if item.startswith("_"):
            raise AttributeError(item)
        entries = self.__dict__.get("entries", {})
        if item in entries:
            return entries[item].value
        raise AttributeError(f"vehicle {self.__dict__.get('name', '')!r} has no parameter "
                             f"{item!r}")

    @property
    def sources(self) -> dict[str, str]:
        return {k: e.source for k, e in self.entries.items()}

    @property
    def estimates(self) -> frozenset[str]:
        return frozenset(k for k, e in self.entries.items() if e.estimate)

    @property
    def n_bogies(self) -> int:
        return int(self.structure.get("bogies", 2))

    @property
    def n_wheelsets(self) -> int:
        return self.n_bogies * int(self.structure.get("wheelsets_per_bogie", 2))

    @property
    def has_axleboxes(self) -> bool:
        return bool(self.structure.get("axleboxes", False))

    def model(self):
        """The assembled :class:`~railwear.vehicle.assembly.VehicleModel` (cached)."""
        cached = self.__dict__.get("_model")
        if cached is None:
            from railwear.vehicle.assembly import assemble

            cached = assemble(self)
            object.__setattr__(self, "_model", cached)
        return cached

    # ---------------------------------------------------------------- derived (not typed in)
    @property
    def axlebox_mass_total_kg(self) -> float:
        return 2 * self.n_wheelsets * self.entries["axlebox_mass_kg"].value \
            if self.has_axleboxes else 0.0

    @property
    def total_mass_kg(self) -> float:
        """M = m_c + n_b m_b + n_ab m_a + n_w m_w [kg] (carbody, frames, axleboxes, wheelsets)."""
        return (self.carbody_mass_kg + self.n_bogies * self.bogie_frame_mass_kg
                + self.axlebox_mass_total_kg + self.n_wheelsets * self.wheelset_mass_kg)

    @property
    def static_axle_load_N(self) -> float:
        """P0 = M g / n_w [N]: the wheelsets share the weight equally (body CoG centred)."""
        return self.total_mass_kg * G_ACCEL / self.n_wheelsets

    @property
    def static_wheel_load_N(self) -> float:
        """Q0 = P0 / 2 [N] on straight level track."""
        return 0.5 * self.static_axle_load_N

    def sum_y_limit_N(self, alpha: float = 1.0) -> float:
        """Track-shifting-force limit alpha (10 kN + P0/3) [N] (EN 14363; study eq. 13, alpha = 1;
        alpha = 0.85 for freight wagons in EN 14363, vehicle-facts.md §4)."""
        return alpha * (10.0e3 + self.static_axle_load_N / 3.0)

    @property
    def wheel_radius_m(self) -> float:
        """r0 = D / 2 [m]."""
        return 0.5 * self.wheelset_wheel_diameter_m

    @property
    def half_pivot_distance_m(self) -> float:
        """a* [m] (study notation)."""
        return 0.5 * self.geometry_pivot_distance_m

    @property
    def half_wheelbase_m(self) -> float:
        """a+ [m] (study notation)."""
        return 0.5 * self.geometry_wheelbase_m

    @property
    def sprung_load_per_axlebox_N(self) -> float:
        """Static load on the primary suspension of one axlebox (wheelset end),
        (m_c + n_b m_b) g / (2 n_w) [N]."""
        return ((self.carbody_mass_kg + self.n_bogies * self.bogie_frame_mass_kg) * G_ACCEL
                / (2 * self.n_wheelsets))

    @property
    def mass_height_kgm(self) -> float:
        """sum m_i h_i [kg m] of the bodies at rest (quasi-static load transfer)."""
        r0 = self.wheel_radius_m
        return (self.carbody_mass_kg * self.carbody_cog_height_m
                + self.n_bogies * self.bogie_frame_mass_kg * self.bogie_frame_cog_height_m
                + (self.axlebox_mass_total_kg + self.n_wheelsets * self.wheelset_mass_kg) * r0)


def _vehicle_from_file(path: Path) -> VehicleParameters:
    meta, entries, structure = _read_vehicle_file(path)
    missing = [n for n in VEHICLE_CORE if n not in entries]
    if structure.get("axleboxes", False):
        missing += [n for n in AXLEBOX_CORE if n not in entries]
    if missing:
        hints = [f"{old} was replaced by {new}" for old, new in _REPLACED.items()
                 if old in entries]
        raise InputError(f"{path.name}: missing parameter(s) {', '.join(missing)}"
                         + (f" ({'; '.join(hints)})" if hints else ""))
    for n, en in entries.items():
        _check_value(n, en.value, frozenset())
    v = VehicleParameters(entries=entries, structure=structure,
                          name=meta.get("name", path.stem), path=str(path))
    if any(old in entries for old in _REPLACED):
        old = next(o for o in _REPLACED if o in entries)
        raise InputError(f"{path.name}: {old} was replaced by {_REPLACED[old]}")
    v.model()  # validates the structure (names, types, references, unused entries)
    return v


def _read_vehicle_file(path: Path):
    """(meta, entries, structure) of a vehicle file: the parameter entries as
    :func:`read_parameter_file`, ``[structure]`` and the ``[[element]]`` list apart."""
    raw = _load_toml(path)
    structure = raw.get("structure", {})
    if not isinstance(structure, dict):
        raise InputError(f"{path.name}: [structure] must be a table")
    structure = dict(structure)
    structure["element"] = raw.get("element", [])
    meta, entries = read_parameter_file(path, skip=("structure", "element"))
    return meta, entries, structure


@dataclass(frozen=True)
class TrackParameters:
    """Co-moving flexible track (per wheelset): fastener, ballast, sleeper, rail (SI units).

    Load with :func:`load_track`. Field naming and ``sources``/``estimates`` as for
    :class:`VehicleParameters`.
    """

    fastener_lateral_stiffness_N_per_m: float
    fastener_vertical_stiffness_N_per_m: float
    fastener_lateral_damping_Ns_per_m: float
    fastener_vertical_damping_Ns_per_m: float
    ballast_lateral_stiffness_N_per_m: float
    ballast_vertical_stiffness_N_per_m: float
    ballast_lateral_damping_Ns_per_m: float
    ballast_vertical_damping_Ns_per_m: float
    sleeper_mass_kg: float
    sleeper_spacing_m: float
    sleeper_roll_inertia_kgm2: float
    rail_mass_per_length_kg_per_m: float
    rail_vertical_bending_stiffness_Nm2: float
    rail_lateral_bending_stiffness_Nm2: float
    name: str = ""
    path: str = ""
    sources: dict[str, str] = field(default_factory=dict, compare=False, hash=False, repr=False)
    estimates: frozenset[str] = field(default_factory=frozenset, compare=False, repr=False)

    def support_stiffness_per_seat_N_per_m(self, direction: str) -> float:
        """Fastener and ballast in series per rail seat [N/m]: 1 / (1/k_f + 1/k_b)."""
        kf, kb = self._pair(direction)
        return 1.0 / (1.0 / kf + 1.0 / kb)

    def _pair(self, direction: str) -> tuple[float, float]:
        if direction == "vertical":
            return self.fastener_vertical_stiffness_N_per_m, self.ballast_vertical_stiffness_N_per_m
        if direction == "lateral":
            return self.fastener_lateral_stiffness_N_per_m, self.ballast_lateral_stiffness_N_per_m
        raise InputError(f"direction: {direction!r} is not one of 'vertical', 'lateral'")

    def effective_rail_mass_kg(self, direction: str) -> float:
        """Co-moving rail mass per wheel [kg], an estimate from beam-on-elastic-foundation theory.

        The rail (mass m' [kg/m], bending stiffness EI [N m^2]) on a smeared support of modulus
        k' = k_series / spacing [N/m^2] deflects under a point load as
        w(x) = w0 e^(-beta|x|) (cos beta x + sin beta x), beta = (k' / (4 EI))^(1/4) [1/m]
        (Winkler beam, Hetenyi). The kinetic energy of that shape moving with the static
        deflection's amplitude is that of a mass m' int (w/w0)^2 dx = 1.5 m' / beta, which is
        taken as the co-moving rail mass (docs/vehicle-track.md). Vertical and lateral use
        their own EI and support stiffness.
        """
        ei = (self.rail_vertical_bending_stiffness_Nm2 if direction == "vertical"
              else self.rail_lateral_bending_stiffness_Nm2)
        kprime = self.support_stiffness_per_seat_N_per_m(direction) / self.sleeper_spacing_m
        beta = (kprime / (4.0 * ei)) ** 0.25
        return 1.5 * self.rail_mass_per_length_kg_per_m / beta

    def rail_static_stiffness_N_per_m(self, direction: str) -> float:
        """Point-load stiffness of the continuously supported rail, 2 k' / beta [N/m] (Winkler:
        w0 = P beta / (2 k')); compare with the per-seat series stiffness used in the co-moving
        model (docs/vehicle-track.md)."""
        ei = (self.rail_vertical_bending_stiffness_Nm2 if direction == "vertical"
              else self.rail_lateral_bending_stiffness_Nm2)
        kprime = self.support_stiffness_per_seat_N_per_m(direction) / self.sleeper_spacing_m
        beta = (kprime / (4.0 * ei)) ** 0.25
        return 2.0 * kprime / beta


_TRACK_ZERO_OK = frozenset()



def load_vehicle(name_or_path: str = "sgnss_y25") -> VehicleParameters:
    """Load a vehicle parameter set: a bundled name (:data:`BUNDLED_VEHICLES`) or a TOML path."""
    p = _data_path(name_or_path, "vehicle")
    if not p.exists() and Path(name_or_path).suffix != ".toml":
        raise InputError(f"vehicle: {name_or_path!r} is neither a bundled vehicle "
                         f"({', '.join(BUNDLED_VEHICLES)}) nor a TOML file")
    return _vehicle_from_file(p)


def load_track(name_or_path: str = "track_flexible") -> TrackParameters:
    """Load a flexible-track parameter set: bundled "track_flexible" (study Table 1) or a path."""
    return _build(TrackParameters, _data_path(name_or_path, "track"), _TRACK_ZERO_OK)


def describe(params: VehicleParameters | TrackParameters) -> list[dict[str, Any]]:
    """Rows (field, value, source, estimate) for reports and docs."""
    rows = []
    if isinstance(params, VehicleParameters):
        return [{"field": k, "value": e.value, "source": e.source, "estimate": e.estimate}
                for k, e in params.entries.items()]
    for f in dataclasses.fields(params):
        if f.name in ("name", "path", "sources", "estimates"):
            continue
        rows.append({"field": f.name, "value": getattr(params, f.name),
                     "source": params.sources.get(f.name, ""),
                     "estimate": f.name in params.estimates})
    return rows
