"""``railwear study run | status | report``: the layout study from the command line.

- ``railwear study run STUDY.toml --out DIR [--quick] [--workers N] [--scheduler ADDR]``
  (or ``--problem branin`` instead of a study file) runs or resumes the study; only the cases
  missing from ``DIR/cases.sqlite`` are computed. SIGTERM / Ctrl-C stop it cleanly (exit 130);
  every finished case is kept.
- ``railwear study status DIR [--json]`` prints done / failed / pending.
- ``railwear study report DIR`` writes ``DIR/report/index.html`` and its PNG figures.
- ``railwear study crosscheck DIR --against OTHER`` checks the surrogates of DIR against every
  finished case of OTHER (e.g. an adaptive study against the full grid).
"""

from __future__ import annotations

import argparse
import json
import signal
import sys
from pathlib import Path
from typing import Any

from railwear.errors import InputError


def register(subparsers: Any) -> None:
    p = subparsers.add_parser(
        "study", help="layout study: sampling, sweep, Kriging surrogate, PSO, report",
        description="Track layout study: sampling plan, resumable parallel sweep, Kriging "
                    "surrogate, constrained PSO and report.")
    sub = p.add_subparsers(dest="study_command", metavar="STUDY_COMMAND")
    sub.required = True

    r = sub.add_parser("run", help="run or resume a study",
                       description="Run or resume a study: only the cases missing from the "
                                   "store are computed.")
    r.add_argument("study", nargs="?", help="study file (TOML)")
    r.add_argument("--problem", help="run a built-in analytic study instead of a study file "
                                     "(branin, branin-constrained)")
    r.add_argument("--out", required=True, help="study folder (created if absent)")
    r.add_argument("--quick", action="store_true", help="apply the study's [quick] sizes")
    r.add_argument("--workers", type=int, default=None,
                   help="worker processes (default: CPU cores; 1 = serial in this process)")
    r.add_argument("--scheduler", default=None,
                   help="Dask scheduler address tcp://host:port, or 'local' to start a local "
                        "Dask cluster of --workers processes")
    r.add_argument("--retry-failed", action="store_true",
                   help="recompute the cases recorded as failed")
    r.add_argument("--no-progress", action="store_true", help="no progress bar")
    r.add_argument("--report", action="store_true", help="also write the report")
    r.set_defaults(func=cmd_run)

    s = sub.add_parser("status", help="done / failed / pending cases of a study folder")
    s.add_argument("dir", help="study folder")
    s.add_argument("--json", action="store_true", help='print {"done", "failed", "pending"}')
    s.set_defaults(func=cmd_status)

    rep = sub.add_parser("report", help="write the HTML report and PNG figures")
    rep.add_argument("dir", help="study folder")
    rep.set_defaults(func=cmd_report)

    x = sub.add_parser("crosscheck", help="a study's surrogates against another study's cases",
                       description="Refit the surrogates of the study in DIR from its finished "
                       "cases and compare them with every finished sample case of the study in "
                       "--against (e.g. an adaptive study against the full grid).")
    x.add_argument("dir", help="study folder whose surrogates are checked")
    x.add_argument("--against", required=True, help="study folder whose cases are the truth")
    x.add_argument("--response", action="append", default=None,
                   help="response to check (repeatable; default: the objective)")
    x.add_argument("--force", action="store_true",
                   help="compare even when the studies' evaluators or input files differ "
                   "(the differences are listed)")
    x.add_argument("--json", action="store_true", help="print one JSON object")
    x.set_defaults(func=cmd_crosscheck)

    i = sub.add_parser("init", help="write a study file for your own curve",
                       description="Write a layout-study file for a curve of radius R at speed "
                       "V: the cant range about the equilibrium cant, the gauge range, the "
                       "wear objective and the EN 14363 constraints, no published values "
                       "(railwear.study.template).")
    i.add_argument("--radius-m", type=float, required=True, help="curve radius [m], 50-100000")
    i.add_argument("--speed-kmh", type=float, required=True, help="speed [km/h], (0, 200]")
    i.add_argument("--vehicle", default="sgnss_y25",
                   help="bundled vehicle or vehicle file (default sgnss_y25)")
    i.add_argument("--name", default=None, help="study name (default curve_R<R>_V<V>)")
    i.add_argument("--out", required=True, help="the study file to write (refused if it exists)")
    i.set_defaults(func=cmd_init)

    c = subparsers.add_parser(
        "calibrate", help="calibrate vehicle parameters against published results",
        description="Calibrate vehicle parameters (each inside its physical range) against "
                    "published targets, with held-out targets that never enter the fit "
                    "(railwear.study.calibrate). Resumable: only missing cases are computed.")
    c.add_argument("calibration", help="calibration file (TOML)")
    c.add_argument("--out", required=True, help="calibration folder (created if absent)")
    c.add_argument("--quick", action="store_true", help="apply the file's [quick] sizes")
    c.add_argument("--workers", type=int, default=None,
                   help="worker processes (default: CPU cores; 1 = serial in this process)")
    c.add_argument("--no-progress", action="store_true", help="no progress output")
    c.set_defaults(func=cmd_calibrate)


def _install_stop_handlers() -> list[tuple[int, Any]]:
    """SIGINT and SIGTERM stop a run the same way: the running case is not recorded, exit 130
    (``railwear.study.runners.request_stop``)."""
    from railwear.study import runners

    runners.STOP_REQUESTED = False
    request_stop = runners.request_stop
    old = []
    for sig in (signal.SIGINT, signal.SIGTERM):
        old.append((sig, signal.signal(sig, request_stop)))
    return old


def _restore(old: list[tuple[int, Any]]) -> None:
    for sig, handler in old:
        signal.signal(sig, handler)


def cmd_init(args: argparse.Namespace) -> int:
    from pathlib import Path

    from railwear.study.template import study_template

    out = Path(args.out)
    if out.exists():
        raise InputError(f"--out: {str(out)!r} exists; give a new file name")
    if out.suffix != ".toml":
        raise InputError(f"--out: {str(out)!r} must end in .toml")
    text = study_template(args.radius_m, args.speed_kmh, vehicle=args.vehicle, name=args.name)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text)
    print(f"study file written: {out}")
    return 0


def cmd_run(args: argparse.Namespace) -> int:
    from railwear.study.pipeline import run_study
    from railwear.study.problems import builtin_study
    from railwear.study.studyfile import load_study

    if args.workers is not None and args.workers < 1:
        raise InputError(f"--workers: {args.workers} is outside the allowed range [1, inf)")
    if bool(args.study) == bool(args.problem):
        raise InputError("study run: give either a study file or --problem NAME (not both)")
    spec = (builtin_study(args.problem, quick=args.quick) if args.problem
            else load_study(args.study, quick=args.quick))
    old = _install_stop_handlers()
    try:
        summary = run_study(spec, args.out, workers=args.workers, scheduler=args.scheduler,
                            progress=not args.no_progress, retry_failed=args.retry_failed,
                            command=" ".join(sys.argv))
    except KeyboardInterrupt:
        print(f"railwear study run: interrupted; finished cases are stored in {args.out}; "
              "run the same command again to resume", file=sys.stderr)
        return 130
    finally:
        _restore(old)
    o = summary.get("optimum", {})
    print(f"study {spec.name}: {summary['n_cases']} cases, {summary['n_failed']} failed; "
          f"summary in {Path(args.out) / 'summary.json'}")
    if not o or o.get("level") is None:
        print(f"railwear study run: no optimum: {summary['n_failed']} of {summary['n_cases']} "
              f"cases failed and too few finished to fit a surrogate; see 'railwear study "
              f"status {args.out}' for the errors", file=sys.stderr)
        return 1
    if o:
        vals = ", ".join(f"{v.name} = {o.get(v.name)}" for v in spec.variables)
        print(f"optimum ({o.get('level')}): {vals}, {spec.objective} = {o.get(spec.objective)}"
              f" (surrogate), feasible: {o.get('feasible')}")
    if args.report:
        from railwear.study.report import write_report

        print(f"report written to {write_report(args.out)}")
    return 0


def cmd_calibrate(args: argparse.Namespace) -> int:
    from railwear.study.calibrate import load_calibration, run_calibration

    if args.workers is not None and args.workers < 1:
        raise InputError(f"--workers: {args.workers} is outside the allowed range [1, inf)")
    spec = load_calibration(args.calibration, quick=args.quick)
    old = _install_stop_handlers()
    try:
        res = run_calibration(spec, args.out, workers=args.workers,
                              progress=not args.no_progress, command=" ".join(sys.argv))
    except KeyboardInterrupt:
        print(f"railwear calibrate: interrupted; finished cases are stored in {args.out}; run "
              "the same command again to resume", file=sys.stderr)
        return 130
    finally:
        _restore(old)
    kept = [p["path"] for p in res["parameters"] if p["kept"]]
    print(f"calibration {spec.name}: kept {', '.join(kept) or 'no parameter'}; misfit (RMS "
          f"relative error of the fit targets) {res['misfit_fit']['base']:.3f} -> "
          f"{res['misfit_fit']['calibrated']:.3f} ({spec.model}), "
          f"{res['misfit_fit']['confirm_calibrated']:.3f} ({spec.confirm_model})")
    print(f"{'target':<28} {'role':<8} {'value':>9} {'calibrated':>11} {'error':>8}")
    for row in res["fit_table"]:
        v = row[f"{spec.confirm_model}_confirm_calibrated"]
        e = row[f"{spec.confirm_model}_confirm_calibrated_error_rel"]
        print(f"{row['target']:<28} {row['role']:<8} {row['value']:>9.4g} "
              f"{v if v is None else format(v, '.4g'):>11} "
              f"{'' if e is None else format(100 * e, '+.1f') + ' %':>8}")
    print(f"calibrated parameter file: {res['calibrated_file']}; fit table: "
          f"{Path(args.out) / 'fit_table.csv'}")
    return 0


def status_counts(folder: str | Path) -> dict[str, Any]:
    """``{"done", "failed", "pending"}`` of a study folder, plus per-role detail."""
    from railwear.study.pipeline import read_planned_cases, stale_entries
    from railwear.study.store import STORE_NAME, CaseStore

    plan = read_planned_cases(folder)
    if not (Path(folder) / STORE_NAME).is_file():
        raise InputError(f"study folder {str(folder)!r}: no {STORE_NAME}")
    with CaseStore(folder, readonly=True) as store:
        keys = list(dict.fromkeys(e.key for e in plan))
        total = store.status_of(keys)
        roles: dict[str, dict[str, int]] = {}
        for role in dict.fromkeys(e.role for e in plan):
            roles[role] = store.status_of(e.key for e in plan if e.role == role)
        rows = store.finished(keys)
    failed = [(k, r.error) for k, r in rows.items() if r.status == "failed"]
    stale = stale_entries(plan)
    changed = sorted({c for _, cs in stale for c in cs})
    return {"total": total, "roles": roles, "failed": failed,
            "stale": {"cases": len({e.key for e, _ in stale}), "inputs": changed}}


def cmd_status(args: argparse.Namespace) -> int:
    st = status_counts(args.dir)
    if args.json:
        print(json.dumps({**st["total"], "stale": st["stale"]["cases"]}))
        return 0
    t = st["total"]
    print(f"{args.dir}: {t['done']} done, {t['failed']} failed, {t['pending']} pending")
    if st["stale"]["cases"]:
        print(f"  {st['stale']['cases']} planned cases no longer match their input files "
              f"(changed: {', '.join(st['stale']['inputs'])}); their stored results belong to "
              "the old inputs, the next run computes them anew")
    for role, c in st["roles"].items():
        print(f"  {role:<11} {c['done']} done, {c['failed']} failed, {c['pending']} pending")
    for key, err in st["failed"][:20]:
        print(f"  failed {key}: {err}")
    if len(st["failed"]) > 20:
        print(f"  ... and {len(st['failed']) - 20} more failed cases")
    return 0


def cmd_crosscheck(args: argparse.Namespace) -> int:
    from railwear.study.pipeline import crosscheck

    for d in (args.dir, args.against):
        if not (Path(d) / "study.json").is_file():
            raise InputError(f"study folder {d!r}: no study.json (not a study folder)")
    res = crosscheck(args.dir, args.against, args.response, force=args.force)
    if args.json:
        print(json.dumps(res, indent=1))
        return 0
    for d in res["differences"]:
        print(f"warning: {args.against} differs in {d}")
    for level, rs in res["by_level"].items():
        for r, q in rs.items():
            b = q["best_simulated"]
            print(f"{level} {r}: {q['n_layouts']} layouts of {args.against}; surrogate of "
                  f"{q['n_fit_points']} points within {100 * q['max_abs_rel_error']:.2f} % "
                  f"(RMS {100 * q['rms_rel_error']:.2f} %); best simulated {b[r]:g} at "
                  + ", ".join(f"{k} {v:g}" for k, v in b.items() if k not in (r, "surrogate"))
                  + f" (surrogate there {b['surrogate']:g})")
        if not rs:
            print(f"{level}: no finished layouts of {args.against}")
    return 0


def cmd_report(args: argparse.Namespace) -> int:
    from railwear.study.report import write_report

    path = write_report(args.dir)
    print(f"report written to {path}")
    return 0
