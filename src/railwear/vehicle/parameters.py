"""Vehicle parameter sets: cited TOML data files -> validated vehicle objects (the reader and the
entry format are ``railwear.parameter_files``; the flexible track's set is
``railwear.track.parameters``, re-exported here).

The file format (an entry per value, its SI unit in the key, its source beside it) is that of
``railwear.parameter_files``; a vehicle file adds its ``[structure]`` (``railwear.vehicle.
assembly``). The loader rejects a missing, unknown, non-numeric or out-of-range entry with an
:class:`~railwear.errors.InputError` naming it, and keeps every entry's source and estimate flag.

Derived quantities are computed from the masses, never typed in: the static axle load
P0 = M g / 4 and the EN 14363 / study eq. 13 lateral-force limit 10 kN + P0/3 ([EN14363]:
(sum Y)_2m <= alpha (10 + P0/3) kN, P0 in kN; the study uses alpha = 1 and quotes 74.9 kN).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from railwear.conventions import BUNDLED_VEHICLES, G_ACCEL
from railwear.errors import InputError
from railwear.parameter_files import (  # noqa: F401 (Entry, read_parameter_file re-exported)
    UNIT_SUFFIXES,
    Entry,
    build_dataclass,
    check_value,
    data_path,
    load_toml,
    override_parameter_text,
    parameter_entries,
    read_parameter_file,
)
from railwear.track.parameters import TrackParameters, load_track  # noqa: F401 (re-exported)

__all__ = [
    "parameter_entries",
    "resolved_vehicle_toml",
    "vehicle_file_chain",
    "TrackParameters",
    "VehicleParameters",
    "load_track",
    "load_vehicle",
    "override_parameter_text",
    "read_parameter_file",
]

#: keys of older parameter files and what took their place (named in the error message)
_REPLACED = {
    "primary_stops_longitudinal_clearance_m":
        "the [axlebox_guide] section (clearance_m, stiffness_N_per_m, damping_Ns_per_m, "
        "smoothing_m): since issue 8 the Y25's longitudinal guidance by the Lenoir pusher, "
        "see the bundled sgnss_y25.toml",
}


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
        alpha = 0.85 for freight wagons in EN 14363 [EN14363])."""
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
        check_value(n, en.value, frozenset())
    v = VehicleParameters(entries=entries, structure=structure,
                          name=meta.get("name", path.stem), path=str(path))
    if any(old in entries for old in _REPLACED):
        old = next(o for o in _REPLACED if o in entries)
        raise InputError(f"{path.name}: {old} was replaced by {_REPLACED[old]}")
    v.model()  # validates the structure (names, types, references, unused entries)
    return v


def _read_vehicle_file(path: Path):
    """(meta, entries, structure) of a vehicle file: the parameter entries as
    :func:`read_parameter_file`, ``[structure]`` and the ``[[element]]`` list apart; a file
    that ``extends`` another is merged over it first (:func:`resolved_vehicle_toml`)."""
    raw, _chain = resolved_vehicle_toml(path)
    structure = raw.get("structure", {})
    structure = dict(structure)
    structure["element"] = raw.get("element", [])
    meta, entries = parameter_entries(raw, path, skip=("structure", "element"))
    return meta, entries, structure


#: how many files a vehicle's ``extends`` chain may have (the file itself included)
MAX_EXTENDS_DEPTH = 5


def vehicle_file_chain(path: str | Path) -> list[Path]:
    """The files a vehicle file is made of: itself, then the file it ``extends``, and so on
    (what its numbers depend on: a case's identity hashes them all)."""
    return resolved_vehicle_toml(Path(path))[1]


def resolved_vehicle_toml(path: Path, _seen: tuple[Path, ...] = ()
                          ) -> tuple[dict[str, Any], list[Path]]:
    """A vehicle file's TOML with its base merged in, and the chain of files read.

    ``[meta] extends = "<vehicle>"`` (a bundled name, or a path relative to the file) makes
    the file a set of changes to another vehicle (issue 22 item 4):

    - ``[meta] remove = ["section", "section.key", ...]`` drops sections or entries of the base;
    - every ``[section]`` entry of the file replaces or adds to the base's (by key), every
      ``[structure]`` key likewise;
    - an ``[[element]]`` with a base element's ``name`` replaces it in place; ``remove = true``
      drops it; a new name is added at the end, or before the element named by ``before``
      (order matters: elements are evaluated in table order, docs/vehicle-track.md 12);
    - ``[meta]`` is the file's own (its ``name`` and ``description``).

    A missing base, a cycle, more than :data:`MAX_EXTENDS_DEPTH` files, or a removal or
    ``before`` that names nothing of the base is an InputError naming the file."""
    path = Path(path)
    raw = load_toml(path)
    structure = raw.get("structure", {})
    if not isinstance(structure, dict):
        raise InputError(f"{path.name}: [structure] must be a table")
    meta = raw.get("meta", {})
    if not isinstance(meta, dict):
        raise InputError(f"{path.name}: [meta] must be a table")
    base_name = meta.get("extends")
    if base_name is None:
        if "remove" in meta:
            raise InputError(f"{path.name}: [meta] remove needs extends (a base to remove from)")
        return raw, [path]
    if not isinstance(base_name, str) or not base_name.strip():
        raise InputError(f"{path.name}: [meta] extends: expected a vehicle name or file, got "
                         f"{base_name!r}")
    base = _base_path(base_name, path)
    seen = _seen + (path.resolve(),)
    if base.resolve() in seen:
        raise InputError(f"{path.name}: [meta] extends {base_name!r}: a cycle of extends")
    if len(seen) >= MAX_EXTENDS_DEPTH:
        raise InputError(f"{path.name}: [meta] extends: more than {MAX_EXTENDS_DEPTH} files "
                         "in the chain")
    base_raw, chain = resolved_vehicle_toml(base, seen)
    return _merged(base_raw, raw, path), [path] + chain


def _base_path(name: str, path: Path) -> Path:
    """The file a vehicle ``extends``: a bundled vehicle or a path relative to ``path``."""
    if name in BUNDLED_VEHICLES:
        return data_path(name, "vehicle")
    cand = Path(name)
    if not cand.is_absolute():
        cand = path.parent / cand
    if not cand.exists():
        raise InputError(f"{path.name}: [meta] extends {name!r}: neither a bundled vehicle "
                         f"({', '.join(BUNDLED_VEHICLES)}) nor an existing file")
    return cand


def _merged(base: dict[str, Any], raw: dict[str, Any], path: Path) -> dict[str, Any]:
    """``raw`` merged over ``base`` (:func:`resolved_vehicle_toml`)."""
    out = {k: (dict(v) if isinstance(v, dict) else v) for k, v in base.items()}
    meta = dict(raw.get("meta", {}))
    remove = meta.pop("remove", [])
    meta.pop("extends", None)
    if not isinstance(remove, list) or not all(isinstance(r, str) for r in remove):
        raise InputError(f"{path.name}: [meta] remove: expected a list of \"section\" or "
                         f"\"section.key\" names, got {remove!r}")
    for item in remove:
        section, _, key = item.partition(".")
        table = out.get(section)
        if section in ("meta", "structure", "element") or not isinstance(table, dict) or (
                key and key not in table):
            raise InputError(f"{path.name}: [meta] remove {item!r}: the base has no such "
                             "parameter section or entry")
        if key:
            del table[key]
        else:
            del out[section]
    out["meta"] = meta
    for section, table in raw.items():
        if section in ("meta", "element"):
            continue
        if isinstance(table, dict) and isinstance(out.get(section), dict):
            out[section] = {**out[section], **table}
        else:
            out[section] = table
    out["element"] = _merged_elements(list(base.get("element", [])),
                                      raw.get("element", []), path)
    return out


def _merged_elements(base: list, changes: Any, path: Path) -> list:
    """The base's ``[[element]]`` list with the file's changes (:func:`resolved_vehicle_toml`)."""
    if not isinstance(changes, list):
        raise InputError(f"{path.name}: element must be an array of [[element]] tables")
    elements = list(base)
    for k, el in enumerate(changes):
        if not isinstance(el, dict) or not isinstance(el.get("name"), str):
            raise InputError(f"{path.name}: element[{k}]: a named [[element]] table is needed "
                             "to change a base")
        names = [e.get("name") for e in elements]
        el = dict(el)
        drop = el.pop("remove", False)
        before = el.pop("before", None)
        if drop is not False and drop is not True:
            raise InputError(f"{path.name}: element {el['name']!r}: remove must be true or "
                             "false")
        if el["name"] in names:
            i = names.index(el["name"])
            if drop:
                del elements[i]
            else:
                elements[i] = el
            continue
        if drop:
            raise InputError(f"{path.name}: element {el['name']!r}: remove = true, but the base "
                             "has no element of that name")
        if before is None:
            elements.append(el)
        elif before in names:
            elements.insert(names.index(before), el)
        else:
            raise InputError(f"{path.name}: element {el['name']!r}: before = {before!r} names "
                             "no element of the base")
    return elements


def load_vehicle(name_or_path: str = "sgnss_y25") -> VehicleParameters:
    """Load a vehicle parameter set: a bundled name (:data:`BUNDLED_VEHICLES`) or a TOML path."""
    p = data_path(name_or_path, "vehicle")
    if not p.exists() and Path(name_or_path).suffix != ".toml":
        raise InputError(f"vehicle: {name_or_path!r} is neither a bundled vehicle "
                         f"({', '.join(BUNDLED_VEHICLES)}) nor a TOML file")
    return _vehicle_from_file(p)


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
