"""The fast engine held to the reference model, and its speed (issue 19 targets).

For each scenario it runs the reference model (co-moving rail masses, ``track_flexible``,
dynamic wheelset spin, RK4 at 0.2 ms) and the fast one (``--track``, default
``track_heavy_rail``: rail mass x 8; ``--spin``, default the dynamic spin, or the quasi-static
one; RK4 at its default step), and prints
per scenario the wear numbers per zone, the EN 14363 maxima ((Y/Q)_2m, (sum Y)_2m, the 20 Hz
filtered Q) and the derailment verdict of both, their differences, and the real-time factor
(simulated over integration wall time inside one run, one core) of both. Acceptance (issue
19): wear per zone within 1 % (of the total where a zone is below 5 % of it), maxima within
5 %, verdicts identical.

Run: python benchmarks/bench_fidelity_speed.py [--quick] [--dt-qs S] [--spin dynamic|quasi-static]
[--creep C] [--only NAME ...]
Prints its figures; the last line is JSON. ``--quick`` runs two scenarios on a 100 m curve.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from dataclasses import replace

import numpy as np

from railwear.dynamics.evaluation import lowpass
from railwear.dynamics.simulate import scenario_dt_s, simulate
from railwear.scenario import Scenario

#: the ten scenarios of issue 19 (name, scenario fields over the study's normal track)
SCENARIOS: tuple[tuple[str, dict], ...] = (
    ("normal", {}),
    ("optimised", {"superelevation_m": 0.075, "gauge_m": 1.450}),
    ("1:20", {"superelevation_m": 0.098, "gauge_m": 1.449, "rail_inclination": "1:20"}),
    ("R250 no cant", {"radius_m": 250.0, "superelevation_m": 0.0}),
    ("R1500", {"radius_m": 1500.0, "speed_kmh": 80.0, "superelevation_m": 0.040}),
    ("straight 100", {"radius_m": math.inf, "speed_kmh": 100.0, "superelevation_m": 0.0}),
    ("tare", {"vehicle": "sgnss_y25_tare"}),
    ("manchester R1500", {"vehicle": "manchester_v1", "radius_m": 1500.0, "speed_kmh": 80.0,
                          "superelevation_m": 0.040}),
    ("manchester straight", {"vehicle": "manchester_v1", "radius_m": math.inf,
                             "speed_kmh": 100.0, "superelevation_m": 0.0}),
    ("transition 60 m", {"curve_length_m": 60.0, "exit_transition_m": 60.0,
                         "lead_out_m": 50.0}),
)
ZONES = ("inner_tread", "outer_tread", "outer_flange", "total")
MAXIMA = ("max_Y_over_Q", "max_sum_Y_2m_kN", "max_Q_kN")


def figures(r) -> dict:
    """Wear per zone [N], the maxima and the verdict of one run."""
    s = r.summary()
    out = {z: float(s["wear_number_N"][z]) for z in ZONES}
    out["max_Y_over_Q"] = float(s["max_Y_over_Q"])
    out["max_sum_Y_2m_kN"] = float(s["max_sum_Y_2m_kN"])
    inside = (r.x_m >= r.measured_m[0]) & (r.x_m <= r.measured_m[1])
    dt = float(r.t_s[1] - r.t_s[0])
    q = lowpass(r.Q_N, dt)[inside]
    out["max_Q_kN"] = float(np.max(q)) / 1e3 if q.size else math.nan
    out["derailed"] = bool(r.derailed)
    out["simulated_s"] = float(r.t_s[-1])
    out["wall_s"] = float(r.wall_s)
    out["integrate_s"] = float(r.extra["integrate_s"])
    out["real_time_factor"] = float(r.t_s[-1]) / float(r.extra["integrate_s"])
    return out


def compare(ref: dict, new: dict) -> dict:
    """Relative differences (new - ref) / ref; a wear zone below 5 % of the total is compared
    to the total."""
    d = {}
    for z in ZONES:
        base = ref[z] if ref[z] >= 0.05 * ref["total"] else ref["total"]
        d[z] = (new[z] - ref[z]) / base if base > 0 else 0.0
    for k in MAXIMA:
        d[k] = (new[k] - ref[k]) / ref[k] if ref[k] > 0 else 0.0
    d["verdict_same"] = ref["derailed"] == new["derailed"]
    d["ok"] = (d["verdict_same"] and all(abs(d[z]) <= 0.01 for z in ZONES)
               and all(abs(d[k]) <= 0.05 for k in MAXIMA))
    return d


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--dt-qs", type=float, default=None, help="step of the quasi-static model")
    ap.add_argument("--creep", default="polach")
    ap.add_argument("--only", nargs="*", default=None)
    ap.add_argument("--track", default="track_heavy_rail", help="track of the fast model")
    ap.add_argument("--spin", default="dynamic", choices=("dynamic", "quasi-static"),
                    help="wheelset spin of the fast model")
    args = ap.parse_args()
    chosen = SCENARIOS[:2] if args.quick else SCENARIOS
    if args.only:
        chosen = tuple(c for c in SCENARIOS if c[0] in args.only)
    rows = []
    for name, fields in chosen:
        base = Scenario.from_dict({"creep": args.creep, **fields})
        if args.quick:
            base = replace(base, curve_length_m=min(base.curve_length_m, 100.0))
        ref_s = replace(base, track="track_flexible", wheelset_spin="dynamic")
        new_s = replace(base, track=args.track, wheelset_spin=args.spin)
        t = time.perf_counter()
        ref = figures(simulate(ref_s))
        new = figures(simulate(new_s, dt_s=args.dt_qs))
        d = compare(ref, new)
        dt_qs = args.dt_qs or scenario_dt_s(new_s)
        rows.append({"scenario": name, "reference": ref, "fast": new, "difference": d,
                     "dt_reference_s": scenario_dt_s(ref_s), "dt_fast_s": dt_qs})
        print(f"{name:20s} ({time.perf_counter() - t:.0f} s) "
              + " ".join(f"{z} {ref[z]:.2f}->{new[z]:.2f} ({100 * d[z]:+.2f} %)" for z in ZONES)
              + " | " + " ".join(f"{k} {ref[k]:.4g}->{new[k]:.4g} ({100 * d[k]:+.1f} %)"
                                 for k in MAXIMA)
              + f" | derailed {ref['derailed']}/{new['derailed']}"
              + f" | real time {ref['real_time_factor']:.1f}x -> "
                f"{new['real_time_factor']:.1f}x | {'ok' if d['ok'] else 'MISS'}", flush=True)
    print(json.dumps({"creep": args.creep, "quick": args.quick, "track": args.track,
                      "spin": args.spin, "rows": rows,
                      "all_ok": all(r["difference"]["ok"] for r in rows)}))


if __name__ == "__main__":
    main()
