"""Where the EN 14363 maxima come from: the study's safety figures like for like (issue 20
item 4, docs/vehicle-track.md 13.8).

Run: python examples/safety_like_for_like.py [--quick] [--out DIR]. The study's normal track
(375 m, S 0.080 m, G 1.440 m, 51 km/h, FASTSIM, the fast engine) on ideal track and with the
ERRI B176 low and high spectra: per wheelset (front to rear) the max (Y/Q)_2m, the max and the
mean |(sum Y)_2m| [kN], the share of the sum-Y variance inside the curve in 1-3 Hz (the
carbody's lateral mode, about 2 Hz) and the wear number; written to DIR/safety.json, the last
line printed is that JSON. ``--quick``: a 150 m curve, Polach.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from railwear.dynamics.simulate import simulate
from railwear.scenario import Scenario


def band_share(signal: np.ndarray, dt_s: float, lo_hz: float, hi_hz: float) -> float:
    """Share of the variance of ``signal`` (detrended by its mean) in [lo, hi) Hz."""
    x = signal - signal.mean()
    f = np.fft.rfftfreq(x.size, dt_s)
    p = np.abs(np.fft.rfft(x)) ** 2
    return float(p[(f >= lo_hz) & (f < hi_hz)].sum() / p[f > 0.0].sum())


def figures(irregularities: str, quick: bool) -> dict:
    kw = dict(track="track_heavy_rail", wheelset_spin="dynamic",
              irregularities=irregularities)
    if quick:
        kw.update(creep="polach", curve_length_m=150.0)
    else:
        kw.update(creep="fastsim")
    r = simulate(Scenario(**kw))
    sf = r.safety()
    inside = (r.x_m >= r.measured_m[0]) & (r.x_m <= r.measured_m[1])
    dt = float(r.t_s[1] - r.t_s[0])
    sum_y = r.Y_N[inside].sum(axis=2)
    return {
        "max_Y_over_Q_per_wheelset": np.round(sf.max_Y_over_Q_per_wheel.max(axis=1), 4).tolist(),
        "max_sum_Y_2m_kN": np.round(sf.max_sum_Y_2m_per_wheelset_N / 1e3, 2).tolist(),
        "mean_abs_sum_Y_2m_kN": np.round(np.abs(sf.sum_y_2m_N).mean(axis=0) / 1e3, 2).tolist(),
        "sum_Y_variance_share_1_3_Hz": [round(band_share(sum_y[:, w], dt, 1.0, 3.0), 3)
                                        for w in range(sum_y.shape[1])],
        "wear_number_N": round(r.summary()["wear_number_N"]["total"], 2),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--out", default="out/safety_like_for_like")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    res = {"quick": args.quick}
    for irr in ("none", "erri-low", "erri-high"):
        res[irr] = figures(irr, args.quick)
        print(f"{irr:10s} " + ", ".join(f"{k} {v}" for k, v in res[irr].items()))
    text = json.dumps(res)
    (out / "safety.json").write_text(text + "\n")
    print(text)


if __name__ == "__main__":
    main()
