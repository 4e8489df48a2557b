"""Fuzz tests of the file loaders (issue 21 item 7): vehicle files and profile files, mutated at
random by hypothesis, either load or are refused with railwear's one-line ``InputError``;
nothing else escapes (no KeyError, ValueError, RecursionError, UnicodeDecodeError, ...), and
what loads is usable. A few hundred examples per loader in CI (``max_examples``); the examples are
derandomised, so a failure reproduces (hypothesis prints the falsifying example).
"""

from __future__ import annotations

import math
import os
import re
import tempfile
from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, Phase, event, given, settings
from hypothesis import strategies as st

from railwear.errors import InputError
from railwear.profiles.base import RailProfile, WheelProfile
from railwear.profiles.loaders import load_profile
from railwear.profiles.smoothing import smooth_profile_points
from railwear.profiles.standard import s1002_wheel
from railwear.vehicle.parameters import load_vehicle

VEHICLE = (Path(__file__).parent / "data" / "vehicles" / "sgnss_y25_guided_full.toml").read_text()
_VALUE = re.compile(r"value = ([-+0-9.eE]+)")
_N_VALUES = len(_VALUE.findall(VEHICLE))
#: no shrinking phase: a failure is reported with the example as generated, at once (shrinking
#: a slow loader's example can take longer than the whole suite). CI runs 150 derandomised
#: examples per loader; RAILWEAR_FUZZ_EXAMPLES=N RAILWEAR_FUZZ_RANDOM=1 runs N new ones.
FUZZ = settings(max_examples=int(os.environ.get("RAILWEAR_FUZZ_EXAMPLES", "150")),
                deadline=None, derandomize="RAILWEAR_FUZZ_RANDOM" not in os.environ,
                database=None, suppress_health_check=[HealthCheck.too_slow],
                phases=[Phase.explicit, Phase.generate])

#: literals a user (or a damaged file) can put where a number belongs
_literals = st.one_of(
    st.floats(allow_nan=False, allow_infinity=False, width=64).map(repr),
    st.sampled_from(["nan", "inf", "-inf", "0", "-0.0", "1e308", "-1e308", "1e-320",
                     "123456789012345678901234567890", "\"12\"", "true", "[]", "{}",
                     "[1.0, 2.0]", "{ value = 1.0 }",
                     "\"-primary.outer_vertical_stiffness_N_per_m\""]),
    st.integers(min_value=-10**30, max_value=10**30).map(str),
)


def _write(text: str | bytes, suffix: str) -> Path:
    d = Path(tempfile.mkdtemp(prefix="railwear_fuzz_"))
    p = d / f"case{suffix}"
    if isinstance(text, bytes):
        p.write_bytes(text)
    else:
        p.write_text(text)
    return p


@st.composite
def mutated_vehicle(draw) -> str:
    """The complete railwear 0.3 vehicle file with one to four mutations: a value replaced by a
    drawn literal, a line deleted, a line duplicated, or junk inserted."""
    lines = VEHICLE.splitlines()
    for _ in range(draw(st.integers(1, 4))):
        kind = draw(st.sampled_from(["value", "value", "delete", "duplicate", "junk"]))
        if kind == "value":
            k = draw(st.integers(0, _N_VALUES - 1))
            lit = draw(_literals)
            count = [-1]

            def repl(m, k=k, lit=lit, count=count):
                count[0] += 1
                return f"value = {lit}" if count[0] == k else m.group(0)

            lines = _VALUE.sub(repl, "\n".join(lines)).splitlines()
        elif kind == "delete" and lines:
            del lines[draw(st.integers(0, len(lines) - 1))]
        elif kind == "duplicate" and lines:
            i = draw(st.integers(0, len(lines) - 1))
            lines.insert(i, lines[i])
        else:
            i = draw(st.integers(0, len(lines)))
            lines.insert(i, draw(st.text(max_size=40)))
    return "\n".join(lines) + "\n"


@FUZZ
@given(mutated_vehicle())
def test_vehicle_file_loads_or_is_refused_in_one_line(text):
    p = _write(text, ".toml")
    try:
        v = load_vehicle(str(p))
        model = v.model()
    except InputError as exc:
        msg = str(exc)
        assert msg and "\n" not in msg.strip() and "Traceback" not in msg
        event("refused")
        return
    event("loaded")
    # what loads is usable: finite masses, positive total mass
    assert math.isfinite(v.total_mass_kg) and v.total_mass_kg > 0.0
    assert model is not None


@FUZZ
@given(st.binary(max_size=600))
def test_vehicle_file_of_random_bytes_is_refused(data):
    p = _write(data, ".toml")
    try:
        load_vehicle(str(p)).model()
    except InputError:
        return


# ---------------------------------------------------------------------------------------------
# profiles

_W = s1002_wheel(step_mm=0.5)
_SEPARATORS = st.sampled_from([",", " ", "\t", ";", ", ", "  "])


@st.composite
def two_column_text(draw) -> str:
    """A two-column file: S1002 points (mm) perturbed and damaged at random, or random rows;
    with a random separator, optional header and comments."""
    if draw(st.booleans()):
        s = _W.s * 1e3
        f = _W.f * 1e3
        noise = draw(st.sampled_from([0.0, 1e-3, 5e-3, 0.05, 1.0]))
        rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
        f = f + rng.normal(0.0, noise, f.size) if noise else f
        if draw(st.booleans()):
            s, f = s[::-1], f[::-1]
        rows = [[repr(float(a)), repr(float(b))] for a, b in zip(s, f, strict=True)]
        for _ in range(draw(st.integers(0, 3))):
            i = draw(st.integers(0, len(rows) - 1))
            j = draw(st.integers(0, 1))
            rows[i][j] = draw(_literals)
    else:
        pairs = draw(st.lists(st.tuples(st.floats(width=32), st.floats(width=32)), max_size=60))
        rows = [[repr(a), repr(b)] for a, b in pairs]
    sep = draw(_SEPARATORS)
    lines = [sep.join(r) for r in rows]
    if draw(st.booleans()):
        lines.insert(0, "y z")
    if draw(st.booleans()):
        lines.insert(draw(st.integers(0, len(lines))), "# comment")
    if draw(st.booleans()):
        lines.insert(draw(st.integers(0, len(lines))), draw(st.text(max_size=20)))
    return "\n".join(lines) + "\n"


def _loads_usably_or_is_refused(path: Path, kind: str, **options) -> None:
    """The fuzz property of the profile loaders: a usable profile (finite heights, slopes and
    curvatures over its range) or one InputError line; anything else fails the test."""
    try:
        prof = load_profile(path, kind, **options)
    except InputError as exc:
        assert str(exc) and "\n" not in str(exc).strip()
        event("refused")
        return
    event("loaded")
    _usable(prof)


def _usable(p) -> None:
    assert isinstance(p, (WheelProfile, RailProfile))
    x = p.s if isinstance(p, WheelProfile) else p.u
    grid = np.linspace(x[0], x[-1], 200)
    for nu in (0, 1, 2):
        assert np.all(np.isfinite(p.height(grid, nu)))


@FUZZ
@given(two_column_text(), st.sampled_from(["wheel", "rail"]), st.sampled_from(["mm", "m"]),
       st.sampled_from(["refuse", "smooth", "accept"]))
def test_two_column_profile_loads_or_is_refused(text, kind, unit, outliers):
    _loads_usably_or_is_refused(_write(text, ".csv"), kind, unit=unit, outliers=outliers)


@st.composite
def simpack_text(draw) -> str:
    """A SIMPACK wheel file: header and spline keys drawn (known keys with drawn values, unknown
    keys, missing blocks), S1002 points in mm."""
    keys = draw(st.dictionaries(
        st.sampled_from(["units.len.f", "mirror.y", "mirror.z", "inversion", "shift.y",
                         "shift.z", "rotate", "units.ang.f", "bound.y.min", "bound.y.max",
                         "point.dist.min", "approx.smooth", "unknown.key"]),
        _literals, max_size=5))
    head = ["header.begin", "  version = 1",
            f"  type = {draw(st.sampled_from(['1', '0', '2', 'x']))}", "header.end"]
    if draw(st.integers(0, 9)) == 0:
        head = head[:2]
    spline = ["spline.begin", "  units.len.f = 1000"] + [f"  {k} = {v}" for k, v in keys.items()]
    pts = [f"{a * 1e3:.7e} {b * 1e3:.7e}" for a, b in zip(_W.s, _W.f, strict=True)]
    body = spline + ["  point.begin"] + pts + ["  point.end", "spline.end"]
    if draw(st.integers(0, 9)) == 0:
        body = body[:-2]
    return "\n".join(head + body) + "\n"


@FUZZ
@given(simpack_text())
def test_simpack_profile_loads_or_is_refused(text):
    _loads_usably_or_is_refused(_write(text, ".prw"), "wheel")


@FUZZ
@given(st.integers(5, 400), st.floats(1e-6, 1e-3), st.floats(0.0, 1e-4),
       st.integers(0, 2**32 - 1))
def test_smoothing_is_finite_on_any_valid_points(n, spacing, noise, seed):
    """Any strictly increasing, finite set of points gives finite smoothed heights, slopes and
    curvatures (irregular spacing, steep or flat, noisy or exact)."""
    rng = np.random.default_rng(seed)
    x = np.cumsum(rng.uniform(0.2, 1.8, n) * spacing)
    z = 0.02 * np.sin(x / (spacing * n) * 6.0) + rng.normal(0.0, noise, n)
    r = smooth_profile_points(x, z)
    for a in (r.z, r.z1, r.z2):
        assert np.all(np.isfinite(a))
