"""A study's cases as a flat table (one record per planned case), for analysis outside railwear.

``case_table(folder)`` joins the plan (``plan.json``: role, factor level, variable values) with
the case store (``cases.sqlite``: status, responses, wall time, version) of a study folder;
``cases_dataframe(folder)`` is the same as a pandas DataFrame. Read-only: a running study is
not disturbed.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from railwear.dataframes import to_dataframe
from railwear.study.records import PlannedCase
from railwear.study.store import CaseStore, read_plan


def case_table(folder: str | Path) -> list[dict[str, Any]]:
    """One flat record per planned case of the study in ``folder``: ``key``, ``role``
    (sample, validation, comparison, ...), ``level`` (factor level label), ``name``, the
    variable values, ``status`` (done, failed, pending), ``wall_s``, ``railwear_version``,
    ``error`` and every scalar response (wear numbers per zone as ``wear_<zone>_N``, the
    safety maxima, ...) under its own name."""
    plan = [PlannedCase.from_dict(e) for e in read_plan(folder)]
    with CaseStore(folder, readonly=True) as store:
        rows = store.finished(e.key for e in plan)
    out = []
    for e in plan:
        rec: dict[str, Any] = {"key": e.key, "role": e.role, "level": e.level, "name": e.name}
        rec.update(e.values)
        row = rows.get(e.key)
        rec["status"] = row.status if row else "pending"
        rec["wall_s"] = row.wall_s if row else None
        rec["railwear_version"] = row.railwear_version if row else None
        rec["error"] = row.error if row else None
        for k, v in ((row.responses if row else None) or {}).items():
            if isinstance(v, int | float | str | bool) or v is None:
                rec[k] = v
        out.append(rec)
    return out


def cases_dataframe(folder: str | Path) -> Any:
    """:func:`case_table` as a ``pandas.DataFrame``."""
    return to_dataframe(case_table(folder))
