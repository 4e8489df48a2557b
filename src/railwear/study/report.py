"""``railwear study report DIR``: a self-contained HTML page and PNG figures of a study.

Per discrete-factor level (rail inclination): the maps of every modelled response (the study's
Fig. 10/11: inner tread, outer tread, outer flange, total wear number, Y/Q, lateral force), the
RMSE map of the objective (Fig. 12), the optimal line and region on the objective map (Fig. 13);
then the validation table (Table 2), the optimum with its brute-force check and re-simulation,
the normal-vs-optimised comparison (Table 3) with the wear distribution over the wheel profile
(Fig. 14, only when the comparison cases carry a contact-patch history), the failed cases and
the provenance of every number (case keys, versions, seeds, study hash).

The report only reads the study folder (summary.json, maps_*.npz, cases.sqlite, history/);
nothing is recomputed except the wear distribution from stored patch histories.
"""

from __future__ import annotations

import base64
import html
import json
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np

from railwear.errors import InputError
from railwear.study.folder_data import inside_folder, load_numeric_npz
from railwear.study.history import read_history
from railwear.study.pipeline import load_summary
from railwear.study.records import StudySummary
from railwear.study.store import STORE_NAME, CaseStore
from railwear.study.traffic import DEFAULT_MAX_CANT_DEFICIENCY_MM, DEFAULT_MAX_CANT_EXCESS_MM
from railwear.study.wear_profiles import rail_wear_profiles, wear_profiles

LABELS = {
    "wear_inner_tread_N": "inner tread wear number [N]",
    "wear_outer_tread_N": "outer tread wear number [N]",
    "wear_outer_flange_N": "outer flange wear number [N]",
    "wear_number_N": "total wear number [N]",
    "max_Y_over_Q": "max derailment quotient Y/Q [-]",
    "max_sum_Y_2m_kN": "max lateral force sum-Y 2 m [kN]",
    "sum_Y_limit_kN": "lateral force limit 10 + P0/3 [kN]",
    "sum_Y_ratio": "sum-Y 2 m / (10 + P0/3) [-]",
    "max_delta_Q_over_Q": "max wheel unloading dQ/Q0 [-]",
    "superelevation_m": "superelevation S [m]",
    "gauge_m": "gauge G [m]",
}

_CSS = """body{font-family:sans-serif;max-width:1200px;margin:auto;padding:1em;color:#222}
table{border-collapse:collapse;margin:.5em 0 1.5em}td,th{border:1px solid #bbb;padding:2px 6px;
font-size:90%;text-align:right}th{background:#eee}td.l,th.l{text-align:left}
img{max-width:100%}.note{color:#a33}.small{font-size:85%;color:#555}"""


def _label(name: str) -> str:
    return LABELS.get(name, name)


#: design variables in metres are shown in millimetres (engineering units, issue 22 item 3)
_MM_LABELS = {"superelevation_m": "superelevation S [mm]", "gauge_m": "gauge G [mm]"}


def _var_label(name: str) -> str:
    """Column label of a design variable: in mm where it is a length in metres."""
    if name in _MM_LABELS:
        return _MM_LABELS[name]
    return f"{name[:-2]} [mm]" if name.endswith("_m") else _label(name)


def _var_value(name: str, x: Any) -> str:
    """A design variable's value as shown: mm with 0.1 mm where it is a length in metres."""
    if not isinstance(x, int | float) or isinstance(x, bool):
        return _fmt(x)
    return f"{x * 1e3:.1f}" if name.endswith("_m") else _fmt(x)


def _resp_value(name: str, x: Any) -> str:
    """A response's value as shown, with one rounding per kind: forces and wear numbers to
    0.01 N / kN, quotients and ratios to 0.001."""
    if not isinstance(x, int | float) or isinstance(x, bool):
        return _fmt(x)
    if name.endswith(("_N", "_kN")):
        return f"{x:.2f}"
    if "over" in name or name.endswith("ratio"):
        return f"{x:.3f}"
    return _fmt(x)


def _fmt(x: Any, nd: int = 4) -> str:
    if x is None:
        return "-"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, int | float):
        return f"{x:.{nd}g}"
    return html.escape(str(x))


def _table(header: list[str], rows: list[list[Any]], left: int = 1) -> str:
    h = "".join(f"<th class='l'>{html.escape(c)}</th>" if i < left else
                f"<th>{html.escape(c)}</th>" for i, c in enumerate(header))
    body = []
    for r in rows:
        body.append("<tr>" + "".join(
            f"<td class='l'>{_fmt(c)}</td>" if i < left else f"<td>{_fmt(c)}</td>"
            for i, c in enumerate(r)) + "</tr>")
    return f"<table><tr>{h}</tr>{''.join(body)}</table>"


def _img(path: Path) -> str:
    data = base64.b64encode(path.read_bytes()).decode()
    return f"<p><img alt='{html.escape(path.name)}' src='data:image/png;base64,{data}'></p>"


# --------------------------------------------------------------------------- figures
def _plt() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _label_axes(ax: Any, variables: list[str]) -> None:
    """Axis labels of a design-space map; lengths in metres are shown in millimetres."""
    from matplotlib.ticker import FuncFormatter

    for axis, name in ((ax.xaxis, variables[0]), (ax.yaxis, variables[1])):
        axis.set_label_text(_var_label(name))
        if name.endswith("_m"):
            axis.set_major_formatter(FuncFormatter(lambda v, _pos: f"{v * 1e3:g}"))


def _feasible_part(maps: dict[str, np.ndarray]) -> np.ndarray:
    """The optimal line with its infeasible points replaced by NaN (gaps in the plot)."""
    line = np.array(maps["line"], float)
    line[~maps["line_feasible"].astype(bool)] = np.nan
    return line


def plot_maps(maps: dict[str, np.ndarray], responses: list[str], variables: list[str],
              title: str, out_png: Path) -> Path:
    """Filled contour maps of the surrogate of each response (Fig. 10/11), with the training
    sites (dots), the optimal region (white outline) and the optimal line (red); a response
    constant over the design space (an all-zero wear zone, the sum-Y limit) keeps its panel,
    which says so and gives the value."""
    plt = _plt()
    shown = [r for r in responses if f"mean__{r}" in maps]
    n = max(1, len(shown))
    ncol = 3 if n > 4 else min(n, 2)
    nrow = int(np.ceil(n / ncol))
    fig, axs = plt.subplots(nrow, ncol, figsize=(5.0 * ncol, 3.9 * nrow), squeeze=False)
    for ax in axs.ravel()[n:]:
        ax.axis("off")
    a0, a1 = maps["axis0"], maps["axis1"]
    for ax, r in zip(axs.ravel(), shown, strict=False):
        z = maps[f"mean__{r}"]
        if not np.ptp(z) > 1e-12 * max(1.0, float(np.max(np.abs(z)))):
            # a constant (or all-zero) response keeps its panel and says so (issue 22 item 3)
            value = _resp_value(r, float(z.flat[0]))
            ax.text(0.5, 0.5, f"constant over the design space:\n{value}", ha="center",
                    va="center", transform=ax.transAxes, fontsize=10)
            ax.set_title(_label(r), fontsize=10)
            _label_axes(ax, variables)
            ax.set_xlim(float(a0[0]), float(a0[-1]))
            ax.set_ylim(float(a1[0]), float(a1[-1]))
            continue
        cs = ax.contourf(a0, a1, z, levels=20, cmap="viridis")
        fig.colorbar(cs, ax=ax)
        tr = maps["train"]
        if len(tr):
            ax.plot(tr[:, 0], tr[:, 1], ".", color="w", ms=2, alpha=0.6)
        reg = maps["region"].astype(float)
        if reg.max() > 0.5:  # the optimal region and line on every map
            ax.contour(a0, a1, reg, levels=[0.5], colors="w", linewidths=1.2)
        if len(maps["line"]):
            ax.plot(*_feasible_part(maps).T, "-", color="r", lw=1.0)
        ax.set_title(_label(r), fontsize=10)
        _label_axes(ax, variables)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(out_png, dpi=90)
    plt.close(fig)
    return out_png


def plot_rmse(maps: dict[str, np.ndarray], response: str, variables: list[str], title: str,
              out_png: Path) -> Path:
    """sqrt(MSE) of the objective's predictor over the design space (Fig. 12)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 4.5))
    z = maps[f"rmse__{response}"]
    cs = ax.contourf(maps["axis0"], maps["axis1"], z, levels=20, cmap="magma")
    fig.colorbar(cs, ax=ax, label=f"RMSE of {_label(response)}")
    tr = maps["train"]
    if len(tr):
        ax.plot(tr[:, 0], tr[:, 1], "+", color="c", ms=4)
    _label_axes(ax, variables)
    ax.set_title(title)
    fig.tight_layout()
    fig.savefig(out_png, dpi=90)
    plt.close(fig)
    return out_png


def plot_optimal(maps: dict[str, np.ndarray], response: str, variables: list[str], title: str,
                 out_png: Path) -> Path:
    """Objective map with the infeasible area, the optimal region, the optimal line and the
    optimum (Fig. 13)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.5, 4.8))
    a0, a1 = maps["axis0"], maps["axis1"]
    cs = ax.contourf(a0, a1, maps[f"mean__{response}"], levels=20, cmap="viridis")
    fig.colorbar(cs, ax=ax, label=_label(response))
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    proxies = []
    feas = maps["feasible"].astype(float)
    if feas.min() < 0.5:
        ax.contourf(a0, a1, feas, levels=[-0.5, 0.5], colors="none", hatches=["//"])
        ax.contour(a0, a1, feas, levels=[0.5], colors="k", linewidths=1.0)
        proxies.append(Patch(facecolor="none", edgecolor="k", hatch="//",
                             label="infeasible (a constraint violated); black: its boundary"))
    reg = maps["region"].astype(float)
    if reg.max() > 0.5:
        ax.contourf(a0, a1, reg, levels=[0.5, 1.5], colors=["w"], alpha=0.35)
        ax.contour(a0, a1, reg, levels=[0.5], colors="w", linewidths=1.5)
        proxies.append(Patch(facecolor=(1, 1, 1, 0.35), edgecolor="w",
                             label="optimal region (white outline)"))
    line = maps["line"]
    if len(line):
        ok = maps["line_feasible"]
        # drawn over the frame (clip_on=False): an optimal line on a bound of the design space
        # (a cant range edge) stays visible
        ax.plot(*_feasible_part(maps).T, "-", color="r", lw=2.5, label="optimal line (PSO)",
                clip_on=False, zorder=5)
        if np.any(~ok):
            ax.plot(np.full(int((~ok).sum()), a0[0]), line[~ok, 1], ">", color="0.3", ms=4,
                    label="gauge without a feasible layout", clip_on=False, zorder=5)
    o = maps["optimum"]
    ax.plot([o[0]], [o[1]], "*", color="gold", mec="k", ms=14, label="optimum", clip_on=False,
            zorder=6)
    handles, _labels = ax.get_legend_handles_labels()
    handles += proxies or [Line2D([], [], ls="none", label="no constraint active")]
    _label_axes(ax, variables)
    ax.set_title(title)
    ax.legend(handles=handles, fontsize=7, loc="best")
    fig.tight_layout()
    fig.savefig(out_png, dpi=90)
    plt.close(fig)
    return out_png


# --------------------------------------------------------------------------- Fig. 14
#: Fields of a contact-patch history (per wheel side) that railwear.contact.wear needs.
def wear_distribution_figure(histories: dict[str, Any], out_png: Path,
                             outer_side: str = "right") -> tuple[Path | None, str]:
    """Wear distribution over the wheel profile of the leading wheelset (study Fig. 14): the
    depths of :func:`railwear.study.wear_profiles.wear_profiles` drawn per side. Returns
    (figure path or None, a note saying what was drawn or why not). Called only when the
    comparison cases carry a patch history."""
    profiles, note = wear_profiles(histories)
    if not profiles:
        return None, note
    _profile_figure(profiles, "s_m", 1e6, "wheel", "wheel coordinate S [mm] (flange toward "
                    "negative S)", "wear depth over the measured curve [um]", out_png,
                    outer_side=outer_side)
    return out_png, note


def rail_wear_distribution_figure(histories: dict[str, Any], out_png: Path,
                                  outer_side: str = "right") -> tuple[Path | None, str]:
    """The rails' analogue of Fig. 14: the wear depth over each rail profile under the leading
    wheelset's patches (:func:`railwear.study.wear_profiles.rail_wear_profiles`), per
    passage, in the rail profile's own coordinate u. Returns (figure path or None, note)."""
    profiles, note = rail_wear_profiles(histories)
    if not profiles:
        return None, note
    _profile_figure(profiles, "u_m", 1e9, "rail", "rail coordinate u [mm] (gauge side "
                    "negative)", "depth per passage [nm]", out_png,
                    mark_mm=-25.988, outer_side=outer_side)
    return out_png, note + "; dotted: the 60E1 R80/R13 tangent (gauge corner beyond)"


def _profile_figure(profiles: dict[str, Any], coord: str, depth_scale: float, body: str,
                    xlabel: str, ylabel: str, out_png: Path, mark_mm: float | None = None,
                    outer_side: str = "right") -> None:
    """Depth over a profile coordinate, one panel per side (named inner or outer: the outer
    side is ``outer_side``, the rail on the outside of the curve), one line per case."""
    plt = _plt()
    fig, axs = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    for name, sides in profiles.items():
        for ax, side in zip(axs, ("left", "right"), strict=True):
            if side not in sides:
                continue
            ax.plot(sides[side][coord] * 1e3, sides[side]["depth_m"] * depth_scale, label=name)
            ax.set_title(f"{'outer' if side == outer_side else 'inner'} {body} ({side})")
            ax.set_xlabel(xlabel)
    axs[0].set_ylabel(ylabel)
    for ax in axs:
        if mark_mm is not None:
            ax.axvline(mark_mm, color="0.6", lw=0.8, ls=":")
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out_png, dpi=90)
    plt.close(fig)


# --------------------------------------------------------------------------- Pareto fronts
#: The fronts of summary.json["pareto"] (railwear.study.pareto.FRONTS): name -> (key of the
#: second objective, its axis label, the title of its panel).
_PARETO_FRONTS = {
    "wear_vs_Y_over_Q": ("max_Y_over_Q", "max derailment quotient Y/Q [-]",
                         "objective vs Y/Q"),
    "wear_vs_sum_Y_ratio": ("sum_Y_ratio", "sum-Y 2 m / (10 + P0/3) [-]",
                            "objective vs sum-Y / its limit"),
}


def _pareto_optimum(o: dict[str, Any] | None, objective: str, front: str
                    ) -> tuple[float, float] | None:
    """The level's single-objective optimum (summary.json["optimum"]["by_level"][level]) in
    the objectives of ``front``: its objective and the second objective from its surrogate
    responses."""
    if not o or o.get(objective) is None:
        return None
    sur = o.get("surrogate") or {}
    if front == "wear_vs_Y_over_Q":
        second = sur.get("max_Y_over_Q")
    elif sur.get("max_sum_Y_2m_kN") is not None and sur.get("sum_Y_limit_kN"):
        second = sur["max_sum_Y_2m_kN"] / sur["sum_Y_limit_kN"]
    else:
        second = None
    return None if second is None else (float(o[objective]), float(second))


def _pareto_limits(s: StudySummary) -> dict[str, float]:
    """The study's limits in the fronts' second objectives: the fixed Y/Q limit, 1 for sum-Y
    against its own limit response."""
    out: dict[str, float] = {}
    for c in s.constraints:
        if c["response"] == "max_Y_over_Q" and c.get("max") is not None:
            out["wear_vs_Y_over_Q"] = float(c["max"])
        if c["response"] == "max_sum_Y_2m_kN" and c.get("max_from") == "sum_Y_limit_kN":
            out["wear_vs_sum_Y_ratio"] = 1.0
    return out


def plot_pareto(fronts: dict[str, list[dict[str, Any]]], objective: str,
                optima: dict[str, tuple[float, float] | None], limits: dict[str, float],
                title: str, out_png: Path) -> Path:
    """One panel per front of a level: the objective against the safety indicator along the
    front (the design variables change along it), the level's single-objective optimum
    (star) and the study's limit of the indicator (dashed, when in view)."""
    plt = _plt()
    names = [n for n in _PARETO_FRONTS if n in fronts]
    fig, axs = plt.subplots(1, len(names), figsize=(5.6 * len(names), 4.2), squeeze=False)
    for ax, name in zip(axs[0], names, strict=True):
        key, xlabel, panel = _PARETO_FRONTS[name]
        pts = fronts[name]
        if pts:
            ax.plot([p[key] for p in pts], [p[objective] for p in pts], "o-", ms=3.5, lw=1.0,
                    label=f"Pareto front ({len(pts)} points)")
        opt = optima.get(name)
        if opt is not None:
            ax.plot(opt[1], opt[0], "*", color="k", ms=13, label="single-objective optimum")
        lim = limits.get(name)
        if lim is not None and pts:
            lo_x, hi_x = ax.get_xlim()
            if lo_x <= lim <= hi_x + 0.1 * (hi_x - lo_x):
                ax.axvline(lim, color="r", ls="--", lw=1.0, label=f"limit {lim:g}")
        ax.set_xlabel(xlabel)
        ax.set_ylabel(_label(objective))
        ax.set_title(panel, fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="best")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(out_png, dpi=90)
    plt.close(fig)
    return out_png


def _pareto_rows(s: StudySummary, pts: list[dict[str, Any]], key: str, n: int = 1000
                 ) -> list[list[Any]]:
    """The points of a front (at most ``n``, evenly chosen along it, both ends included), in
    the order of the front, in the report's units and rounding."""
    idx = sorted({int(round(i)) for i in np.linspace(0, len(pts) - 1, min(n, len(pts)))})
    obj = s.objective
    return [[*[_var_value(v, pts[i].get(v)) for v in s.variable_names],
             _resp_value(obj, pts[i][obj]), _resp_value(key, pts[i][key]),
             _resp_value(obj, pts[i]["surrogate_rmse"].get(obj)),
             _resp_value(key, pts[i]["surrogate_rmse"].get(key))]
            for i in idx]


def _pareto_note(s: StudySummary) -> str:
    """Why the summary holds no front."""
    info = s.checks.get("pareto")
    if info is None:
        return ("No Pareto fronts: this summary was written by a railwear version without "
                "them; run the study again into the same folder (finished cases are reused) "
                "to add them.")
    if not info.get("enabled", True):
        return "No Pareto fronts: switched off by <code>[pareto] enabled = false</code>."
    why = "; ".join(html.escape(n) for n in info.get("notes", [])) or (
        "no factor level has a surrogate")
    return (f"No Pareto fronts: {why}. The fronts need the responses max_Y_over_Q, or "
            "max_sum_Y_2m_kN and sum_Y_limit_kN, among <code>responses.names</code>.")


def _pareto_section(s: StudySummary, out: Path) -> list[str]:
    """Wear against safety: per level a figure of its fronts with the optimum marked, a few
    points of each front, and the notes of the stage; a note when there is no front."""
    parts = ["<h2>Pareto fronts: wear against safety</h2><p class='small'>NSGA-II (Deb et al. "
             "2002, pymoo) on the level's surrogates: the objective against Y/Q and against "
             "sum-Y 2 m / (10 + P0/3), every constraint of the study holding (the traded one "
             "as a bound), each point refined by its epsilon-constraint problem. Along a front "
             "less wear costs safety margin; a point not on it is beaten in both by one that "
             "is. The star is the level's single-objective optimum (the front's minimum-"
             "objective end when the indicator's constraint is not active there).</p>"]
    if not any(s.pareto.values()):
        parts.append(f"<p class='note'>{_pareto_note(s)}</p>")
        return parts
    info = s.checks.get("pareto", {})
    limits = _pareto_limits(s)
    for i, (lv, fronts) in enumerate(s.pareto.items()):
        o = s.optimum_by_level().get(lv)
        optima = {n: _pareto_optimum(o, s.objective, n) for n in fronts}
        fig = plot_pareto(fronts, s.objective, optima, limits, f"Pareto fronts, {lv}",
                          out / f"pareto_{i}.png")
        parts += [f"<h3>Level {html.escape(lv)}</h3>", _img(fig)]
        for name, pts in fronts.items():
            key = _PARETO_FRONTS[name][0]
            chk = info.get("by_level", {}).get(lv, {}).get(name, {})
            parts.append(f"<p>{html.escape(name)}: {len(pts)} points (NSGA-II found "
                         f"{_fmt(chk.get('n_nondominated'))}); distance of the optimum from "
                         f"the front {_fmt(chk.get('optimum_distance'))} (in the objectives' "
                         "spread over the design space).</p>")
            if pts:
                parts.append(_table([*map(_var_label, s.variable_names), _label(s.objective),
                                     _label(key), f"RMSE {_label(s.objective)}",
                                     f"RMSE {_label(key)}"],
                                    _pareto_rows(s, pts, key), 0))
    if info.get("notes"):
        parts.append("<p class='small'>" + "; ".join(html.escape(n) for n in info["notes"])
                     + "</p>")
    return parts


# --------------------------------------------------------------------------- the page
_PROVENANCE_LABELS = {"railwear_version": "railwear version", "python": "Python",
                      "scenario_hash": "scenario hash", "study_hash": "study hash",
                      "seed": "seed", "cases": "cases"}


def provenance_rows(prov: dict[str, Any]) -> list[list[Any]]:
    """The summary's provenance block as (item, value) rows: nested tables become
    "section: key" items, lists are joined, nothing is dumped as raw JSON."""
    rows: list[list[Any]] = []

    def add(label: str, value: Any) -> None:
        if isinstance(value, dict):
            if not value:
                rows.append([label, "none"])
            for k, v in value.items():
                add(f"{label}: {k}" if label else str(k), v)
        elif isinstance(value, list | tuple):
            rows.append([label, ", ".join(str(v) for v in value) or "none"])
        else:
            rows.append([label, value])

    for key, value in prov.items():
        add(_PROVENANCE_LABELS.get(key, key.replace("_", " ")), value)
    return rows


def timing_rows(timings: dict[str, Any]) -> list[list[Any]]:
    """The summary's ``timings_s`` as (stage, seconds) rows; a per-level, per-response table
    (the Kriging fits) becomes one row per level with its total and slowest response."""
    rows: list[list[Any]] = []
    for key, value in timings.items():
        label = key.replace("_", " ")
        if isinstance(value, dict):
            for level, per in value.items():
                if isinstance(per, dict) and per:
                    worst = max(per, key=lambda r: per[r])
                    rows.append([f"{label}, level {level} (slowest: {worst}, "
                                 f"{per[worst]:.3g} s)", float(sum(per.values()))])
                else:
                    rows.append([f"{label}, {level}", per])
        elif isinstance(value, int) and not isinstance(value, bool):
            rows.append([f"{label} (a count, not a time)", value])
        else:
            rows.append([label, value])
    return rows


def _sampling_text(sampling: Any) -> str:
    """The sampling record in words: per-level entries as "25 (1:40), 25 (1:20)"."""
    if not isinstance(sampling, dict):
        return str(sampling)

    def value(v: Any) -> str:
        if isinstance(v, dict):
            return ", ".join(f"{w} ({k})" for k, w in v.items())
        return str(v)

    return "; ".join(f"{k.replace('_', ' ')} {value(v)}" for k, v in sampling.items())


def _box_text(box: Any) -> str:
    """The optimal region's bounding box in words and engineering units."""
    if not isinstance(box, dict):
        return str(box)
    parts = []
    for name, span in box.items():
        if isinstance(span, list | tuple) and len(span) == 2:
            parts.append(f"{_var_label(name)} {_var_value(name, span[0])} to "
                         f"{_var_value(name, span[1])}")
    return "; ".join(parts)


def _runner_text(runner: Any) -> str:
    if isinstance(runner, dict):
        name = runner.get("runner", "?")
        extra = ", ".join(f"{v} {k}" for k, v in runner.items() if k != "runner")
        return f"{name}" + (f" ({extra})" if extra else "")
    return str(runner)


def write_report(folder: str | Path) -> Path:
    """Write ``DIR/report/index.html`` (figures embedded) and the PNGs beside it."""
    folder = Path(folder)
    s = load_summary(folder)
    # everything the report reads is read and checked before anything is written (a damaged
    # or planted folder fails here in one line: railwear.study.folder_data)
    maps = [load_numeric_npz(inside_folder(folder, m["file"], f"summary.json maps[{i}].file"),
                             f"summary.json maps[{i}].file {m['file']!r}")
            for i, m in enumerate(s.maps)]
    hist_files = _history_files(s, folder)
    runs = None
    if (folder / STORE_NAME).is_file():
        with CaseStore(folder, readonly=True) as store:
            runs = store.runs()
            store.rows()  # every row parsed: a damaged one is refused now
    out = folder / "report"
    out.mkdir(exist_ok=True)
    title = f"railwear layout study: {s.study}" + (" (quick)" if s.quick else "")
    parts = [f"<h1>{html.escape(title)}</h1>", *_overview(s), *_surrogate_section(s)]
    for m, arrs in zip(s.maps, maps, strict=True):
        parts += _level_section(s, m, arrs, out)
    parts += _optimum_section(s)
    parts += _traffic_section(s)
    parts += _pareto_section(s, out)
    parts += _validation_section(s)
    parts += _comparison_section(s)
    parts += _wear_distribution_section(hist_files, out, _outer_side(s))
    parts += _failures_section(s)
    parts += _provenance_section(s, runs)
    page = (f"<!doctype html><html><head><meta charset='utf-8'><title>{html.escape(title)}"
            f"</title><style>{_CSS}</style></head><body>{''.join(parts)}</body></html>")
    index = out / "index.html"
    index.write_text(page)
    return index


def _overview(s: StudySummary) -> list[str]:
    """Case counts, evaluator, objective, constraints, sampling (and a warning when the
    numbers are not from the vehicle simulation)."""
    evaluator = s.provenance["evaluator"]["evaluator"]
    constraints = ", ".join(
        html.escape(c["label"] or f"{c['response']} <= "
                    f"{c['max'] if c['max'] is not None else c['max_from']}")
        for c in s.constraints) or "none"
    parts = [f"<p>{s.n_cases} cases ({s.n_done} done, {s.n_failed} failed, "
             f"{s.n_pending} pending); evaluator <b>{html.escape(evaluator)}</b>; objective "
             f"{html.escape(_label(s.objective))}; constraints: {constraints}. Sampling: "
             f"{html.escape(_sampling_text(s.sampling))}.</p>"]
    if evaluator != "simulation":
        parts.append("<p class='note'>These numbers are not from the vehicle simulation: the "
                     f"evaluator is {html.escape(evaluator)!s}.</p>")
    else:
        parts += _studied(s)
    return parts


def _studied(s: StudySummary) -> list[str]:
    """What the study studied (issue 22 item 3), from the base scenario in the provenance:
    curve, speed, vehicle, profiles, curve length, creep model, irregularities, the equilibrium
    cant (study eq. 9, S_eq = 11.8 v^2 / R [mm]) and the design space. Empty for a summary
    written before railwear recorded the base scenario."""
    sc = s.provenance.get("scenario")
    if not isinstance(sc, dict):
        return []
    from railwear.scenario import equilibrium_superelevation_m

    try:
        radius, speed = float(sc["radius_m"]), float(sc["speed_kmh"])
        s_eq = equilibrium_superelevation_m(speed, radius)
    except (KeyError, TypeError, ValueError):
        return []
    curve = "straight track" if radius == float("inf") else f"R {radius:g} m"
    items = [
        ("curve", f"{curve}, {sc.get('curve_direction', 'left')}-hand, curve length "
                  f"{sc.get('curve_length_m')} m after a {sc.get('transition_length_m')} m "
                  "transition"),
        ("speed", f"{speed:g} km/h (equilibrium cant S_eq = 11.8 v^2 / R = "
                  f"{s_eq * 1e3:.1f} mm, study eq. 9)"),
        ("vehicle", str(sc.get("vehicle"))),
        ("profiles", f"wheel {sc.get('wheel')}, rail {sc.get('rail')}"),
        ("creep model", str(sc.get("creep"))),
        ("irregularities", f"{sc.get('irregularities')} (seed {sc.get('seed')})"),
        ("track model", f"{sc.get('track')}, wheelset spin {sc.get('wheelset_spin')}"),
        ("wear zones", f"{sc.get('wear_zone_rule', 'contact_angle')}"),
    ]
    for v in s.variables:
        unit = "mm" if v["name"].endswith("_m") else ""
        k = 1e3 if unit else 1.0
        items.append((f"design range, {_var_label(v['name'])}",
                      f"{v['min'] * k:g}-{v['max'] * k:g}"))
        if v["name"] == "superelevation_m" and not v["min"] <= s_eq <= v["max"]:
            items.append(("note", f"the equilibrium cant {s_eq * 1e3:.1f} mm lies outside the "
                                  "cant range studied"))
    for f, levels in s.factors.items():
        items.append((f"levels of {f}", ", ".join(map(str, levels))))
    return ["<h2>What was studied</h2>",
            _table(["item", "value"], [[a, b] for a, b in items], 2)]


def _surrogate_section(s: StudySummary) -> list[str]:
    rows = []
    for r, q in s.surrogate.items():
        for lv, b in q["by_level"].items():
            rows.append([r, lv, b["n_points"], b["loo_rmse"], b["loo_nrmse"],
                         b["validation_max_rel_error"],
                         None if b["theta"] is None else ", ".join(f"{t:.3g}" for t in b["theta"]),
                         s.timings_s["fit"].get(lv, {}).get(r)])
    return ["<h2>Kriging surrogates</h2><p class='small'>SMT KRG, constant trend, "
            "squared-exponential correlation, theta by maximum likelihood on inputs "
            "normalised to the unit square. LOO: leave-one-out residuals at the fitted "
            "theta (Dubrule 1983); NRMSE = RMSE / range of the data.</p>",
            _table(["response", "level", "points", "LOO RMSE", "LOO NRMSE",
                    "validation max |rel. error|", "theta", "fit time [s]"], rows, 2)]


def _level_section(s: StudySummary, m: dict[str, Any], arrs: dict[str, np.ndarray],
                   out: Path) -> list[str]:
    """One factor level: the response maps (Fig. 10/11), the objective's RMSE (Fig. 12), the
    optimal line and region (Fig. 13), the region's size and the optimal line's table."""
    variables = s.variable_names
    obj = s.objective
    lv = m["level"]
    idx = Path(m["file"]).stem.split("_")[-1]
    f1 = plot_maps(arrs, s.responses, variables, f"surrogate maps, {lv}", out / f"maps_{idx}.png")
    f2 = plot_rmse(arrs, obj, variables, f"RMSE of the {obj} surrogate, {lv}",
                   out / f"rmse_{idx}.png")
    f3 = plot_optimal(arrs, obj, variables, f"optimal line and region, {lv}",
                      out / f"optimal_{idx}.png")
    parts = [f"<h2>Level {html.escape(lv)}</h2>", _img(f1) + _img(f2) + _img(f3)]
    reg = s.optimal_region.get(lv)
    if reg:
        parts.append(f"<p>Optimal region ({html.escape(reg['definition'])}): "
                     f"{_fmt(100 * (reg['fraction_of_design_space'] or 0), 3)} % of the "
                     f"design space; bounding box {html.escape(_box_text(reg['box']))}.</p>")
    line = [p for p in s.optimal_line if p["level"] == lv]
    if line:
        lvar = s.optimisation["line_variable"]
        ovar = s.optimisation["variable"]
        step = max(1, len(line) // 11)
        rows = [[_var_value(lvar, p[lvar]), _var_value(ovar, p[ovar]), _resp_value(obj, p[obj]),
                 p["feasible"], _var_value(ovar, p["bruteforce"][ovar]),
                 _resp_value(obj, p["bruteforce"][obj])] for p in line[::step]]
        chk = s.checks["optimal_line"].get(lv, {})
        every = "every point" if step == 1 else f"every {step}th of {len(line)} points"
        parts.append(f"<h3>Optimal line (PSO per {html.escape(_var_label(lvar))}, {every})"
                     f"</h3><p>Largest PSO vs brute-force difference "
                     f"{_fmt(chk.get('max_rel_diff_vs_bruteforce'))} (agree within 0.5 %: "
                     f"{_fmt(chk.get('agree'))}).</p>")
        parts.append(_table([_var_label(lvar), _var_label(ovar), _label(obj), "feasible",
                             f"{_var_label(ovar)} (grid)", f"{_label(obj)} (grid)"], rows, 0))
    return parts


def _optimum_section(s: StudySummary) -> list[str]:
    variables = s.variable_names
    obj = s.objective
    rows = []
    for lv, o in s.optimum_by_level().items():
        sim = (o.get("simulated") or {}).get(obj)
        rel = (o.get("surrogate_vs_simulated_rel") or {}).get(obj)
        rows.append([lv, *[_var_value(v, o.get(v)) for v in variables],
                     _resp_value(obj, o.get(obj)), o.get("feasible"),
                     _resp_value(obj, o["bruteforce"].get(obj)),
                     s.checks["optimum"].get(lv, {}).get("agree"), _resp_value(obj, sim),
                     None if rel is None else f"{100 * rel:+.2f} %", o.get("key")])
    notes = [f"<p class='note'>{html.escape(n)}</p>" for n in optimum_bound_notes(s)]
    return ["<h2>Optimum</h2>",
            _table(["level", *map(_var_label, variables), f"{_label(obj)} (surrogate)",
                    "feasible", f"{_label(obj)} (grid)", "PSO = grid",
                    f"{_label(obj)} (re-simulated)", "surrogate vs simulated", "case key"],
                   rows, 1), *notes]


def optimum_bound_notes(s: StudySummary, rel_tol: float = 1e-3) -> list[str]:
    """A sentence per level whose optimum lies on a bound of the design space (within
    ``rel_tol`` of the range): the true optimum may lie outside the range studied."""
    out = []
    for lv, o in s.optimum_by_level().items():
        for v in s.variables:
            x, lo, hi = o.get(v["name"]), v["min"], v["max"]
            if not isinstance(x, int | float):
                continue
            tol = rel_tol * (hi - lo)
            side = "lower" if abs(x - lo) <= tol else "upper" if abs(x - hi) <= tol else ""
            if side:
                out.append(f"Level {lv}: the optimum lies on the {side} bound of "
                           f"{_var_label(v['name'])} ({_var_value(v['name'], x)}); the "
                           "objective still falls toward that bound, so the best "
                           "layout may lie outside the range studied: widen the range, or "
                           "read the bound as a limit of the design space, not an optimum.")
    return out


def _traffic_section(s: StudySummary) -> list[str]:
    """Mixed traffic: each member's share, wear at the optimum and limits."""
    if not s.traffic:
        return []
    rows = [[m["member"], m["vehicle"], m["speed_kmh"], m["share"], m["optimum_wear_number_N"],
             m["limits_ok"], ", ".join(k for k, v in m["limits"].items() if v is False) or "-",
             m["values_from"]] for m in s.traffic]
    return ["<h2>Mixed traffic at the optimum</h2><p class='small'>The objective is the "
            "tonnage-weighted wear number; every member's Y/Q, sum-Y (its own limit) and cant "
            "deficiency / excess (EN 13803) are constraints.</p>",
            _table(["member", "vehicle", "speed [km/h]", "tonnage share", "wear number [N]",
                    "limits hold", "violated", "values"], rows, 2)]


def _validation_section(s: StudySummary) -> list[str]:
    """The study's Table 2: surrogate and simulation at the held-out layouts."""
    if not s.validation:
        return []
    variables = s.variable_names
    rows = []
    for v in s.validation:
        r = v["responses"].get(s.objective, {})
        o = s.objective
        rel = r.get("rel_error")
        rows.append([v["level"], *[_var_value(k, v.get(k)) for k in variables],
                     _resp_value(o, r.get("surrogate")), _resp_value(o, r.get("simulated")),
                     None if rel is None else f"{100 * rel:+.2f} %",
                     _resp_value(o, r.get("surrogate_reference")),
                     _resp_value(o, r.get("reference")), v["status"], v["key"]])
    return ["<h2>Validation at held-out layouts (study Table 2)</h2><p class='small'>"
            "rel. error = (surrogate - simulated) / |simulated|; the study's columns "
            "are its own KSM and SIMPACK values (for its 1 km runs).</p>",
            _table(["level", *map(_var_label, variables), f"{_label(s.objective)}: surrogate",
                    "simulated", "rel. error", "study KSM", "study SIMPACK", "status",
                    "case key"], rows, 1)]


def _comparison_section(s: StudySummary) -> list[str]:
    """The study's Table 3: normal and optimised layouts, railwear beside the study; then the
    layouts' cant and running-safety indicators against their limits."""
    if not s.comparison:
        return []
    variables = s.variable_names
    sim_opt = s.optimum.get("simulated") or {}
    rows = []
    for r in s.responses:
        row: list[Any] = [_label(r)]
        for c in s.comparison:
            row += [_resp_value(r, c["responses"][r]["simulated"]),
                    _resp_value(r, c["responses"][r]["reference"])]
        row.append(_resp_value(r, sim_opt.get(r)))
        rows.append(row)
    header = ["response"]
    for c in s.comparison:
        header += [f"{c['name']}: railwear", f"{c['name']}: study"]
    header.append("railwear optimum (re-simulated)")
    cases = "; ".join(
        html.escape(f"{c['name']}: " + ", ".join(f"{_var_label(k)} {_var_value(k, c.get(k))}"
                                                 for k in variables)
                    + f" ({c['level']}), case {c['key']}, {c['status']}")
        for c in s.comparison)
    return ["<h2>Normal vs optimised layout (study Table 3)</h2>", f"<p>{cases}</p>",
            _table(header, rows, 1), *_indicator_section(s)]


#: limits shown beside the layouts' indicators: (label, limit, source)
_INDICATOR_LIMITS = {
    "cant_deficiency_mm": ("cant deficiency S_eq - S [mm]", DEFAULT_MAX_CANT_DEFICIENCY_MM,
                           "EN 13803, as commonly quoted for mixed traffic [EN13803]"),
    "cant_excess_mm": ("cant excess S - S_eq [mm]", DEFAULT_MAX_CANT_EXCESS_MM,
                       "EN 13803, as commonly quoted [EN13803]"),
    "max_Y_over_Q": ("max Y/Q (2 m) [-]", 0.8, "EN 14363, R >= 250 m [EN14363]"),
    "sum_Y_ratio": ("max sum-Y 2 m / (10 + P0/3) [-]", 1.0, "EN 14363 / study eq. 13"),
    "max_delta_Q_over_Q": ("max wheel unloading dQ/Q0 [-]", 0.6,
                           "EN 14363 twist-test limit, as commonly quoted [EN14363]"),
}


def _number(x: Any) -> float | None:
    """A finite number from an untrusted summary field, else None."""
    if isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x):
        return float(x)
    return None


def _layout_indicators(s: StudySummary, values: Any, ind: Any) -> dict[str, float | None]:
    """Cant deficiency and excess of a layout (the study's speed and radius, eq. 9) and its
    simulated running-safety indicators (None where the case lacks them or the summary holds
    something else: a study folder is untrusted data)."""
    from railwear.scenario import equilibrium_superelevation_m

    sc = s.provenance.get("scenario")
    sc = sc if isinstance(sc, dict) else {}
    values = values if isinstance(values, dict) else {}
    ind = ind if isinstance(ind, dict) else {}
    out: dict[str, float | None] = dict.fromkeys(_INDICATOR_LIMITS)
    speed, radius = _number(sc.get("speed_kmh")), _number(sc.get("radius_m"))
    cant = _number(values.get("superelevation_m", sc.get("superelevation_m")))
    if speed is not None and radius is not None and cant is not None and radius > 0.0:
        s_eq = equilibrium_superelevation_m(speed, radius)
        out["cant_deficiency_mm"] = (s_eq - cant) * 1e3
        out["cant_excess_mm"] = (cant - s_eq) * 1e3
    out["max_Y_over_Q"] = _number(ind.get("max_Y_over_Q"))
    y, lim = _number(ind.get("max_sum_Y_2m_kN")), _number(ind.get("sum_Y_limit_kN"))
    out["sum_Y_ratio"] = y / lim if y is not None and lim else None
    out["max_delta_Q_over_Q"] = _number(ind.get("max_delta_Q_over_Q"))
    return out


def _indicator_section(s: StudySummary) -> list[str]:
    """Cant deficiency and excess, Y/Q, sum-Y and the wheel unloading of the compared layouts
    and the optimum, each with its limit and source (issue 22 item 3)."""
    layouts = [(str(c.get("name")), c, c.get("indicators")) for c in s.comparison
               if isinstance(c, dict)]
    for lv, o in s.optimum_by_level().items():
        if isinstance(o, dict):
            layouts.append((f"optimum {lv}", o, o.get("indicators")))
    cols = [(name, _layout_indicators(s, vals, ind)) for name, vals, ind in layouts]
    rows = []
    for key, (label, limit, source) in _INDICATOR_LIMITS.items():
        vals = [c[key] for _, c in cols]
        if all(v is None for v in vals):
            continue
        shown = [None if v is None else (f"{v:.1f}" if key.endswith("_mm") else f"{v:.3f}")
                 for v in vals]
        ok = all(v is None or v <= limit for v in vals)
        rows.append([label, *shown, f"{limit:g}", "yes" if ok else "NO", source])
    if not rows:
        return []
    return ["<h3>Cant and running safety of these layouts</h3><p class='small'>Cant deficiency "
            "and excess from the study's speed and radius (S_eq = 11.8 v^2 / R, study eq. 9); "
            "the wheel unloading is the largest (Q0 - Q)/Q0 of the 20 Hz filtered wheel force "
            "over the measured zone, Q0 the static wheel load ('-': a case computed before "
            "railwear recorded it).</p>",
            _table(["indicator", *[n for n, _ in cols], "limit", "all within", "source"], rows,
                   1)]


def _history_files(s: StudySummary, folder: Path) -> dict[str, Path]:
    """The stored patch histories of the comparison cases and the re-simulated optimum, each
    resolved inside the folder (a path out of it is refused: folder_data.inside_folder)."""
    hist_cases: dict[str, Path] = {}
    named = [(str(c.get("name", f"comparison[{i}]")), c.get("history_file"),
              f"summary.json comparison[{i}].history_file") for i, c in enumerate(s.comparison)]
    named.append(("optimum", s.optimum.get("history_file"), "summary.json optimum.history_file"))
    for name, rel, what in named:
        if rel:
            p = inside_folder(folder, rel, what)
            if p.is_file():
                hist_cases[name] = p
    return hist_cases


def _outer_side(s: StudySummary) -> str:
    """The side of the outer rail of the study's curve (a left-hand curve: the right rail)."""
    sc = s.provenance.get("scenario") if isinstance(s.provenance, dict) else None
    left_hand = not isinstance(sc, dict) or sc.get("curve_direction", "left") != "right"
    return "right" if left_hand else "left"


def _wear_distribution_section(hist_cases: dict[str, Path], out: Path,
                               outer_side: str = "right") -> list[str]:
    """The study's Fig. 14 from the stored patch histories of the comparison cases and the
    re-simulated optimum (a history that is not plain data is refused, and said so)."""
    parts = ["<h3>Wear distribution over the wheel profile (study Fig. 14)</h3>"]
    if not hist_cases:
        parts.append("<p class='note'>Not available: the comparison cases carry no "
                     "contact-patch history (the evaluator provides none, e.g. an analytic "
                     "problem, imported CSV results or a simulator without patch output).</p>")
        return parts
    histories = {}
    for n, p in hist_cases.items():
        try:
            histories[n] = read_history(p)
        except InputError as exc:
            # e.g. a planted pickle: never opened, said so in the report and on stderr
            print(f"railwear study report: {exc}", file=sys.stderr)
            parts.append(f"<p class='note'>History of {html.escape(n)} refused: "
                         f"{html.escape(str(exc))}</p>")
    if histories:
        fig, note = wear_distribution_figure(histories, out / "wear_distribution.png",
                                             outer_side)
        parts.append((_img(fig) if fig else "") + f"<p class='small'>{html.escape(note)}</p>")
        parts.append("<h3>Wear distribution over the rail profiles (the rails' Fig. 14)</h3>")
        fig, note = rail_wear_distribution_figure(histories, out / "rail_wear_distribution.png",
                                                  outer_side)
        parts.append((_img(fig) if fig else "") + f"<p class='small'>{html.escape(note)}</p>")
    return parts


def _failures_section(s: StudySummary) -> list[str]:
    if not s.failed_cases:
        return []
    rows = [[f["key"], f["role"], f["level"], json.dumps(f["values"]), f["error"]]
            for f in s.failed_cases]
    return ["<h2>Failed cases</h2>" + _table(["key", "role", "level", "values", "error"], rows,
                                             5)]


def _provenance_section(s: StudySummary, runs: list[dict[str, Any]] | None) -> list[str]:
    """Provenance and timings as tables, with the runs recorded in the case store."""
    parts = ["<h2>Provenance</h2>", _table(["item", "value"], provenance_rows(s.provenance), 2),
             "<h2>Timings</h2>", f"<p>Runner: {html.escape(_runner_text(s.runner))}.</p>",
             _table(["stage", "wall time [s]"], timing_rows(s.timings_s))]
    if runs is not None:
        parts.append(_table(["run", "started (UTC)", "command", "cases computed"],
                            [[r["run_id"], r["started_utc"], r["command"], r["n_computed"]]
                             for r in runs], 3))
    parts.append("<p class='small'>Every simulated number above is a case of "
                 f"{STORE_NAME} (key = hash of the full scenario, evaluator and railwear "
                 "version); plan.json lists the role of each key.</p>")
    return parts
