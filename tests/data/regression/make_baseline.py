"""Record the Sgnss/Y25 baseline that tests/dynamics/test_declarative_vehicle.py holds the
kernel to: ``python tests/data/regression/make_baseline.py OUT.json [NOTE]``.

The cases and fields are those of ``sgnss_y25_prerefactor.json`` (recorded at 82b7371, before
the vehicle became data); a baseline is a change detector of railwear against itself, recorded
whenever the physics changes on purpose, never to make a test pass.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from railwear.dynamics.simulate import simulate
from railwear.scenario import Scenario

HERE = Path(__file__).parent


def record(scenario: dict) -> dict:
    r = simulate(Scenario.from_dict(scenario))
    s = r.summary()
    ins = r._inside()
    return {"scenario": r.scenario.to_dict(), "wear_number_N": s["wear_number_N"],
            "max_Y_over_Q": s["max_Y_over_Q"], "max_sum_Y_2m_kN": s["max_sum_Y_2m_kN"],
            "leading_wheelset": s["leading_wheelset"],
            "mean_Q_N": r.Q_N[ins].mean(axis=0).tolist(),
            "mean_Y_N": r.Y_N[ins].mean(axis=0).tolist(),
            "mean_lateral_mm": [w["mean_lateral_mm"] for w in s["wheelsets"]],
            "mean_attack_outward_mrad": [w["mean_attack_outward_mrad"] for w in s["wheelsets"]],
            "wall_s": r.wall_s}


def main() -> None:
    out = Path(sys.argv[1])
    note = sys.argv[2] if len(sys.argv) > 2 else ""
    old = json.loads((HERE / "sgnss_y25_prerefactor.json").read_text())
    commit = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True,
                            cwd=HERE).stdout.strip()
    dirty = subprocess.run(["git", "status", "--porcelain", "src"], capture_output=True,
                           text=True, cwd=HERE).stdout.strip()
    res = {"commit": commit + (" + uncommitted changes in src" if dirty else ""), "note": note,
           # the guided Y25 of these cases is sgnss_y25_guided since issue 20
           "cases": {name: record({**c["scenario"], "vehicle": "sgnss_y25_guided"})
                     for name, c in old["cases"].items()}}
    out.write_text(json.dumps(res, indent=1) + "\n")


if __name__ == "__main__":
    main()
