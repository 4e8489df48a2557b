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
    return [path]
