"""History figures of one simulation (matplotlib, Agg, PNG)."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def plot_histories(result, out_dir: Path) -> list[Path]:
    """Leading wheelset: lateral displacement and angle of attack, wheel forces Y and Q,
    T-gamma per patch slot and contact positions on the wheel, against distance."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    x = result.x_m
    fig, ax = plt.subplots(4, 1, figsize=(10, 11), sharex=True)
    ax[0].plot(x, result.wheelset_y_m[:, 0] * 1e3, label="lateral y [mm]")
    ax[0].plot(x, result.angle_of_attack_rad[:, 0] * 1e3, label="yaw (angle of attack) [mrad]")
    ax[0].legend()
    ax[0].set_title("leading wheelset")
    for side, name in ((0, "left"), (1, "right")):
        ax[1].plot(x, result.Y_N[:, 0, side] / 1e3, label=f"Y {name} [kN]")
        ax[1].plot(x, result.Q_N[:, 0, side] / 1e3, label=f"Q {name} [kN]")
    ax[1].legend(ncol=2)
    tg = result.patches["tgamma_N"]
    ax[2].plot(x, tg[:, :4].sum(axis=1), label="left wheel T-gamma [N]")
    ax[2].plot(x, tg[:, 4:].sum(axis=1), label="right wheel T-gamma [N]")
    ax[2].legend()
    s = np.where(result.patches["normal_N"] > 0, result.patches["wheel_s_m"] * 1e3, np.nan)
    for k in range(s.shape[1]):
        ax[3].plot(x, s[:, k], ".", ms=1, color="C0" if k < 4 else "C1")
    ax[3].set_ylabel("contact position on wheel s [mm]")
    ax[3].set_xlabel("distance of the leading wheelset [m]")
    for a in ax:
        a.grid(alpha=0.3)
        a.axvspan(*result.measured_m, color="0.9", zorder=0)
    fig.tight_layout()
    path = out_dir / "histories.png"
    fig.savefig(path, dpi=100)
    plt.close(fig)
    paths = [path, plot_diagnostics(result, out_dir)]
    yb = plot_yaw_balance(result, out_dir)
    return paths + ([yb] if yb is not None else [])


def plot_yaw_balance(result, out_dir: Path) -> Path | None:
    """``yaw_balance.png``: the time-domain yaw balance (``SimulationResult.yaw_balance``) of
    the leading wheelset and its bogie frame, each source's mean moment over the measured zone
    (bars) with its min-max range (whiskers), outward sense. None when the run kept no states
    inside the zone."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    yb = result.yaw_balance()
    if not yb["n_states"]:
        return None
    bodies = yb["bodies"]
    shown = [b for b in bodies if b["body"].startswith("wheelset")][:1] + [
        b for b in bodies if b["body"].startswith("bogie frame")][:1]
    fig, axs = plt.subplots(1, len(shown), figsize=(6.0 * len(shown), 4.5), squeeze=False)
    for ax, b in zip(axs[0], shown, strict=True):
        names = [k for k in b["mean_outward_Nm"] if k != "total"] + ["total"]
        mean = np.array([b["mean_outward_Nm"][k] for k in names]) / 1e3
        lo = mean - np.array([b["min_outward_Nm"][k] for k in names]) / 1e3
        hi = np.array([b["max_outward_Nm"][k] for k in names]) / 1e3 - mean
        pos = np.arange(len(names))
        ax.barh(pos, mean, xerr=[lo, hi], color=["C0"] * (len(names) - 1) + ["0.4"],
                capsize=3)
        ax.set_yticks(pos, names, fontsize=8)
        ax.axvline(0.0, color="k", lw=0.8)
        ax.set_xlabel("yaw moment, outward [kN m] (mean, min-max)")
        ax.set_title(f"{b['body']}: {yb['n_states']} states in the measured zone", fontsize=10)
        ax.grid(alpha=0.3, axis="x")
    fig.tight_layout()
    path = Path(out_dir) / "yaw_balance.png"
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def plot_diagnostics(result, out_dir: Path) -> Path:
    """``diagnostics.png``: every wheelset's lateral displacement and outward angle of attack
    (positive: leading end toward the outer rail), the leading wheelset's creepages per wheel,
    and each friction element's slider speed against distance (slipping above the threshold
    of ``railwear.dynamics.simulate.SLIP_SPEED_THRESHOLD``)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from railwear.dynamics.simulate import SLIP_SPEED_THRESHOLD

    x = result.x_m
    fig, ax = plt.subplots(4, 1, figsize=(10, 11), sharex=True)
    for w in range(result.wheelset_y_m.shape[1]):
        ax[0].plot(x, result.wheelset_y_m[:, w] * 1e3, label=f"wheelset {w}")
        ax[1].plot(x, result.outward_sign * result.angle_of_attack_rad[:, w] * 1e3,
                   label=f"wheelset {w}")
    ax[0].set_ylabel("lateral y [mm]")
    ax[1].set_ylabel("attack outward [mrad]")
    ax[0].legend(ncol=4)
    if result.creepages is not None:
        for side, name in ((0, "left"), (1, "right")):
            ax[2].plot(x, result.creepages[:, 0, side, 0] * 1e3, label=f"xi {name} [1e-3]")
            ax[2].plot(x, result.creepages[:, 0, side, 1] * 1e3, label=f"eta {name} [1e-3]")
        ax[2].legend(ncol=4)
        ax[2].set_ylabel("leading wheelset creepages")
    if result.friction_rate is not None and result.friction_rate.shape[1] > 0:
        # one curve per friction element, labelled from the vehicle's own groups (a vehicle
        # without friction elements, e.g. manchester_v1, has none: issue 22)
        labels = {int(j): f"{name} {k}" for name, rows in (result.friction_groups or {}).items()
                  for k, j in enumerate(np.atleast_1d(rows))}
        for j in range(result.friction_rate.shape[1]):
            ax[3].semilogy(x, np.maximum(result.friction_rate[:, j], 1e-9), lw=0.6,
                           label=labels.get(j, f"friction element {j}"))
        ax[3].axhline(SLIP_SPEED_THRESHOLD, color="k", ls="--", lw=0.8)
        ax[3].set_ylabel("slider speed [m/s, rad/s]")
        ax[3].legend(ncol=5, fontsize=6)
    else:
        ax[3].text(0.5, 0.5, "no friction elements in this vehicle", ha="center",
                   va="center", transform=ax[3].transAxes)
    ax[3].set_xlabel("distance of the leading wheelset [m]")
    for a in ax:
        a.grid(alpha=0.3)
        a.axvspan(*result.measured_m, color="0.9", zorder=0)
    fig.tight_layout()
    path = Path(out_dir) / "diagnostics.png"
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
