"""A layout study fed by another simulator's results (a CSV file), not by railwear's own.

Run: python examples/csv_study.py [--quick] [--out DIR]. A team that already ran its curve in
SIMPACK, VAMPIRE or GENSYS writes one row per layout (superelevation, gauge, wear number, ...)
in its own column names; the study file's ``evaluator = "csv"`` maps them and railwear fits the
Kriging surrogate, finds the optimum and writes the report. Here the "other simulator" is a
stand-in: the analytic Branin problem (examples/branin.toml, known minimum) written to a CSV
with foreign column names, so that the result can be checked. Files in DIR: the CSV, the study
file, the study folder with its report (surrogate maps, optimal line, optimum).
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import railwear
from railwear.study.evaluators import BraninEvaluator
from railwear.study.pipeline import build_plan
from railwear.study.studyfile import loads_study

STUDY = """[study]
name = "csv_import"
evaluator = "{evaluator}"
seed = 1
description = "layout study on results imported from another simulator"
{evaluator_section}
[scenario]
radius_m = 375.0
speed_kmh = 51.0

[variables.superelevation_m]
min = 0.040
max = 0.120
levels = {n}

[variables.gauge_m]
min = 1.440
max = 1.460
levels = {n}
"""

CSV_EVALUATOR = """
[evaluator]
path = "other_simulator.csv"
responses = ["wear_number_N"]
columns = { wear_number_N = "Tgamma_N", superelevation_m = "cant_m", gauge_m = "gauge_m" }
"""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--out", default="out/csv_study")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    n = 11 if args.quick else 15
    # 1. the "other simulator": one row per planned layout, in its own column names
    other = BraninEvaluator()
    plan = build_plan(loads_study(STUDY.format(evaluator="branin", evaluator_section="", n=n)))
    with open(out / "other_simulator.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, ["cant_m", "gauge_m", "Tgamma_N"])
        w.writeheader()
        for e in plan:
            sv, gv = e.values["superelevation_m"], e.values["gauge_m"]
            w.writerow({"cant_m": repr(sv), "gauge_m": repr(gv),
                        "Tgamma_N": repr(other(e.case)["wear_number_N"])})
    # 2. the study on those results
    (out / "csv_study.toml").write_text(STUDY.format(evaluator="csv",
                                                     evaluator_section=CSV_EVALUATOR, n=n))
    spec = railwear.load_study(out / "csv_study.toml")
    summary = railwear.run_study(spec, out / "study", workers=1)
    from railwear.study.report import write_report

    report = write_report(out / "study")  # with the surrogate maps and the optimum
    best = summary["optimum"]
    print(f"{len(plan)} imported layouts; optimum S {best['superelevation_m']:.4f} m, "
          f"G {best['gauge_m']:.4f} m, wear number {best['wear_number_N']:.4f} "
          "(Branin's minimum 0.3979 at (0.0499, 1.4564), (0.0834, 1.4430), (0.1169, 1.4433))")
    print(f"written: {out / 'other_simulator.csv'}, {out / 'csv_study.toml'}, {report}")


if __name__ == "__main__":
    main()
