"""Figures of the contact-geometry report (matplotlib, Agg backend, PNG files)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from railwear.contact.geometry import WheelsetOnTrack


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_contact_geometry(geo: WheelsetOnTrack, rows: list[dict], path: str | Path,
                          lift_mm: float = 12.0) -> Path:
    """The classic contact-geometry picture: for each wheel, the wheel profile (drawn
    ``lift_mm`` above its nominal position) and the rail profile with the contact pair of every
    lateral displacement joined by a line; below, Delta r(y) and the contact angles against y.
    """
    plt = _pyplot()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig = plt.figure(figsize=(12, 8.5))
    gs = fig.add_gridspec(2, 2, height_ratios=[1.3, 1.0])
    ys = np.array([r["y_mm"] for r in rows])
    cmap = plt.get_cmap("viridis")
    norm = (ys - ys.min()) / (np.ptp(ys) or 1.0)
    for side, name in ((0, "left"), (1, "right")):
        ax = fig.add_subplot(gs[0, side])
        sd = geo.sides[side]
        rail = sd.rail
        y_r = (rail.y - rail.y_top) * 1e3
        ax.plot(y_r, rail.z * 1e3, "k-", lw=1.2, label=f"rail ({rail.profile.name})")
        w = sd.wheel
        yw = (sd.y_tape + w.s - rail.y_top) * 1e3
        ax.plot(yw, -w.f * 1e3 + lift_mm, "b-", lw=1.2,
                label=f"wheel ({w.profile.name}), drawn {lift_mm:g} mm up")
        for r, c in zip(rows, norm, strict=True):
            for cp in r[name]:
                s = cp["wheel_s_mm"]
                f = float(np.interp(s * 1e-3, w.s, w.f)) * 1e3
                x_w = (sd.y_tape * 1e3 + s) - rail.y_top * 1e3
                x_r = cp["rail_y_mm"]
                z_r = float(np.interp(x_r * 1e-3 + rail.y_top, rail.y, rail.z)) * 1e3
                ax.plot([x_w, x_r], [-f + lift_mm, z_r], "-", color=cmap(c), lw=0.7)
                ax.plot([x_r], [z_r], ".", color=cmap(c), ms=3)
        ax.set_xlabel(f"lateral position from the {name} rail top [mm] (side-local, "
                      "negative = gauge side)")
        ax.set_ylabel("height [mm]")
        ax.set_title(f"{name} wheel on {name} rail")
        ax.set_xlim(-72, 45)
        ax.set_ylim(-35, lift_mm + 5)
        ax.set_aspect("equal", adjustable="box")
        ax.legend(loc="lower right", fontsize=7)
    ax = fig.add_subplot(gs[1, 0])
    ax.plot(ys, [r["delta_r_mm"] for r in rows], "k.-")
    ax.set_xlabel("lateral displacement y [mm]")
    ax.set_ylabel("rolling radius difference r_L - r_R [mm]")
    ax.grid(alpha=0.3)
    ax = fig.add_subplot(gs[1, 1])
    for name, mk in (("left", "o"), ("right", "s")):
        pts = [(r["y_mm"], math.degrees(cp["contact_angle_rad"])) for r in rows for cp in r[name]]
        if pts:
            a = np.array(pts)
            ax.plot(a[:, 0], a[:, 1], mk, ms=3, label=f"{name} wheel")
    ax.set_xlabel("lateral displacement y [mm]")
    ax.set_ylabel("contact angle [deg]")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.suptitle(f"Rigid contact geometry: gauge {geo.gauge_m * 1e3:g} mm, rail inclination "
                 f"{geo.rail_inclination_rad:.4f} rad, wheel radius "
                 f"{geo.wheel_radius_left_m * 1e3:g} mm")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_conicity(ys: np.ndarray, dr: np.ndarray, amps_mm: np.ndarray, tan_ge: np.ndarray,
                  path: str | Path) -> Path:
    """Delta r(y) and the equivalent conicity tan(gamma_e) against amplitude."""
    plt = _pyplot()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.2))
    a1.plot(ys * 1e3, dr * 1e3, "k-")
    a1.set_xlabel("lateral displacement y [mm]")
    a1.set_ylabel("Delta r [mm]")
    a1.grid(alpha=0.3)
    a2.plot(amps_mm, tan_ge, "b.-")
    a2.set_xlabel("amplitude y-hat [mm]")
    a2.set_ylabel("equivalent conicity tan(gamma_e) [-]")
    a2.grid(alpha=0.3)
    fig.suptitle("Equivalent conicity, EN 15302 (integration of the kinematic equation)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
