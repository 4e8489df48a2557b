"""Loaders for measured and tabulated wheel/rail profiles.

Every loader returns a :class:`~railwear.profiles.base.WheelProfile` or
:class:`~railwear.profiles.base.RailProfile` in side-local SI coordinates (docs/nomenclature.md,
``railwear.profiles.base``): wheel (s, f), s = 0 at the taping line, negative toward the flange,
f positive = larger radius; rail (u, h) in the rail's own (un-inclined) axes, u negative toward
the gauge side, h positive up. The shape and size checks are those of the profile classes;
here every error is prefixed with the file it comes from (and the line where there is one).

Formats
-------
**SIMPACK profile files** ``.prw`` (wheel) / ``.prr`` (rail) ([CONTACT]; docs/references.md): blocks
``header.begin ... header.end`` (keys ``version``, ``type`` = 0 rail / 1 wheel) and
``spline.begin ... spline.end`` with processing keys and a ``point.begin ... point.end`` block
of "y z [weight]" lines; ``!`` starts a comment. Keys used (all optional):

* ``units.len.f`` = l[User]/l[m] (1000: the file is in mm; default 1), ``units.ang.f`` =
  a[User]/a[rad] (default 1);
* ``shift.y``, ``shift.z`` (file length unit), ``rotate`` (file angle unit),
  ``bound.y.min/max``, ``bound.z.min/max`` (active only when min < max), ``point.dist.min``,
  ``mirror.y``, ``mirror.z`` (1: y -> -y, z -> -z), ``inversion`` (1: reverse the point order).

They are applied in the order SIMPACK numbers them in its file comments: minimum point
distance, shift (y += shift.y, z += shift.z), rotation about x (y' = y cos a - z sin a,
z' = y sin a + z cos a: a right-hand rotation about x in the file's y-z axes; **assumed**, both
reference files have rotate = 0), bounds, mirror, inversion, then units. In SIMPACK the point
order orients the curve; railwear knows the material side from the kind, so a result listed
with y decreasing (as MBench_S1002_v3 after mirror.y and inversion) is simply reversed; a
result that is not monotone in y is an error. ``approx.smooth`` (SIMPACK's smoothing spline)
is not applied: the profile classes interpolate the points.
After processing, SIMPACK axes are z **down**: a wheel maps to (s, f) = (y, z) (larger radius =
further down) and a rail to (u, h) = (y, -z). The Manchester benchmark wheel
``MBench_S1002_v3.prw`` lists y from +70 (flange back) to -60 with ``mirror.y = 1`` and
``inversion = 1``, so s = -y_file and f = F(S) of the S1002 definition.

**Two-column text/CSV** (:func:`load_two_column`): one "y z" pair per line, separated by
whitespace, commas or semicolons (extra columns ignored); lines starting with ``#``, ``!``,
``%`` or ``//`` are comments, non-numeric lines before the first data line are a header.
The unit ('mm' or 'm') must be given. By default the columns are taken to be railwear's own
side-local coordinates, y -> s (wheel) or u (rail), z -> f (wheel, + = larger radius) or h
(rail, + = up); ``mirror_y``/``mirror_z`` flip an axis and ``y_offset``/``z_offset`` (file
units, added after mirroring) move the origin. A file listed with y decreasing is reversed.

EN 15302 reference profiles (shared/reference/en15302; the orientation worked out from the
data and checked in tests/profiles/test_loaders.py):

* ``RUIC519A/B/H/I.dat`` wheels: y = S already (-70 at the flange back, 0 at the taping line,
  increasing toward the field side), z = -F (z up = smaller radius):
  ``load_two_column(p, "wheel", "mm", mirror_z=True)``.
* ``SUIC519A.dat`` rail: y lateral with the gauge side negative, z up, origin at a surface point
  (z(0) = 0, crown 0.49 mm higher at y = 14.33 mm): the profile is given **inclined 1:20**, in
  track axes; it is the 60E1 head at 1:20 (a fit of angle and offset to the 60E1 arcs gives
  1:19.98 and 2 um residuals): ``load_two_column(p, "rail", "mm", rail_inclination=20)``.

Rails given already inclined (``rail_inclination=N`` for 1:N): the points are rotated back
about the highest point of the inclined profile by atan(1/N) (u' = u cos t + h sin t,
h' = -u sin t + h cos t: the inclined top lies on the field side of the axis) and then moved
so that the rail axis is at u = 0 with h = 0 there (:func:`uncant_rail_points`). The axis is
found, by default (``rail_axis="symmetry"``), as the line of best symmetry of the upright head,
or (``rail_axis="top"``) as its highest point. For MBench_UIC60_v3 at 1:40 both give the axis
7.50 mm gauge-side of the inclined top (7.49 mm by circle fits to [MBench-Contact]) and a head
symmetric to 0.01 um; for the tabulated SUIC519A the flat crown's top is 0.13 mm off the
symmetry axis.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.optimize import minimize_scalar

from railwear.errors import InputError, require_choice, require_range
from railwear.profiles.base import RailProfile, WheelProfile, spline_top
from railwear.profiles.smoothing import ProfileSmoothing, measured_smoothing

__all__ = ["load_simpack", "load_two_column", "load_profile", "uncant_rail_points"]

_KINDS = ("wheel", "rail")
_UNITS = {"mm": 1e-3, "m": 1.0}
_COMMENT_PREFIXES = ("#", "!", "%", "//")
_SPLIT = re.compile(r"[,;\s]+")


# ----------------------------------------------------------------------------------------------
# helpers


def _read_text(path: Path) -> str:
    if not path.exists():
        raise InputError(f"{path}: profile file not found")
    if path.is_dir():
        raise InputError(f"{path}: is a directory, not a profile file")
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise InputError(f"{path}: cannot read the profile file ({exc.strerror})") from None
    if not text.strip():
        raise InputError(f"{path}: the profile file is empty")
    if "\x00" in text or text.count("\ufffd") > max(3, len(text) // 100):
        raise InputError(f"{path}: not a text profile file (binary content)")
    return text


def _strip_comment(line: str) -> str:
    """Drop a ``!`` comment, ignoring ``!`` inside single-quoted strings."""
    quoted = False
    for i, ch in enumerate(line):
        if ch == "'":
            quoted = not quoted
        elif ch == "!" and not quoted:
            return line[:i]
    return line


def _numbers(fields: list[str]) -> list[float] | None:
    try:
        return [float(f) for f in fields]
    except ValueError:
        return None


def _symmetry_axis(u: np.ndarray, h: np.ndarray, u_top: float) -> float:
    """Lateral position [m] about which h(u) is most nearly symmetric, near ``u_top``.

    Minimises the mean square of h(c + q) - h(c - q) over q in [0, Q] (Q: the half-width
    available on both sides of the top, less 0.2 mm) for c within +-3 mm of the top. The
    steep shoulders make this well conditioned, unlike the highest point of a flat R300
    crown, which micrometre noise in a tabulated file moves by a tenth of a millimetre.
    """
    spline = CubicSpline(u, h)
    q_max = min(u_top - u[0], u[-1] - u_top) - 0.2e-3
    if q_max < 5e-3:
        return u_top
    q = np.linspace(0.0, q_max, 1201)

    def asym(c: float) -> float:
        lo = np.clip(c - q, u[0], u[-1])
        hi = np.clip(c + q, u[0], u[-1])
        return float(np.mean((spline(hi) - spline(lo)) ** 2))

    res = minimize_scalar(asym, bounds=(u_top - 3e-3, u_top + 3e-3), method="bounded",
                          options={"xatol": 1e-10})
    return float(res.x)


def uncant_rail_points(
    u: np.ndarray, h: np.ndarray, inclination: float, axis: str = "symmetry"
) -> tuple[np.ndarray, np.ndarray, float]:
    """Rotate an inclined rail head (u, h) [m] back to upright by t = atan(1/inclination).

    Rotation about the highest point of the inclined profile (u' = u cos t + h sin t,
    h' = -u sin t + h cos t; u negative = gauge side, h up: the inclined top lies field-side of
    the axis), then a shift that puts the rail axis at u = 0 and the surface there at h = 0.
    The axis is, with ``axis="symmetry"`` (default), the line about which the upright head is
    most nearly symmetric (:func:`_symmetry_axis`), or with ``axis="top"`` the highest point of
    the upright profile (the same for a new symmetric rail; the top of a flat crown is
    ill-conditioned for noisy tabulated points). Returns (u, h, shift), ``shift`` [m] the
    position of the axis relative to the inclined top along the upright u axis (60E1 at 1:40:
    -300 mm * sin(atan(1/40)) = -7.50 mm). If the rotated points are not single-valued in u
    they are returned unshifted (shift NaN) for the profile class to reject.
    """
    require_choice("rail_axis", axis, ("symmetry", "top"))
    t = math.atan(1.0 / inclination)
    if np.all(np.diff(u) > 0.0):
        u_top, h_top = spline_top(u, h)
    else:
        i = int(np.argmax(h))
        u_top, h_top = float(u[i]), float(h[i])
    du, dh = u - u_top, h - h_top
    ur = du * math.cos(t) + dh * math.sin(t)
    hr = -du * math.sin(t) + dh * math.cos(t)
    if not np.all(np.diff(ur) > 0.0):
        return ur, hr, math.nan
    u0, _h0 = spline_top(ur, hr)
    if axis == "symmetry":
        u0 = _symmetry_axis(ur, hr, u0)
    h0 = float(CubicSpline(ur, hr)(u0))
    return ur - u0, hr - h0, u0


def _screen_outliers(path: Path, x_m: np.ndarray, z_m: np.ndarray, policy: str,
                     source: str) -> tuple[np.ndarray, str]:
    """Spikes and kinks of a measured profile (railwear.profiles.sanity): refused with their
    positions, smoothed, or accepted, as ``policy`` says."""
    from railwear.profiles.sanity import (
        OUTLIER_POLICIES,
        profile_outliers,
        smooth_outliers,
    )

    require_choice("profile_outliers", policy, OUTLIER_POLICIES)
    if x_m.size < 5 or not np.all(np.diff(x_m) > 0.0):
        return z_m, source  # the profile class reports what is wrong with the points
    found = profile_outliers(x_m, z_m)
    if not found:
        return z_m, source
    listed = "; ".join(o.describe() for o in found[:5]) + (
        f"; and {len(found) - 5} more" if len(found) > 5 else "")
    if policy == "refuse":
        raise InputError(f"{len(found)} point(s) no wheel or rail surface can have: {listed}. "
                         "Fix the file, or load it with --profile-outliers smooth (spikes "
                         "replaced by the fit of their neighbours) or accept (points used as "
                         "they are; profile_outliers in a scenario or study file)")
    if policy == "smooth":
        z_m = smooth_outliers(x_m, z_m, found)
        return z_m, source + f"; {len(found)} outlier(s) smoothed ({listed})"
    return z_m, source + f"; {len(found)} outlier(s) accepted ({listed})"


def _smoothing(x_m: np.ndarray, z_m: np.ndarray) -> ProfileSmoothing | None:
    """The measured points' smoothing (railwear.profiles.smoothing), or None for a computed
    profile and where the points are not a valid abscissa yet (the profile class then says
    what is wrong)."""
    if x_m.size < 5 or not np.all(np.isfinite(x_m)) or not np.all(np.isfinite(z_m)) or not np.all(
            np.diff(x_m) > 0.0):
        return None
    return measured_smoothing(x_m, z_m)


def _with(source: str, sm: ProfileSmoothing | None) -> str:
    return source if sm is None else f"{source}; {sm.describe()}"


#: No coordinate of a wheel or rail profile lies this far from its origin [m], even in a wrong
#: unit (a mm file read as metres spans 0.13 km, which the profile classes report as a unit
#: error): a larger one is a damaged number, refused before any fit squares it.
MAX_COORDINATE_M = 1000.0


def _check_magnitudes(x_m: np.ndarray, z_m: np.ndarray) -> None:
    for name, a in (("y", x_m), ("z", z_m)):
        bad = np.flatnonzero(~(np.abs(a) <= MAX_COORDINATE_M))
        if bad.size:
            i = int(bad[0])
            raise InputError(f"point {i + 1}: {name} = {a[i]:.6g} m lies more than "
                             f"{MAX_COORDINATE_M:g} m from the profile's origin (a damaged "
                             "number)")


def _make_profile(
    path: Path, kind: str, x_m: np.ndarray, z_m: np.ndarray, name: str, source: str,
    rail_inclination: float | str | None, rail_axis: str = "symmetry",
    outliers: str = "refuse",
) -> WheelProfile | RailProfile:
    try:
        _check_magnitudes(x_m, z_m)
        if kind == "wheel":
            if rail_inclination is not None:
                raise InputError("rail_inclination applies to rail profiles only")
            z_m, source = _screen_outliers(path, x_m, z_m, outliers, source)
            sm = _smoothing(x_m, z_m)
            return WheelProfile(x_m, z_m, name=name, source=_with(source, sm), smoothing=sm)
        if rail_inclination is not None:
            if isinstance(rail_inclination, str):  # "1:40" as well as 40
                from railwear.conventions import parse_rail_inclination

                angle = parse_rail_inclination(rail_inclination)
                if angle == 0.0:
                    raise InputError("rail_inclination: the file is upright; omit the option")
                rail_inclination = 1.0 / math.tan(angle)
            n = require_range("rail_inclination (1:N)", rail_inclination, 5.0, 1000.0,
                              hint="e.g. 40 for 1:40, 20 for 1:20")
            if x_m.size >= 3:
                x_m, z_m, _shift = uncant_rail_points(x_m, z_m, n, rail_axis)
                source += f"; rotated back from 1:{n:g}, axis by {rail_axis}"
        z_m, source = _screen_outliers(path, x_m, z_m, outliers, source)
        sm = _smoothing(x_m, z_m)
        rail = RailProfile(x_m, z_m, name=name, source=_with(source, sm), smoothing=sm)
        from railwear.profiles.sanity import head_cant_rad

        object.__setattr__(rail, "head_cant_rad", head_cant_rad(rail.u, rail.h))
        return rail
    except InputError as exc:
        raise InputError(f"{path}: {exc}") from None


# ----------------------------------------------------------------------------------------------
# SIMPACK .prw / .prr


_BLOCK_BEGINS = ("header.begin", "spline.begin", "point.begin")
_BLOCK_ENDS = ("header.end", "spline.end", "point.end")


def _simpack_block_change(path: Path, lineno: int, low: str, block: str) -> str | None:
    """The block after a ``header/spline/point.begin`` or ``.end`` line (lower case ``low``)
    read inside ``block`` ("" outside any block), None for any other line. A point block
    opens inside a spline block only, and every ``.end`` closes the block it names."""
    if low in _BLOCK_BEGINS:
        if low == "point.begin" and block != "spline":
            raise InputError(f"{path}, line {lineno}: point.begin outside a spline block")
        return low.split(".")[0]
    if low in _BLOCK_ENDS:
        want = low.split(".")[0]
        if block != want:
            raise InputError(f"{path}, line {lineno}: {low} without a matching {want}.begin")
        return "spline" if want == "point" else ""
    return None


def _simpack_point(path: Path, lineno: int, line: str, raw: str) -> tuple[float, float]:
    """(y, z) of a "y z [weight]" line of the point block (the weight is not used)."""
    vals = _numbers(line.split())
    if vals is None or len(vals) not in (2, 3):
        raise InputError(
            f"{path}, line {lineno}: expected 'y z [weight]' numbers in the point block, "
            f"got {raw.strip()!r}"
        )
    if not (math.isfinite(vals[0]) and math.isfinite(vals[1])):
        raise InputError(f"{path}, line {lineno}: non-finite coordinate {raw.strip()!r}")
    return vals[0], vals[1]


def _simpack_key_value(path: Path, lineno: int, line: str, raw: str,
                       block: str) -> tuple[str, str]:
    """(key in lower case, value without its quotes) of a "key = value" line of the header or
    spline block."""
    if "=" not in line:
        raise InputError(
            f"{path}, line {lineno}: expected 'key = value' in the {block} block, "
            f"got {raw.strip()!r}"
        )
    key, value = (s.strip() for s in line.split("=", 1))
    return key.lower(), value.strip("'\"")


def _check_simpack_complete(path: Path, block: str, seen_points: bool,
                            points: list[tuple[float, float]]) -> None:
    """Every block closed, and a point block with at least one point."""
    if block:
        raise InputError(f"{path}: the file ends inside a {block} block ({block}.end missing)")
    if not seen_points:
        raise InputError(
            f"{path}: no point block (point.begin ... point.end inside spline.begin ... "
            "spline.end): not a SIMPACK profile file?"
        )
    if not points:
        raise InputError(f"{path}: the point block is empty")


def _parse_simpack(path: Path, text: str) -> tuple[dict[str, str], dict[str, str], np.ndarray]:
    """(header keys, spline keys, the point block's (y, z) as an (n, 2) array) of a SIMPACK
    profile file, ``!`` comments dropped; a malformed line is an error naming its number."""
    header: dict[str, str] = {}
    spline: dict[str, str] = {}
    points: list[tuple[float, float]] = []
    block = ""
    seen_points = False
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = _strip_comment(raw).strip()
        if not line:
            continue
        low = line.lower()
        new_block = _simpack_block_change(path, lineno, low, block)
        if new_block is not None:
            seen_points = seen_points or low == "point.begin"
            block = new_block
            continue
        if block == "point":
            points.append(_simpack_point(path, lineno, line, raw))
        elif block in ("header", "spline"):
            key, value = _simpack_key_value(path, lineno, line, raw, block)
            (header if block == "header" else spline)[key] = value
    _check_simpack_complete(path, block, seen_points, points)
    return header, spline, np.array(points, dtype=float)


def _key_float(path: Path, table: dict[str, str], key: str, default: float) -> float:
    if key not in table:
        return default
    try:
        v = float(table[key])
    except ValueError:
        raise InputError(f"{path}: {key} = {table[key]!r} is not a number") from None
    if not math.isfinite(v):
        raise InputError(f"{path}: {key} = {table[key]!r} is not finite")
    return v


def _key_flag(path: Path, table: dict[str, str], key: str) -> bool:
    v = _key_float(path, table, key, 0.0)
    if v not in (0.0, 1.0):
        raise InputError(f"{path}: {key} = {table[key]!r}; expected 0 or 1")
    return v == 1.0


def _simpack_kind(p: Path, header: dict[str, str], kind: str | None) -> str:
    """'wheel' or 'rail': ``kind`` if given (an error if it contradicts the header's ``type``),
    else the header's ``type`` (1 wheel, 0 rail), else the suffix (.prw wheel, .prr rail)."""
    file_kind: str | None = None
    if "type" in header:
        t = header["type"].strip()
        if t not in ("0", "1"):
            raise InputError(f"{p}: header type = {t!r}; expected 0 (rail) or 1 (wheel)")
        file_kind = "wheel" if t == "1" else "rail"
    if kind is not None:
        require_choice("kind", kind, _KINDS)
        if file_kind is not None and kind != file_kind:
            raise InputError(
                f"{p}: the header says type = {header['type']} ({file_kind} profile), but a "
                f"{kind} profile was asked for"
            )
        return kind
    kind = file_kind or {".prw": "wheel", ".prr": "rail"}.get(p.suffix.lower())
    if kind is None:
        raise InputError(
            f"{p}: no header type and no .prw/.prr suffix: give kind='wheel' or 'rail'"
        )
    return kind


def _simpack_unit_factors(p: Path, spl: dict[str, str]) -> tuple[float, float]:
    """(units.len.f, units.ang.f): file length unit per metre, file angle unit per radian."""
    len_f = _key_float(p, spl, "units.len.f", 1.0)
    ang_f = _key_float(p, spl, "units.ang.f", 1.0)
    if len_f <= 0.0 or ang_f <= 0.0:
        raise InputError(f"{p}: units.len.f = {len_f:g}, units.ang.f = {ang_f:g}; must be > 0")
    return len_f, ang_f


def _thin_points(y: np.ndarray, z: np.ndarray, dmin: float) -> tuple[np.ndarray, np.ndarray]:
    """SIMPACK step 1, ``point.dist.min``: drop every point closer than ``dmin`` to the last
    point kept (the first point is always kept); ``dmin`` <= 0 keeps them all."""
    if dmin > 0.0:
        keep = [0]
        for i in range(1, y.size):
            if math.hypot(y[i] - y[keep[-1]], z[i] - z[keep[-1]]) >= dmin:
                keep.append(i)
        y, z = y[keep], z[keep]
    return y, z


def _rotate_about_x(y: np.ndarray, z: np.ndarray, rot: float) -> tuple[np.ndarray, np.ndarray]:
    """SIMPACK step 3, ``rotate`` (``rot`` [rad]): y' = y cos a - z sin a, z' = y sin a +
    z cos a (assumed sense, module docstring)."""
    if rot != 0.0:
        c, s = math.cos(rot), math.sin(rot)
        y, z = y * c - z * s, y * s + z * c
    return y, z


def _apply_bounds(p: Path, spl: dict[str, str], y: np.ndarray,
                  z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """SIMPACK step 4, ``bound.y.min/max`` then ``bound.z.min/max``: keep the points with the
    coordinate in [min, max], for each axis whose min < max (otherwise inactive)."""
    for axis, arr in (("y", y), ("z", z)):
        lo = _key_float(p, spl, f"bound.{axis}.min", 1.0)
        hi = _key_float(p, spl, f"bound.{axis}.max", 0.0)
        if lo < hi:
            m = (arr >= lo) & (arr <= hi)
            y, z = y[m], z[m]
    return y, z


def _mirror_and_invert(p: Path, spl: dict[str, str], y: np.ndarray,
                       z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """SIMPACK steps 5 and 6: ``mirror.y`` (y -> -y), ``mirror.z`` (z -> -z), ``inversion``
    (the point order reversed)."""
    if _key_flag(p, spl, "mirror.y"):
        y = -y
    if _key_flag(p, spl, "mirror.z"):
        z = -z
    if _key_flag(p, spl, "inversion"):
        y, z = y[::-1], z[::-1]
    return y, z


def _simpack_processing(p: Path, spl: dict[str, str], pts: np.ndarray,
                        ang_f: float) -> tuple[np.ndarray, np.ndarray]:
    """SIMPACK's processing steps 1-6 on the points (y, z), in the file's length unit and in
    SIMPACK's order (module docstring): minimum point distance, shift, rotation, bounds,
    mirror, inversion."""
    y, z = pts[:, 0].copy(), pts[:, 1].copy()
    y, z = _thin_points(y, z, _key_float(p, spl, "point.dist.min", 0.0))
    y += _key_float(p, spl, "shift.y", 0.0)
    z += _key_float(p, spl, "shift.z", 0.0)
    y, z = _rotate_about_x(y, z, _key_float(p, spl, "rotate", 0.0) / ang_f)
    y, z = _apply_bounds(p, spl, y, z)
    return _mirror_and_invert(p, spl, y, z)


def load_simpack(
    path: str | Path, kind: str | None = None, *, rail_inclination: float | None = None,
    rail_axis: str = "symmetry", outliers: str = "refuse",
) -> WheelProfile | RailProfile:
    """Load a SIMPACK ``.prw``/``.prr`` profile (module docstring for keys and conventions).

    ``kind`` ('wheel'/'rail') defaults to the header's ``type`` (1 wheel, 0 rail), else the
    suffix; a ``kind`` that contradicts ``type`` is an error. ``rail_inclination`` (N of 1:N)
    for rail files given already inclined, like the Manchester benchmark's MBench_UIC60_v3.prr
    (N = 40).
    """
    p = Path(path)
    text = _read_text(p)
    header, spl, pts = _parse_simpack(p, text)
    kind = _simpack_kind(p, header, kind)
    len_f, ang_f = _simpack_unit_factors(p, spl)
    y, z = _simpack_processing(p, spl, pts, ang_f)
    y, z = y / len_f, z / len_f
    if y.size > 1 and np.all(np.diff(y) < 0.0):
        y, z = y[::-1], z[::-1]  # the point order only orients the curve in SIMPACK
    src = f"SIMPACK profile {p.name}"
    if spl.get("comment"):
        src += f" ({spl['comment']})"
    if kind == "wheel":
        return _make_profile(p, kind, y, z, p.name, src, rail_inclination, outliers=outliers)
    return _make_profile(p, kind, y, -z, p.name, src, rail_inclination, rail_axis, outliers)


# ----------------------------------------------------------------------------------------------
# two-column text / CSV


def _parse_two_column(path: Path, text: str) -> np.ndarray:
    rows: list[tuple[float, float]] = []
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line or line.startswith(_COMMENT_PREFIXES):
            continue
        fields = [f for f in _SPLIT.split(line) if f]
        vals = _numbers(fields)
        if vals is None:
            if not rows:
                continue  # header line before the data
            raise InputError(f"{path}, line {lineno}: non-numeric line {raw.strip()!r}")
        if len(vals) < 2:
            raise InputError(f"{path}, line {lineno}: expected two numbers (y z), got {line!r}")
        if not (math.isfinite(vals[0]) and math.isfinite(vals[1])):
            raise InputError(f"{path}, line {lineno}: non-finite coordinate {line!r}")
        rows.append((vals[0], vals[1]))
    if not rows:
        raise InputError(f"{path}: no numeric data lines (two columns y z expected)")
    return np.array(rows, dtype=float)


def load_two_column(
    path: str | Path,
    kind: str,
    unit: str,
    *,
    mirror_y: bool = False,
    mirror_z: bool = False,
    y_offset: float = 0.0,
    z_offset: float = 0.0,
    rail_inclination: float | None = None,
    rail_axis: str = "symmetry",
    outliers: str = "refuse",
) -> WheelProfile | RailProfile:
    """Load a two-column (y, z) text/CSV profile (module docstring for format and options).

    ``kind``: 'wheel' or 'rail'; ``unit``: 'mm' or 'm' (required: a measured file says nothing
    about its unit). Default orientation = railwear's side-local coordinates; ``mirror_y`` /
    ``mirror_z`` flip an axis, ``y_offset``/``z_offset`` [file unit] are added after mirroring;
    ``rail_inclination`` (N of 1:N) for rails given inclined.
    """
    p = Path(path)
    require_choice("kind", kind, _KINDS)
    if unit not in _UNITS:
        raise InputError(f"unit: {unit!r} is not one of 'mm', 'm' (the unit of the file {p})")
    yo = require_range("y_offset", y_offset, None, None, unit)
    zo = require_range("z_offset", z_offset, None, None, unit)
    data = _parse_two_column(p, _read_text(p))
    y, z = data[:, 0], data[:, 1]
    if mirror_y:
        y = -y
    if mirror_z:
        z = -z
    y, z = y + yo, z + zo
    if y.size > 1 and np.all(np.diff(y) < 0.0):
        y, z = y[::-1], z[::-1]
    scale = _UNITS[unit]
    src = f"two-column file {p.name} ({unit}" + (", y mirrored" if mirror_y else "") + (
        ", z mirrored" if mirror_z else "") + ")"
    return _make_profile(p, kind, y * scale, z * scale, p.name, src, rail_inclination,
                         rail_axis, outliers)


# ----------------------------------------------------------------------------------------------
# names or paths

_WHEEL_NAMES = ("s1002",)
_RAIL_NAMES = ("uic60e1", "60e1", "uic60")


def load_profile(spec: str | Path, kind: str, **options) -> WheelProfile | RailProfile:
    """A profile by name or by file.

    * Names (case-insensitive): ``"S1002"`` (wheel; options passed to
      :func:`railwear.profiles.standard.s1002_wheel`), ``"UIC60E1"``, ``"60E1"`` or ``"UIC60"``
      (rail; options to :func:`railwear.profiles.standard.uic60e1_rail`).
    * Paths: ``.prw``/``.prr`` -> :func:`load_simpack` (options ``rail_inclination``,
      ``rail_axis``), anything else -> :func:`load_two_column` (options ``unit`` (required),
      ``mirror_y``, ``mirror_z``, ``y_offset``, ``z_offset``, ``rail_inclination``,
      ``rail_axis``).
    """
    require_choice("kind", kind, _KINDS)
    if isinstance(spec, str):
        key = spec.strip().lower()
        if key in _WHEEL_NAMES or key in _RAIL_NAMES:
            is_wheel = key in _WHEEL_NAMES
            if (kind == "wheel") != is_wheel:
                raise InputError(
                    f"profile {spec!r} is a {'wheel' if is_wheel else 'rail'} profile, but a "
                    f"{kind} profile was asked for"
                )
            from railwear.profiles import standard  # lazy: keep loaders importable alone

            make = standard.s1002_wheel if is_wheel else standard.uic60e1_rail
            try:
                return make(**options)
            except TypeError:
                raise InputError(
                    f"profile {spec!r}: options {sorted(options)} are not all accepted by "
                    f"railwear.profiles.standard.{make.__name__}"
                ) from None
    p = Path(spec)
    if not p.exists():
        raise InputError(
            f"{p}: profile file not found (and not a known profile name: S1002, UIC60E1, 60E1)"
        )
    if p.suffix.lower() in (".prw", ".prr"):
        unknown = set(options) - {"rail_inclination", "rail_axis", "outliers"}
        if unknown:
            raise InputError(f"{p}: options {sorted(unknown)} do not apply to SIMPACK files")
        return load_simpack(p, kind, **options)
    _read_text(p)  # a folder, an empty or a binary file is reported as what it is
    if not options.get("unit"):
        raise InputError(f"{p}: a two-column profile file needs its unit: --profile-unit mm "
                         "or m on the command line, profile_unit = \"mm\" or \"m\" in a "
                         "scenario or study file")
    return load_two_column(p, kind, **options)
