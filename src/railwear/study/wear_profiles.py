"""Wear depth over the wheel profile from a study case's contact-patch history (study
Fig. 14), and its analogue over each rail profile: the study's own results, computed here so
that the report only draws them.

``sides_from_simulation`` turns a simulation-style history (``railwear.study.history``) into
per-side patch samples; ``wear_profiles`` gives, per case and side, the wear depth over the
wheel coordinate S from :func:`railwear.contact.wear.wear_distribution` (Hertz, FaStrip,
USFD wear function).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from railwear.contact.wear import wear_distribution

__all__ = ["PATCH_FIELDS", "sides_from_simulation", "wear_profiles", "rail_wear_profiles"]

PATCH_FIELDS = ("wheel_s_m", "contact_angle_rad", "a_m", "b_m", "fn_n", "xi", "eta",
                "phi_per_m", "mu", "distance_m")


def _get(obj: Any, name: str) -> Any:
    if isinstance(obj, dict):
        return obj.get(name)
    return getattr(obj, name, None)


def sides_from_simulation(hist: dict[str, Any]) -> dict[str, Any]:
    """Per-side patch samples from :func:`railwear.study.evaluators.patch_history` data.

    Slots with a positive normal force are samples; each carries the distance travelled in its
    time step (gradient of x_m); left slots are the first half, right the second half.
    """
    p = hist["patches"]
    x = np.asarray(hist["x_m"], float)
    ds = np.gradient(x) if x.size > 1 else np.zeros_like(x)
    n_slots = np.asarray(p["normal_N"]).shape[1]
    out: dict[str, Any] = {k: hist.get(k) for k in ("g_pa", "nu", "wheel_radius_m")}
    names = {"wheel_s_m": "wheel_s_m", "contact_angle_rad": "angle_rad", "a_m": "a_m",
             "b_m": "b_m", "fn_n": "normal_N", "xi": "xi", "eta": "eta",
             "phi_per_m": "phi_per_m"}
    if "rail_u_m" in p:  # histories of railwear >= 0.2 carry the position on the rail
        names["rail_u_m"] = "rail_u_m"
    for side, sl in (("left", slice(0, n_slots // 2)), ("right", slice(n_slots // 2, n_slots))):
        fn = np.asarray(p["normal_N"])[:, sl]
        on = fn > 0
        d = {f: np.abs(np.asarray(p[k])[:, sl][on]) if f == "contact_angle_rad"
             else np.asarray(p[k])[:, sl][on] for f, k in names.items()}
        d["distance_m"] = np.broadcast_to(ds[:, None], fn.shape)[on]
        d["mu"] = np.full(int(on.sum()), float(hist["friction_coefficient"]))
        out[side] = d
    return out


def wear_profiles(histories: dict[str, Any]) -> tuple[dict[str, dict[str, dict[str, np.ndarray]]],
                                                    str]:
    """Per case and side the wear depth over the wheel profile: ``{name: {side: {"s_m":
    centres [m], "depth_m": depth [m]}}}`` and a note of what was computed or why not.

    ``histories``: {case name: contact-patch history of the leading wheelset}, each either a
    simulation-style history (:func:`sides_from_simulation`) or per side (``left``/``right``
    items or attributes) the arrays of :data:`PATCH_FIELDS` with ``g_pa``, ``nu`` and
    ``wheel_radius_m`` at the top or per side.
    """
    out: dict[str, dict[str, dict[str, np.ndarray]]] = {}
    done = []
    for name, hist in histories.items():
        if isinstance(hist, dict) and "patches" in hist:
            hist = sides_from_simulation(hist)
        for side in ("left", "right"):
            h = _get(hist, side)
            if h is None:
                continue
            missing = [f for f in PATCH_FIELDS if _get(h, f) is None]
            mat = {k: _get(h, k) if _get(h, k) is not None else _get(hist, k)
                   for k in ("g_pa", "nu", "wheel_radius_m")}
            missing += [k for k, v in mat.items() if v is None]
            if missing:
                return {}, (f"patch history of {name!r} lacks {', '.join(missing)}; "
                            "wear distribution not drawn")
            s = np.asarray(_get(h, "wheel_s_m"), float)
            edges = np.linspace(min(-0.07, s.min() - 0.01), max(0.06, s.max() + 0.01), 131)
            wd = wear_distribution(edges, *(np.asarray(_get(h, f), float) for f in PATCH_FIELDS),
                                   g_pa=float(mat["g_pa"]), nu=float(mat["nu"]),
                                   wheel_radius_m=float(mat["wheel_radius_m"]), side=side)
            out.setdefault(name, {})[side] = {"s_m": np.asarray(wd.s_centres_m),
                                              "depth_m": np.asarray(wd.depth_mm) * 1e-3}
            done.append(f"{name} {side}")
    if not done:
        return {}, "the patch histories hold no left/right wheel data"
    return out, "drawn for " + ", ".join(done)


def rail_wear_profiles(histories: dict[str, Any]
                       ) -> tuple[dict[str, dict[str, dict[str, np.ndarray]]], str]:
    """Per case and rail the wear depth over the rail profile, the analogue of
    :func:`wear_profiles` for the rails (:func:`railwear.contact.wear.rail_wear_distribution`:
    the same patches, each at its position u on the rail profile; depth per passage of the
    leading wheelset, averaged along the rail the history covers): ``{name: {side: {"u_m":
    centres [m], "depth_m": depth [m]}}}`` and a note. A history without the rail positions
    (railwear before 0.2) is skipped and named in the note.
    """
    from railwear.contact.wear import rail_wear_distribution

    out: dict[str, dict[str, dict[str, np.ndarray]]] = {}
    done, skipped = [], []
    for name, hist in histories.items():
        if not (isinstance(hist, dict) and "patches" in hist):
            skipped.append(name)
            continue
        sides = sides_from_simulation(hist)
        for side in ("left", "right"):
            h = sides.get(side)
            if h is None or "rail_u_m" not in h or sides.get("g_pa") is None:
                skipped.append(f"{name} {side}")
                continue
            u = np.asarray(h["rail_u_m"], float)
            if u.size == 0:
                continue
            edges = np.linspace(min(-0.040, u.min() - 0.005), max(0.040, u.max() + 0.005), 161)
            wd = rail_wear_distribution(
                edges, u, *(np.asarray(h[f], float) for f in PATCH_FIELDS[1:]),
                g_pa=float(sides["g_pa"]), nu=float(sides["nu"]), side=side)
            out.setdefault(name, {})[side] = {"u_m": np.asarray(wd.s_centres_m),
                                              "depth_m": np.asarray(wd.depth_m)}
            done.append(f"{name} {side}")
    note = ("drawn for " + ", ".join(done)) if done else "no history carries rail positions"
    if skipped:
        note += "; without rail positions: " + ", ".join(skipped)
    return out, note
