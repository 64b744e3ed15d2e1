"""The campaign's figures: success against each variable, clearances, cylinder errors, every path."""

import json
import math
import pathlib

import numpy as np

from .._atomic import save_figure_atomically
from .results import _Journal


def campaign_figures(out_dir, records=None, spec=None):
    """Draws a campaign folder's figures into ``<out_dir>/figures/`` and returns their paths:
    success.png, clearance.png, cylinder_error.png, paths.png."""
    from matplotlib.figure import Figure

    out = pathlib.Path(out_dir)
    if records is None:
        records = list(_Journal(out / "runs.jsonl").records.values())
    names = [v.name for v in spec.variables] if spec is not None else sorted({k for r in records for k in r["values"]})
    (out / "figures").mkdir(exist_ok=True)
    ok = [r for r in records if r["status"] != "error"]
    paths = []

    def save(fig, name):
        path = out / "figures" / name
        save_figure_atomically(fig, path, dpi=110)
        paths.append(path)

    # Success against each variable: the share of runs without collision (and clear by half the
    # margin) per bin of a number or per value of a choice.
    columns = max(1, min(3, len(names)))
    rows = max(1, math.ceil(len(names) / columns))
    fig = Figure(figsize=(4.2 * columns, 3.2 * rows), layout="constrained")
    for k, name in enumerate(names):
        ax = fig.add_subplot(rows, columns, k + 1)
        values = [r["values"][name] for r in records]
        good = [r["status"] == "ok" for r in records]
        clear = [r["status"] == "ok" and (r["figures"]["min_clearance_m"] is None
                                          or r["figures"]["min_clearance_m"] >= r["figures"]["safety_margin_m"] / 2)
                 for r in records]
        if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values) and len(set(values)) > 5:
            edges = np.linspace(min(values), max(values), 9)
            which = np.clip(np.digitize(values, edges) - 1, 0, len(edges) - 2)
            centres = (edges[:-1] + edges[1:]) / 2
            n = np.bincount(which, minlength=len(centres))
            s = np.bincount(which, weights=good, minlength=len(centres))
            c = np.bincount(which, weights=clear, minlength=len(centres))
            has = n > 0
            ax.plot(centres[has], (s / np.maximum(n, 1))[has], "o-", label="no collision")
            ax.plot(centres[has], (c / np.maximum(n, 1))[has], "s--", label="clearance ≥ margin/2")
        else:
            labels = sorted({json.dumps(v) for v in values})
            n = [sum(json.dumps(v) == l for v in values) for l in labels]
            s = [sum(g for v, g in zip(values, good) if json.dumps(v) == l) for l in labels]
            c = [sum(g for v, g in zip(values, clear) if json.dumps(v) == l) for l in labels]
            x = np.arange(len(labels))
            ax.bar(x - 0.2, np.divide(s, n), 0.4, label="no collision")
            ax.bar(x + 0.2, np.divide(c, n), 0.4, label="clearance ≥ margin/2")
            ax.set_xticks(x, [l.strip('"') for l in labels])
            if len(labels) > 3:  # names side by side overlap: slant them
                ax.tick_params(axis="x", labelrotation=40, labelsize=7)
        ax.set_ylim(-0.02, 1.05)
        ax.set_xlabel(name)
        ax.set_ylabel("fraction of runs")
        ax.grid(alpha=0.3)
        if k == 0:
            ax.legend(fontsize=7, loc="lower left")
    fig.suptitle(f"Success against each variable ({len(records)} runs)")
    save(fig, "success.png")

    fig = Figure(figsize=(6.4, 4.2), layout="constrained")
    ax = fig.add_subplot()
    clearance = [r["figures"]["min_clearance_m"] for r in ok if r["figures"]["min_clearance_m"] is not None]
    if clearance:
        ax.hist(clearance, bins=30, color="tab:blue", alpha=0.8)
        margin = ok[0]["figures"]["safety_margin_m"]
        ax.axvline(margin / 2, color="tab:red", ls="--", label=f"half the safety margin ({margin / 2:g} m)")
        ax.axvline(0, color="k", lw=1)
        ax.legend()
    ax.set_xlabel("closest approach to an obstacle's footprint (m)")
    ax.set_ylabel("runs")
    ax.set_title("Clearance")
    save(fig, "clearance.png")

    fig = Figure(figsize=(6.4, 4.2), layout="constrained")
    ax = fig.add_subplot()
    pts = [(r["figures"]["first_sight_range_m"], r["figures"]["cylinder_centre_error_m"], r["figures"]["cylinder_radius_error_m"])
           for r in ok if r["figures"].get("first_sight_range_m") is not None and r["figures"].get("cylinder_centre_error_m") is not None]
    if pts:
        a = np.asarray(pts, dtype=float)
        ax.scatter(a[:, 0], a[:, 1], s=10, label="centre error")
        ax.scatter(a[:, 0], np.abs(a[:, 2]), s=10, marker="x", label="|radius error|")
        ax.legend()
    ax.set_xlabel("range of first sight: distance to the obstacle when the first cylinder appeared (m)")
    ax.set_ylabel("error against the truth of the same features (m)")
    ax.set_title("Avoided cylinder's error")
    save(fig, "cylinder_error.png")

    fig = Figure(figsize=(7.5, 6.0), layout="constrained")
    ax = fig.add_subplot()
    for r in sorted(ok, key=lambda r: bool(r["figures"]["collided"])):  # collisions drawn on top
        p = np.asarray(r["path"], dtype=float)
        if p.size:
            colour = "tab:red" if r["figures"]["collided"] else "tab:blue"
            ax.plot(p[:, 1], p[:, 0], color=colour, lw=0.9 if r["figures"]["collided"] else 0.6,
                    alpha=0.9 if r["figures"]["collided"] else 0.3)
    for o in obstacles_near_paths(ok):
        _draw_footprint(ax, o)
    ax.set_aspect("equal")
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.set_title("Every flown path (red: collision) and the obstacles' footprints")
    ax.grid(alpha=0.3)
    save(fig, "paths.png")
    return paths


def obstacles_near_paths(records):
    """The obstacles of the runs whose footprint lies within reach of what was flown (the larger of
    300 m and the flown paths' extent): a campaign parks the obstacles a run does not use 100 km
    away, and drawn, they made the figure 100 km tall and every path a dot."""
    # The outline overhead.png draws, from the same obstacle keys (imported here: importing
    # sightline.figures with the package would break `python3 -m sightline.figures`).
    from ..figures import _footprint

    flown = [np.asarray(r["path"], dtype=float) for r in records if len(r.get("path") or [])]
    if not flown:
        return []
    p = np.concatenate(flown)
    p = p[np.all(np.isfinite(p[:, :2]), axis=1)]
    if not p.size:
        return []
    lo, hi = p[:, :2].min(axis=0), p[:, :2].max(axis=0)
    reach = max(300.0, float(np.max(hi - lo)))
    near = []
    for r in records:
        for o in r.get("obstacles") or []:
            n, e = _footprint(o)
            if (np.min(n) <= hi[0] + reach and np.max(n) >= lo[0] - reach
                    and np.min(e) <= hi[1] + reach and np.max(e) >= lo[1] - reach):
                near.append(o)
    return near


def _draw_footprint(ax, o):
    from ..figures import _footprint

    n, e = _footprint(o)
    ax.plot(e, n, color="0.3", lw=0.4, alpha=0.25)
