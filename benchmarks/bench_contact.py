"""Speed of the contact geometry: contact-table build and compiled lookup (issue 2 targets:
build of one table for both wheels over +-15 mm at 0.05 mm <= 0.5 s; one lookup <= 0.2 us).

Run: python benchmarks/bench_contact.py [--quick]. Prints its figures; the last line is JSON.
"""

from __future__ import annotations

import argparse
import json
import math
import time

import numpy as np
from numba import njit

from railwear.contact.geometry import WheelsetOnTrack, parse_rail_inclination
from railwear.contact.tables import build_contact_table, build_wheelset_tables, table_lookup
from railwear.profiles.standard import s1002_wheel, uic60e1_rail


@njit(cache=True)
def _lookup_loop(data, count, y0, dy, r0, dr, ys, rolls, out):
    total = 0.0
    for k in range(ys.size):
        n = table_lookup(data, count, y0, dy, r0, dr, ys[k], rolls[k], out)
        total += out[0, 0] + n
    return total


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true", help="fewer repetitions")
    args = ap.parse_args()
    reps = 3 if args.quick else 7
    geo = WheelsetOnTrack(s1002_wheel(), uic60e1_rail(), gauge_m=1.435,
                          rail_inclination_rad=parse_rail_inclination("1:40"))
    geo_lr = WheelsetOnTrack(s1002_wheel(), uic60e1_rail(), gauge_m=1.435,
                             rail_inclination_rad=parse_rail_inclination("1:40"),
                             wheel_radius_right_m=0.459)
    t0 = time.perf_counter()
    build_wheelset_tables(geo)  # first call: numba compile (or cache load)
    t_first = time.perf_counter() - t0

    def best(fn):
        ts = []
        for _ in range(reps):
            t = time.perf_counter()
            fn()
            ts.append(time.perf_counter() - t)
        return min(ts)

    # the case: both wheels over +-15 mm at 0.05 mm (with the 1 mrad roll nodes)
    t_15_same = best(lambda: build_wheelset_tables(geo, y_max_m=0.015, y_min_m=-0.015))
    t_15_two = best(lambda: (build_contact_table(geo_lr, 0, y_max_m=0.015, y_min_m=-0.015),
                             build_contact_table(geo_lr, 1, y_max_m=0.015, y_min_m=-0.015)))
    t_default = best(lambda: build_wheelset_tables(geo))
    table, _ = build_wheelset_tables(geo)
    rng = np.random.default_rng(1)
    n = 200_000 if not args.quick else 50_000
    ys = rng.uniform(-0.012, 0.012, n)
    rolls = rng.uniform(-0.008, 0.008, n)
    out = np.empty((table.data.shape[2], table.data.shape[3]))
    args_l = (table.data, table.count, table.y0, table.dy, table.roll0, table.droll)
    _lookup_loop(*args_l, ys[:10], rolls[:10], out)
    t_look = best(lambda: _lookup_loop(*args_l, ys, rolls, out)) / n
    t_rigid = best(lambda: [geo.rigid_contact(y) for y in np.linspace(-0.01, 0.01, 41)]) / 41
    res = {
        "first_call_s": round(t_first, 3),
        "table_build_pm15mm_identical_sides_s": round(t_15_same, 3),
        "table_build_pm15mm_two_sides_s": round(t_15_two, 3),
        "table_build_default_range_s": round(t_default, 3),
        "table_nodes_default": [int(table.count.shape[1]), int(table.count.shape[0])],
        "lookup_us": round(t_look * 1e6, 4),
        "rigid_contact_ms": round(t_rigid * 1e3, 3),
    }
    print(f"first call (compile or cache load):            {t_first:.3f} s")
    print(f"table build, both wheels, +-15 mm, 0.05 mm, 21 roll nodes: identical sides "
          f"{t_15_same:.3f} s (target 0.5 s), two different sides {t_15_two:.3f} s")
    print(f"table build, default range {table.y_range[0] * 1e3:.1f}..{table.y_range[1] * 1e3:.1f}"
          f" mm: {t_default:.3f} s")
    print(f"compiled lookup: {t_look * 1e6:.4f} us per call (target 0.2 us)")
    print(f"rigid contact solve: {t_rigid * 1e3:.3f} ms per lateral position")
    assert math.isfinite(t_look)
    print(json.dumps(res))


if __name__ == "__main__":
    main()
