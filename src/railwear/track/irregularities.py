"""Track irregularities: ERRI B176 spectra, seeded synthesis, per-rail deviations, measured files.

Spectra (ORE/ERRI B176 as quoted in public codes [ERRI-B176], docs/references.md), with
the spatial frequency Omega [rad/m] and **one-sided** PSDs S(Omega) [m^2/(rad/m)] (cross level
[rad^2/(rad/m)]), defined for Omega >= 0 so that the variance is the integral of S over the
band (the convention under which the computed RMS check values of [ERRI-B176] hold,
tests/data/published/erri_b176_band_rms.md)::

    vertical level   S_v = A_v Oc^2 / ((O^2 + Or^2)(O^2 + Oc^2))
    alignment        S_a = A_a Oc^2 / ((O^2 + Or^2)(O^2 + Oc^2))
    cross level      S_c = (A_v / b^2) Oc^2 O^2 / ((O^2 + Or^2)(O^2 + Oc^2)(O^2 + Os^2))  [angle]
    gauge            S_g = A_g Oc^2 O^2 / ((O^2 + Or^2)(O^2 + Oc^2)(O^2 + Os^2))

with b = 0.75 m and A_v, A_a, A_g, Oc, Or, Os from :data:`ERRI_B176` (low / high level).

Synthesis (Shinozuka random-phase cosine sum [Shinozuka1972]; [GENSYS-doc]): each channel is
``z(x) = sum_k sqrt(2 S(Omega_k) dOmega_k) cos(Omega_k x + phi_k)`` over ``n_waves``
log-spaced bins covering [2 pi / lambda_max, 2 pi / lambda_min] (midpoint Omega_k at the
geometric bin centre, dOmega_k the bin width); the phases phi_k are uniform on [0, 2 pi) from
``numpy.random.default_rng`` on four independent child streams of ``SeedSequence(seed)`` (one
per channel). The expected variance is sum S dOmega, the band integral to quadrature accuracy;
log spacing makes the sum non-periodic over any practical length.

Per-rail deviations (a standard construction [L]; docs/references.md) in the track frame of
docs/nomenclature.md (y left, z up; theta_c a roll angle, positive lifting the left rail; Delta g
> 0 a wider gauge)::

    z_L = z_v + b theta_c,   z_R = z_v - b theta_c
    y_L = y_a + Delta g / 2, y_R = y_a - Delta g / 2

Measured files: :func:`read_measured` (columns distance + four channels with units in the header).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numba import njit

from railwear.errors import InputError, require_range

#: Half the nominal distance between the rails' contact points, b [m] ([ERRI-B176]).
HALF_BASE_M = 0.75


@dataclass(frozen=True)
class ErriParameters:
    """ERRI B176 spectrum constants: A in [m rad], Omega in [rad/m] ([ERRI-B176])."""

    a_vertical: float
    a_alignment: float
    a_gauge: float
    omega_c: float = 0.8246
    omega_r: float = 0.0206
    omega_s: float = 0.4380


#: Low ("low interference", good track) and high levels; [ERRI-B176] [V] (docs/references.md).
ERRI_B176 = {
    "low": ErriParameters(a_vertical=4.032e-7, a_alignment=2.119e-7, a_gauge=5.32e-8),
    "high": ErriParameters(a_vertical=1.080e-6, a_alignment=6.125e-7, a_gauge=1.032e-7),
}

CHANNELS = ("vertical", "alignment", "cross_level", "gauge")


def _params(level: str) -> ErriParameters:
    if level not in ERRI_B176:
        raise InputError(f"level: {level!r} is not one of 'low', 'high'")
    return ERRI_B176[level]


def psd(channel: str, omega_radpm: np.ndarray | float, level: str = "low") -> np.ndarray:
    """One-sided ERRI B176 PSD of ``channel`` at Omega [rad/m] (module docstring).

    Units: vertical, alignment, gauge [m^2/(rad/m)]; cross_level [rad^2/(rad/m)] (an angle: times
    (2b)^2 = 2.25 m^2 for the height difference between the rails).
    """
    p = _params(level)
    o2 = np.asarray(omega_radpm, dtype=np.float64) ** 2
    base = p.omega_c**2 / ((o2 + p.omega_r**2) * (o2 + p.omega_c**2))
    if channel == "vertical":
        return p.a_vertical * base
    if channel == "alignment":
        return p.a_alignment * base
    if channel == "cross_level":
        return (p.a_vertical / HALF_BASE_M**2) * base * o2 / (o2 + p.omega_s**2)
    if channel == "gauge":
        return p.a_gauge * base * o2 / (o2 + p.omega_s**2)
    raise InputError(f"channel: {channel!r} is not one of {', '.join(map(repr, CHANNELS))}")


def band_rms(channel: str, level: str, wavelength_min_m: float, wavelength_max_m: float,
             n: int = 20001) -> float:
    """RMS sqrt(int S dOmega) of a channel over a wavelength band (one-sided; Simpson on log
    Omega). Units: m, or rad for cross level. Cross-check of the [ERRI-B176] band RMS values."""
    lo, hi = _band(wavelength_min_m, wavelength_max_m)
    u = np.linspace(math.log(lo), math.log(hi), n | 1)
    om = np.exp(u)
    f = psd(channel, om, level) * om  # dOmega = Omega du
    h = u[1] - u[0]
    integral = h / 3.0 * (f[0] + f[-1] + 4.0 * f[1:-1:2].sum() + 2.0 * f[2:-1:2].sum())
    return float(math.sqrt(integral))


def _band(wavelength_min_m: float, wavelength_max_m: float) -> tuple[float, float]:
    lmin = require_range("wavelength_min_m", wavelength_min_m, 0.05, 1000.0, "m")
    lmax = require_range("wavelength_max_m", wavelength_max_m, 0.05, 1000.0, "m")
    if lmax <= lmin:
        raise InputError(
            f"wavelength_max_m: {lmax:g} m must exceed wavelength_min_m = {lmin:g} m"
        )
    return 2.0 * math.pi / lmax, 2.0 * math.pi / lmin


@dataclass(frozen=True)
class Irregularities:
    """Irregularity channels on a grid of distances ``x_m`` (n,), all in m (cross level in rad).

    ``vertical_m`` z_v, ``alignment_m`` y_a, ``cross_level_rad`` theta_c (roll, + lifts left),
    ``gauge_m`` Delta g (+ wider). Per-rail deviations: :attr:`left_lateral_m` etc.
    ``source`` says where they came from (level, band, seed or file).
    """

    x_m: np.ndarray
    vertical_m: np.ndarray
    alignment_m: np.ndarray
    cross_level_rad: np.ndarray
    gauge_m: np.ndarray
    source: str

    @property
    def left_vertical_m(self) -> np.ndarray:
        """z_L = z_v + b theta_c [m] (up)."""
        return self.vertical_m + HALF_BASE_M * self.cross_level_rad

    @property
    def right_vertical_m(self) -> np.ndarray:
        """z_R = z_v - b theta_c [m] (up)."""
        return self.vertical_m - HALF_BASE_M * self.cross_level_rad

    @property
    def left_lateral_m(self) -> np.ndarray:
        """y_L = y_a + Delta g / 2 [m] (to the left)."""
        return self.alignment_m + 0.5 * self.gauge_m

    @property
    def right_lateral_m(self) -> np.ndarray:
        """y_R = y_a - Delta g / 2 [m] (to the left)."""
        return self.alignment_m - 0.5 * self.gauge_m

    def rail_table(self) -> np.ndarray:
        """(4, n) float64 C-contiguous table: rows y_L, y_R, z_L, z_R [m] on ``x_m``.

        The layout :func:`rail_lookup` expects (with a uniform grid: x0 = x_m[0],
        dx = x_m[1] - x_m[0]).
        """
        return np.ascontiguousarray(np.vstack((self.left_lateral_m, self.right_lateral_m,
                                               self.left_vertical_m, self.right_vertical_m)))

    def rms(self, x_from_m: float = -math.inf, x_to_m: float = math.inf) -> dict[str, float]:
        """Sample RMS (about zero) of each channel over [x_from, x_to] [m or rad]."""
        m = (self.x_m >= x_from_m) & (self.x_m <= x_to_m)
        return {c: float(np.sqrt(np.mean(getattr(self, _ATTR[c])[m] ** 2))) for c in CHANNELS}


_ATTR = {"vertical": "vertical_m", "alignment": "alignment_m",
         "cross_level": "cross_level_rad", "gauge": "gauge_m"}


def wave_components(channel: str, level: str, seed: int, wavelength_min_m: float = 1.0,
                    wavelength_max_m: float = 150.0, n_waves: int = 2000
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(Omega_k [rad/m], amplitude_k [m or rad], phase_k [rad]) of one synthesised channel.

    The sum of amplitude_k^2 / 2 is the expected variance (module docstring).
    """
    lo, hi = _band(wavelength_min_m, wavelength_max_m)
    n = int(require_range("n_waves", n_waves, 10, 1_000_000))
    edges = np.exp(np.linspace(math.log(lo), math.log(hi), n + 1))
    omega = np.sqrt(edges[:-1] * edges[1:])
    domega = np.diff(edges)
    amp = np.sqrt(2.0 * psd(channel, omega, level) * domega)
    rng = np.random.default_rng(_child_seed(seed, CHANNELS.index(channel)))
    phase = rng.uniform(0.0, 2.0 * math.pi, n)
    return omega, amp, phase


def _child_seed(seed: int, index: int) -> np.random.SeedSequence:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InputError(f"seed: expected a non-negative integer, got {seed!r}")
    return np.random.SeedSequence(int(seed)).spawn(len(CHANNELS))[index]


def synthesise(level: str, seed: int, length_m: float, dx_m: float = 0.1,
               wavelength_min_m: float = 1.0, wavelength_max_m: float = 150.0,
               n_waves: int = 2000, fade_in_m: float = 0.0) -> Irregularities:
    """Seeded ERRI B176 irregularities on x = 0, dx, ..., >= length_m (module docstring).

    ``level`` "low" or "high"; ``seed`` a non-negative integer (same seed, same track);
    ``dx_m`` grid spacing [m] (keep <= lambda_min / 8 so the linear lookup resolves the
    shortest wave: the default 0.1 m for 1 m); ``fade_in_m`` > 0 multiplies all channels by
    a half-cosine ramp 0 -> 1 over the first ``fade_in_m`` metres so that a run can start on
    ideal track.
    """
    _params(level)
    length = require_range("length_m", length_m, 0.0, 1.0e6, "m", lo_open=True)
    dx = require_range("dx_m", dx_m, 1e-3, 10.0, "m")
    fade = require_range("fade_in_m", fade_in_m, 0.0, length, "m")
    if dx > wavelength_min_m / 4.0:
        raise InputError(
            f"dx_m: {dx:g} m is too coarse for wavelength_min_m = {wavelength_min_m:g} m "
            f"(at most a quarter of it, {wavelength_min_m / 4:g} m)"
        )
    n_pts = int(math.ceil(length / dx)) + 1
    x = np.arange(n_pts) * dx
    out = {}
    for c in CHANNELS:
        om, amp, ph = wave_components(c, level, seed, wavelength_min_m, wavelength_max_m,
                                      n_waves)
        out[c] = cosine_sum_uniform(0.0, dx, n_pts, om, amp, ph)
    if fade > 0.0:
        w = np.where(x < fade, 0.5 - 0.5 * np.cos(np.pi * np.minimum(x / fade, 1.0)), 1.0)
        for c in CHANNELS:
            out[c] = out[c] * w
    src = (f"ERRI B176 {level}, {wavelength_min_m:g}-{wavelength_max_m:g} m, "
           f"{n_waves} waves, seed {seed}")
    return Irregularities(x, out["vertical"], out["alignment"], out["cross_level"],
                          out["gauge"], src)


def cosine_sum_reference(x: np.ndarray, omega: np.ndarray, amp: np.ndarray,
                         phase: np.ndarray) -> np.ndarray:
    """sum_k amp_k cos(omega_k x + phase_k), plain NumPy in chunks (readable reference)."""
    x = np.asarray(x, dtype=np.float64)
    out = np.empty_like(x)
    step = max(1, 4_000_000 // max(1, omega.size))
    for i in range(0, x.size, step):
        xs = x[i:i + step]
        out[i:i + step] = np.cos(np.outer(xs, omega) + phase) @ amp
    return out


@njit(cache=True)
def cosine_sum(x, omega, amp, phase):
    """Compiled sum_k amp_k cos(omega_k x + phase_k) on float64 arrays (see the reference)."""
    out = np.empty(x.shape[0])
    for i in range(x.shape[0]):
        s = 0.0
        xi = x[i]
        for k in range(omega.shape[0]):
            s += amp[k] * math.cos(omega[k] * xi + phase[k])
        out[i] = s
    return out


@njit(cache=True)
def cosine_sum_uniform(x0, dx, n, omega, amp, phase):
    """Compiled cosine sum on the uniform grid x_i = x0 + i dx, i < n (same result as
    :func:`cosine_sum`): each wave is advanced by a complex rotation exp(j omega dx) per step
    and re-synchronised with an exact cos/sin every 256 points, so the rounding drift stays at
    a few 1e-16 of the amplitude while the cost is a complex multiply instead of a cosine."""
    out = np.zeros(n)
    nw = omega.shape[0]
    for k in range(nw):
        cr = math.cos(omega[k] * dx)
        ci = math.sin(omega[k] * dx)
        a = amp[k]
        re = 0.0
        im = 0.0
        for i in range(n):
            if i % 256 == 0:
                arg = omega[k] * (x0 + i * dx) + phase[k]
                re = math.cos(arg)
                im = math.sin(arg)
            out[i] += a * re
            re, im = re * cr - im * ci, re * ci + im * cr
    return out


def zero(length_m: float, dx_m: float = 1.0) -> Irregularities:
    """Ideal track (all channels zero) on the same kind of grid, for ``irregularities="none"``."""
    n = int(math.ceil(length_m / dx_m)) + 1
    x = np.arange(n) * dx_m
    z = np.zeros(n)
    return Irregularities(x, z, z.copy(), z.copy(), z.copy(), "none (ideal track)")


# ---------------------------------------------------------------------- measured files
_CHANNEL_UNITS = {
    "vertical": {"m": 1.0, "mm": 1e-3},
    "alignment": {"m": 1.0, "mm": 1e-3},
    "cross_level": {"rad": 1.0, "mrad": 1e-3, "m": 1.0 / (2 * HALF_BASE_M),
                    "mm": 1e-3 / (2 * HALF_BASE_M)},
    "gauge": {"m": 1.0, "mm": 1e-3},
}
_ALIASES = {"level": "vertical", "vertical_level": "vertical", "vertical": "vertical",
            "alignment": "alignment", "lateral": "alignment", "cross_level": "cross_level",
            "crosslevel": "cross_level", "gauge": "gauge"}
#: Largest plausible irregularity amplitude [m] in a measured file: beyond it a unit is wrong.
MAX_PLAUSIBLE_M = 0.100


def _measured_lines(p: Path) -> list[str]:
    """The non-empty, non-comment lines of a measured irregularity file, stripped."""
    if not p.is_file():
        raise InputError(f"irregularity file: {str(p)!r} not found")
    lines = [ln.strip() for ln in p.read_text().splitlines()]
    lines = [ln for ln in lines if ln and not ln.startswith("#")]
    if not lines:
        raise InputError(f"irregularity file {str(p)!r}: empty")
    return lines


def _measured_header(p: Path, line: str) -> list[str]:
    """The five column names (lower case) of the header line."""
    header = [h.strip().lower() for h in line.replace(",", " ").replace(";", " ").split()]
    if len(header) != 5:
        raise InputError(
            f"irregularity file {str(p)!r}: header has {len(header)} columns, expected 5 "
            "(distance_m, level_mm, alignment_mm, cross_level_mm, gauge_mm)"
        )
    return header


def _column_units(p: Path, h: str) -> tuple[str, str, dict[str, float]]:
    """(channel key, unit, the channel's {unit: factor to SI}) of the header column ``h``
    ("name_unit", the name one of distance or the :data:`_ALIASES`)."""
    name, _, unit = h.rpartition("_")
    if not name:
        raise InputError(
            f"irregularity file {str(p)!r}: column {h!r} has no unit suffix "
            "(for example level_mm)"
        )
    if name == "distance":
        return "distance", unit, {"m": 1.0, "km": 1000.0}
    if name in _ALIASES:
        key = _ALIASES[name]
        return key, unit, _CHANNEL_UNITS[key]
    raise InputError(
        f"irregularity file {str(p)!r}: unknown column {h!r}; expected distance, "
        "level, alignment, cross_level, gauge with a unit suffix"
    )


def _column_scales(p: Path, header: list[str]) -> dict[str, tuple[int, float]]:
    """{channel key: (column index, factor to SI)} from the header: every column a known name
    with a known unit, no channel twice."""
    scale: dict[str, tuple[int, float]] = {}
    for j, h in enumerate(header):
        key, unit, units = _column_units(p, h)
        if unit not in units:
            raise InputError(
                f"irregularity file {str(p)!r}: column {h!r} has unit {unit!r}, expected one "
                f"of {', '.join(units)}"
            )
        if key in scale:
            raise InputError(f"irregularity file {str(p)!r}: column {key!r} given twice")
        scale[key] = (j, units[unit])
    return scale


def _measured_data(p: Path, lines: list[str]) -> np.ndarray:
    """The data rows (file units) as an (n, 5) array: at least 2 rows, all finite."""
    try:
        data = np.array([[float(v) for v in ln.replace(",", " ").replace(";", " ").split()]
                         for ln in lines], dtype=np.float64)
    except ValueError as exc:
        raise InputError(f"irregularity file {str(p)!r}: non-numeric value ({exc})") from None
    if data.ndim != 2 or data.shape[0] < 2 or data.shape[1] != 5:
        raise InputError(
            f"irregularity file {str(p)!r}: expected at least 2 rows of 5 numbers"
        )
    if not np.all(np.isfinite(data)):
        raise InputError(f"irregularity file {str(p)!r}: contains non-finite values")
    return data


def _measured_distance(p: Path, data: np.ndarray,
                       scale: dict[str, tuple[int, float]]) -> np.ndarray:
    """Distance x [m], strictly increasing."""
    x = data[:, scale["distance"][0]] * scale["distance"][1]
    if np.any(np.diff(x) <= 0.0):
        i = int(np.argmax(np.diff(x) <= 0.0))
        raise InputError(
            f"irregularity file {str(p)!r}: distance must increase strictly "
            f"(data row {i + 2}: {x[i + 1]:g} m after {x[i]:g} m)"
        )
    return x


def _measured_channels(p: Path, data: np.ndarray, scale: dict[str, tuple[int, float]],
                       header: list[str]) -> dict[str, np.ndarray]:
    """{channel: values in SI (m, cross level in rad)} for :data:`CHANNELS`; a channel beyond
    :data:`MAX_PLAUSIBLE_M` (cross level as the height 2b phi) is an error (a unit mistake)."""
    ch = {}
    for key in CHANNELS:
        j, f = scale[key]
        v = data[:, j] * f
        as_height = v * (2 * HALF_BASE_M) if key == "cross_level" else v
        worst = float(np.max(np.abs(as_height)))
        if worst > MAX_PLAUSIBLE_M:
            raise InputError(
                f"irregularity file {str(p)!r}: column {header[j]!r} reaches "
                f"{worst * 1e3:g} mm, more than the plausible {MAX_PLAUSIBLE_M * 1e3:g} mm "
                "(is the unit in the header right?)"
            )
        ch[key] = v
    return ch


def read_measured(path: str | Path) -> Irregularities:
    """Read a measured irregularity file: distance + four channels, units in the header.

    Format: text, comma- or whitespace-separated; ``#`` comment lines; one header line naming
    the five columns with their units, for example::

        distance_m, level_mm, alignment_mm, cross_level_mm, gauge_mm

    Accepted names: ``distance`` (m or km); ``level``/``vertical``/``vertical_level``,
    ``alignment``/``lateral``, ``gauge`` (m or mm); ``cross_level`` as the height of the left rail
    over the right one (m, mm; divided by 2b = 1.5 m to an angle) or as an angle (rad, mrad),
    positive lifting the left rail. Gauge is the deviation from the nominal gauge, positive wider;
    alignment positive to the left (docs/nomenclature.md). Checks: every column has a known
    unit; distance strictly increasing; no channel beyond 100 mm (a unit mistake). Columns may
    come in any order.
    """
    p = Path(path)
    lines = _measured_lines(p)
    header = _measured_header(p, lines[0])
    scale = _column_scales(p, header)
    data = _measured_data(p, lines[1:])
    x = _measured_distance(p, data, scale)
    ch = _measured_channels(p, data, scale, header)
    return Irregularities(x, ch["vertical"], ch["alignment"], ch["cross_level"], ch["gauge"],
                          f"measured file {p.name}")


def resample_uniform(irr: Irregularities, dx_m: float) -> Irregularities:
    """Linear resampling onto a uniform grid from x_m[0] (for :func:`rail_lookup`)."""
    dx = require_range("dx_m", dx_m, 1e-3, 10.0, "m")
    n = int(math.floor((irr.x_m[-1] - irr.x_m[0]) / dx + 1e-9)) + 1
    x = irr.x_m[0] + np.arange(n) * dx
    f = [np.interp(x, irr.x_m, getattr(irr, _ATTR[c])) for c in CHANNELS]
    return Irregularities(x, *f, source=irr.source + f", resampled to {dx:g} m")


def for_scenario(scenario, dx_m: float = 0.1, fade_in_m: float | None = None
                 ) -> Irregularities:
    """The irregularities a :class:`~railwear.scenario.Scenario` asks for, on a uniform grid.

    "erri-low"/"erri-high": synthesised over the scenario's band with its seed over its whole
    length; ``fade_in_m`` defaults to half the lead-in (start on ideal track). "none": zeros.
    A path: :func:`read_measured`, resampled to ``dx_m``.
    """
    length = scenario.total_length_m
    if scenario.irregularities == "none":
        return zero(length, dx_m)
    if scenario.irregularities in ("erri-low", "erri-high"):
        fade = 0.5 * scenario.lead_in_m if fade_in_m is None else fade_in_m
        dx = min(dx_m, scenario.irregularity_min_wavelength_m / 4.0)
        return synthesise(scenario.irregularities.split("-")[1], scenario.seed, length, dx,
                          scenario.irregularity_min_wavelength_m,
                          scenario.irregularity_max_wavelength_m, fade_in_m=fade)
    irr = read_measured(scenario.irregularities)
    if irr.x_m[0] > 0.0 or irr.x_m[-1] < length:
        raise InputError(
            f"irregularities: file covers {irr.x_m[0]:g}-{irr.x_m[-1]:g} m but the scenario's "
            f"track is 0-{length:g} m long"
        )
    return resample_uniform(irr, dx_m)


# ---------------------------------------------------------------------- compiled lookup
def rail_lookup_reference(x, x0, dx, table):
    """Readable lookup on a uniform grid: (values (4,), d/dx (4,)) of y_L, y_R, z_L, z_R.

    Linear interpolation between grid points x0 + i dx; end values held (zero slope) outside.
    Units: [m] and [-]. The rail velocity seen by a vehicle at speed v is v d/dx.
    """
    n = table.shape[1]
    s = (x - x0) / dx
    if s <= 0.0:
        return table[:, 0].copy(), np.zeros(4)
    if s >= n - 1:
        return table[:, n - 1].copy(), np.zeros(4)
    i = min(int(math.floor(s)), n - 2)
    t = s - i
    val = table[:, i] * (1.0 - t) + table[:, i + 1] * t
    der = (table[:, i + 1] - table[:, i]) / dx
    return val, der


@njit(cache=True)
def rail_lookup(x, x0, dx, table, out_val, out_der):
    """Compiled :func:`rail_lookup_reference` writing into ``out_val`` (4,), ``out_der`` (4,)."""
    n = table.shape[1]
    s = (x - x0) / dx
    if s <= 0.0:
        for r in range(4):
            out_val[r] = table[r, 0]
            out_der[r] = 0.0
        return
    if s >= n - 1:
        for r in range(4):
            out_val[r] = table[r, n - 1]
            out_der[r] = 0.0
        return
    i = int(math.floor(s))
    if i > n - 2:
        i = n - 2
    t = s - i
    for r in range(4):
        a = table[r, i]
        b = table[r, i + 1]
        out_val[r] = a * (1.0 - t) + b * t
        out_der[r] = (b - a) / dx
