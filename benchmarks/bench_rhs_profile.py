"""Where the time of a simulation goes (issue 10 item 4, "measure first").

Run: python benchmarks/bench_rhs_profile.py [--quick]. Prints its figures; the last line is JSON.

On the study's normal track (375 m, 51 km/h, S 0.080 m, G 1.440 m, 1:40) it measures, at the
steady curving state with the friction released (railwear.dynamics.curving, which equals the
mean state on irregular track):

- one right-hand-side evaluation (compiled ``model.rhs``) with each creep model, and the cost
  of the RK4 step (4 evaluations) against the simulation's steps per wall second;
- its parts, each kernel timed alone on the inputs of that state: the contact-table lookups
  (8 wheels per evaluation), the creep-force calls (one per contact patch), and the rest
  (force elements, track, assembly) as the difference;
- the stiffest modes of the linearised model (railwear.dynamics.modes): an explicit RK4 is
  stable for dt |lambda| below about 2.8, which sets the step that the modes allow.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np
from numba import njit

from railwear.contact.fastrip import fastrip_forces
from railwear.contact.fastsim import fastsim_forces
from railwear.contact.polach import polach_forces_kalker
from railwear.contact.tables import table_lookup_fields
from railwear.conventions import CreepModel
from railwear.dynamics import model as m
from railwear.dynamics.curving import steady_curving
from railwear.dynamics.modes import linear_modes
from railwear.dynamics.simulate import DEFAULT_DT_S
from railwear.scenario import Scenario


@njit(cache=True)
def _rhs_loop(n, x, dxdt, P, L, mass, bi, bf, oi, of, wi, ei, ef, lx, lk, ls, lg, cs, ix0, idx,
              itab, tL, cL, tR, cR, tg, tp, s0, rec, work, cand):
    for _ in range(n):
        m.rhs(0.0, x, dxdt, P, L, mass, bi, bf, oi, of, wi, ei, ef, lx, lk, ls, lg, cs, ix0, idx,
              itab, tL, cL, tR, cR, tg, tp, s0, rec, False, work, cand)
    return dxdt[0]


@njit(cache=True)
def _lookup_loop(n, data, count, y0, dy, r0, dr, ys, rolls, out, fields):
    acc = 0
    for _ in range(n):
        for k in range(ys.size):
            acc += table_lookup_fields(data, count, y0, dy, r0, dr, ys[k], rolls[k], out, fields)
    return acc


@njit(cache=True)
def _creep_loop(n, model, a, b, fn, g, nu, mu, xi, eta, phi, c11, c22, c23, nx, ny):
    s = 0.0
    for _ in range(n):
        for k in range(a.size):
            if model == 0:
                fx, fy, mz = polach_forces_kalker(a[k], b[k], fn[k], g, mu, xi[k], eta[k], phi[k],
                                                  1.0, 1.0, c11[k], c22[k], c23[k])
            elif model == 1:
                fx, fy, mz = fastsim_forces(a[k], b[k], fn[k], g, nu, mu, xi[k], eta[k], phi[k],
                                            nx, ny, False)
            else:
                fx, fy, mz = fastrip_forces(a[k], b[k], fn[k], g, nu, mu, xi[k], eta[k], phi[k],
                                            nx, ny)
            s += fx + fy + mz
    return s


def _time(f, *args, reps: int) -> float:
    f(1, *args)  # compile / warm
    t = time.perf_counter()
    f(reps, *args)
    return (time.perf_counter() - t) / reps


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true", help="fewer repetitions")
    args = ap.parse_args()
    reps = 2000 if args.quick else 20000
    res: dict = {}
    base = steady_curving(Scenario(creep="fast"), friction="released")
    x = base.state.copy()
    model = base.model
    a = model.args
    L = base.layout
    dxdt, rec, work, cand = m.scratch(L)
    # the contact patches of the state (all wheels: record pass of the rhs, leading wheelset's
    # patch slots plus the wheel loads of the others)
    m.rhs(0.0, x, dxdt, *a, rec, True, work, cand)
    patch = rec[L.rec_patch:L.rec_patch + 2 * m.NC * m.NPF].reshape(2 * m.NC, m.NPF)
    on = patch[:, m.PF_N] > 0.0
    n_patches_lead = int(np.count_nonzero(on))
    res["patches_leading_wheelset"] = n_patches_lead
    for cm in CreepModel:
        name, code = cm.label, float(cm)
        if cm is CreepModel.LINEAR:
            continue
        args_c = model.with_param(m.P_CREEP, code).args
        t = _time(_rhs_loop, x, dxdt, *args_c, rec, work, cand, reps=max(reps // 10, 50))
        res[f"rhs_{name}_us"] = round(t * 1e6, 2)
        res[f"rk4_step_{name}_us"] = round(4 * t * 1e6, 2)
    # lookups: the 8 wheels' table coordinates of the state
    ys, rolls = [], []
    for w in range(4):
        for side in range(2):
            sg = 1.0 if side == 0 else -1.0
            ys.append(sg * (x[L.ws + 4 * w] - x[L.tr + 7 * w + 2 * side]))
            rolls.append(sg * x[L.ws + 4 * w + 2])
    from railwear.contact.tables import taping_point

    y_rel = []
    geo = model.table_geometry
    for k in range(8):
        yr, _ = taping_point(ys[k], model.params[m.P_R0], rolls[k], model.params[m.P_YTAPE],
                             model.params[m.P_R0])
        y_rel.append(yr)
    out = np.empty((m.NC, m.NCAND_COLS))
    t_lookup = _time(_lookup_loop, model.table_left, model.count_left, geo[0, 0],
                     geo[0, 1], geo[0, 2], geo[0, 3],
                     np.array(y_rel), np.array(rolls), out, m.DYN_FIELDS, reps=reps)
    res["lookups_per_rhs_us"] = round(t_lookup * 1e6, 2)
    # creep calls on the leading wheelset's patches, scaled to the vehicle's 8 wheels
    pa = patch[on]
    a_, b_ = pa[:, m.PF_A], pa[:, m.PF_B]
    fn = pa[:, m.PF_N]
    xi, eta, phi = pa[:, m.PF_XI], pa[:, m.PF_ETA], pa[:, m.PF_PHI]
    from railwear.contact.kalker import kalker_coefficients

    c = np.array([kalker_coefficients(ai / bi, model.params[m.P_NU])[:3] for ai, bi in zip(a_, b_,
                                                                                  strict=True)])
    per_vehicle = 4.0  # 4 wheelsets, the leading one's patches as a stand-in for each
    P = model.params
    for cm in (CreepModel.POLACH, CreepModel.FASTSIM, CreepModel.FASTRIP):
        code, name = int(cm), cm.label
        t = _time(_creep_loop, code, a_, b_, fn, P[m.P_GMOD], P[m.P_NU], P[m.P_MU], xi,
                  eta, phi, c[:, 0], c[:, 1], c[:, 2], int(P[m.P_FNX]), int(P[m.P_FNY]),
                  reps=reps // 10 if code else reps)
        res[f"creep_{name}_per_rhs_us"] = round(per_vehicle * t * 1e6, 2)
    for name in ("polach", "fastsim", "fastrip"):
        rest = res[f"rhs_{name}_us"] - res["lookups_per_rhs_us"] - res[f"creep_{name}_per_rhs_us"]
        res[f"rest_{name}_us"] = round(rest, 2)
    # steps: the default step and the real-time factor it allows at best
    V = 51 / 3.6
    res["default_dt_s"] = DEFAULT_DT_S
    for name in ("polach", "fastsim", "fastrip"):
        res[f"bound_real_time_factor_{name}"] = round(
            DEFAULT_DT_S / (res[f"rk4_step_{name}_us"] * 1e-6), 1)
    # the stiffest modes
    modes = linear_modes(x, model, V)
    lam = sorted(modes, key=lambda md: -abs(md.eigenvalue))[:5]
    res["stiffest_modes"] = [{"abs_lambda_1ps": round(abs(md.eigenvalue), 0),
                              "frequency_hz": round(md.frequency_hz, 1),
                              "dominant": md.dominant[0][0]} for md in lam]
    res["rk4_stable_dt_s"] = 2.8 / abs(lam[0].eigenvalue)
    print(f"state: normal track, friction released; {n_patches_lead} contact patches on the "
          "leading wheelset")
    for name in ("polach", "fastsim", "fastrip"):
        print(f"{name:8s}: rhs {res[f'rhs_{name}_us']:.1f} us = lookups "
              f"{res['lookups_per_rhs_us']:.1f} + creep {res[f'creep_{name}_per_rhs_us']:.1f} + "
              f"force elements, track, assembly {res[f'rest_{name}_us']:.1f} us; RK4 step "
              f"{res[f'rk4_step_{name}_us']:.1f} us -> at dt = {DEFAULT_DT_S:g} s at most "
              f"{res[f'bound_real_time_factor_{name}']:.0f}x real time")
    print("stiffest modes: " + "; ".join(
        f"|lambda| {d['abs_lambda_1ps']:.0f} 1/s ({d['frequency_hz']} Hz, {d['dominant']})"
        for d in res["stiffest_modes"]))
    print(f"explicit RK4 stability limit 2.8 / |lambda|max = {res['rk4_stable_dt_s']:.2e} s "
          f"(default step {DEFAULT_DT_S:g} s)")
    res["rk4_stable_dt_s"] = float(f"{res['rk4_stable_dt_s']:.3e}")
    print(json.dumps(res))


if __name__ == "__main__":
    main()
