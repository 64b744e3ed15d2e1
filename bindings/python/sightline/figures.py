"""The figures of a simulated run (the reference paper's figs. 4, 5, 6 and 8), drawn from its folder.

``figures(run_dir)`` reads the files ``sightline.simulate`` / ``sightline fly`` write (summary.json,
trajectory.csv, features.csv, cylinders.csv, obstacles.csv; columns in sightline/sim/flight.hpp)
and draws into ``<run_dir>/figures/``:

- ``overhead.png`` (figs. 6 and 8): north up, east right; the obstacles' true footprints, the path
  flown coloured by mode, the waypoints, the avoided cylinder (the last estimate bold, a few earlier
  ones faint), the orbit circle and the located features;
- ``features_face.png`` (fig. 4): the located features near the obstacle they hit, estimate against
  truth, seen from above with the true footprint;
- ``error_range.png`` (fig. 5): localisation error against range, every feature and the median per
  range bin.

A run without features or without an avoidance still gets every figure, drawn from what exists.
Uses matplotlib's Agg canvas only (no pyplot, no global state, no display). Each PNG is written
whole or not at all. ``python3 -m sightline.figures RUN_DIR`` does the same from a shell.
"""

import csv
import json
import math
import pathlib
import sys
import types

import numpy as np

from ._atomic import save_figure_atomically

__all__ = ["figures", "main"]

# true_object in features.csv: -1 sky, 0 terrain, i + 1 obstacle i (sightline/sim/renderer.hpp).
_TERRAIN = 0
_MODE_COLOURS = {"following": "tab:blue", "avoiding": "tab:red"}


def _matplotlib():
    try:
        from matplotlib.figure import Figure
    except ImportError as e:
        raise ImportError(f"sightline.figures needs matplotlib: install python3-matplotlib ({e})") from e
    return Figure


def _read_csv(path):
    """The rows of a CSV file as dicts of strings; [] when the file is absent."""
    if not path.exists():
        return []
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def _column(rows, name):
    """One column as float64, empty cells (and absent columns) as NaN."""
    values = []
    for row in rows:
        cell = row.get(name)
        try:
            values.append(float(cell) if cell not in (None, "") else math.nan)
        except ValueError:
            values.append(math.nan)
    return np.asarray(values, dtype=np.float64)


class _Run:
    """What the figures need from a run folder, read once."""

    def __init__(self, run_dir):
        self.dir = run_dir
        summary_path = run_dir / "summary.json"
        self.summary = json.loads(summary_path.read_text(encoding="utf-8")) if summary_path.exists() else {}
        self.trajectory = _read_csv(run_dir / "trajectory.csv")
        self.features = _read_csv(run_dir / "features.csv")
        self.cylinders = _read_csv(run_dir / "cylinders.csv")
        self.obstacles = _read_csv(run_dir / "obstacles.csv")

    @property
    def name(self):
        scenario = self.summary.get("scenario") or {}
        return scenario.get("name") or self.dir.name

    def waypoints(self):
        points = (self.summary.get("scenario") or {}).get("waypoints") or []
        return np.asarray([p[:2] for p in points], dtype=np.float64).reshape(-1, 2)

    def avoided_cylinders(self):
        return [row for row in self.cylinders if row.get("avoided", "").strip() == "1"]


def _footprint(row):
    """An obstacle's true footprint as (north, east) outline points (closed), from obstacles.csv."""
    n0, e0 = float(row["north"]), float(row["east"])
    if row.get("shape") == "cylinder":
        t = np.linspace(0.0, 2.0 * math.pi, 97)
        r = float(row["radius"])
        return n0 + r * np.cos(t), e0 + r * np.sin(t)
    half_n, half_e = float(row["size_north"]) / 2, float(row["size_east"]) / 2
    local_n = np.array([half_n, half_n, -half_n, -half_n, half_n])
    local_e = np.array([-half_e, half_e, half_e, -half_e, -half_e])
    # Yaw is clockwise from north seen from above: the box's north axis points along (cos, sin).
    yaw = math.radians(float(row.get("yaw_deg") or 0.0))
    c, s = math.cos(yaw), math.sin(yaw)
    return n0 + c * local_n - s * local_e, e0 + s * local_n + c * local_e


def _draw_obstacles(ax, run, label="obstacle (truth)"):
    for i, row in enumerate(run.obstacles):
        north, east = _footprint(row)
        ax.fill(east, north, facecolor="0.85", edgecolor="0.25", linewidth=1.2, label=label if i == 0 else None)


def _circle(ax, north, east, radius, **style):
    t = np.linspace(0.0, 2.0 * math.pi, 181)
    ax.plot(east + radius * np.sin(t), north + radius * np.cos(t), **style)


def _draw_path(ax, run):
    north, east = _column(run.trajectory, "north"), _column(run.trajectory, "east")
    modes = [row.get("mode", "following") for row in run.trajectory]
    labelled = set()
    start = 0
    # One line per run of equal mode, each joined to the next so the path has no gaps.
    for i in range(1, len(modes) + 1):
        if i < len(modes) and modes[i] == modes[start]:
            continue
        mode = modes[start]
        end = min(i + 1, len(modes))
        ax.plot(east[start:end], north[start:end], color=_MODE_COLOURS.get(mode, "tab:green"), linewidth=1.6,
                label=f"path ({mode})" if mode not in labelled else None)
        labelled.add(mode)
        start = i


def _draw_avoidance(ax, run):
    avoided = run.avoided_cylinders()
    centre = run.summary.get("cylinder")
    if avoided:
        # A few estimates along the avoidance, the last included, faint: how the cylinder changed as
        # the view did (near the end only the near corner is in view). Bold: the summary's cylinder,
        # their mean over the frames avoided, which the summary compares with the truth.
        picks = avoided[:: max(1, len(avoided) // 4)][:4] + [avoided[-1]]
        for k, row in enumerate(picks):
            _circle(ax, float(row["center_n"]), float(row["center_e"]), float(row["radius"]),
                    color="tab:orange", linewidth=0.8, alpha=0.4, label="estimates while avoiding" if k == 0 else None)
        if centre:
            _circle(ax, centre["center_n"], centre["center_e"], centre["radius"], color="tab:orange", linewidth=2.4,
                    label=f"avoided cylinder (mean of {centre.get('frames', len(avoided))} estimates)")
    if centre:
        centre_n, centre_e = centre["center_n"], centre["center_e"]
    elif avoided:
        centre_n = float(np.mean(_column(avoided, "center_n")))
        centre_e = float(np.mean(_column(avoided, "center_e")))
    else:
        return
    for i, a in enumerate(run.summary.get("avoidance") or []):
        radius = a.get("orbit_radius_m", a.get("orbit_radius"))
        if radius:
            _circle(ax, centre_n, centre_e, radius, color="tab:purple", linestyle="--", linewidth=1.2,
                    label="orbit" if i == 0 else None)


def _overhead(Figure, run):
    fig = Figure(figsize=(8, 7), dpi=120)
    ax = fig.add_subplot()
    _draw_obstacles(ax, run)
    north, east = _column(run.features, "north"), _column(run.features, "east")
    if north.size:
        ax.plot(east, north, linestyle="none", marker=".", markersize=2, color="0.35", label="located features")
    _draw_avoidance(ax, run)
    _draw_path(ax, run)
    waypoints = run.waypoints()
    if waypoints.size:
        ax.plot(waypoints[:, 1], waypoints[:, 0], linestyle=":", color="0.5", marker="s", markersize=6,
                markerfacecolor="white", markeredgecolor="black", label="waypoints")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.set_title(f"{run.name}: overhead view")
    ax.grid(True, linewidth=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="best", fontsize=8)
    return fig


def _face_obstacle(run, objects):
    """The obstacle index most of the located features hit (None when none hit an obstacle)."""
    hits = objects[np.isfinite(objects) & (objects > _TERRAIN)].astype(int) - 1
    hits = hits[hits < len(run.obstacles)]
    return int(np.bincount(hits).argmax()) if hits.size else None


def _features_face(Figure, run):
    fig = Figure(figsize=(8, 6), dpi=120)
    ax = fig.add_subplot()
    objects = _column(run.features, "true_object")
    index = _face_obstacle(run, objects)
    if index is not None:
        on_face = objects == index + 1
        est_n, est_e = _column(run.features, "north")[on_face], _column(run.features, "east")[on_face]
        true_n, true_e = _column(run.features, "true_north")[on_face], _column(run.features, "true_east")[on_face]
        north, east = _footprint(run.obstacles[index])
        ax.plot(east, north, color="0.2", linewidth=1.5, label=f"obstacle {index} (truth)")
        for i in range(est_n.size):  # each estimate joined to its truth: the error seen from above
            ax.plot([true_e[i], est_e[i]], [true_n[i], est_n[i]], color="0.7", linewidth=0.5)
        ax.plot(true_e, true_n, linestyle="none", marker="x", markersize=4, color="tab:green", label="true point")
        ax.plot(est_e, est_n, linestyle="none", marker=".", markersize=4, color="tab:red", label="estimate")
        # Near the obstacle: the truths' extent with a margin, widened to hold the estimates' bulk.
        n_all = np.concatenate([true_n, np.nanpercentile(est_n, [5, 95])])
        e_all = np.concatenate([true_e, np.nanpercentile(est_e, [5, 95])])
        margin = 0.15 * max(np.nanmax(n_all) - np.nanmin(n_all), np.nanmax(e_all) - np.nanmin(e_all), 10.0)
        ax.set_xlim(np.nanmin(e_all) - margin, np.nanmax(e_all) + margin)
        ax.set_ylim(np.nanmin(n_all) - margin, np.nanmax(n_all) + margin)
        ax.set_title(f"{run.name}: {est_n.size} located features on obstacle {index}, from above")
        ax.legend(loc="best", fontsize=8)
    else:
        _draw_obstacles(ax, run)
        ax.text(0.5, 0.5, "no located features on an obstacle", transform=ax.transAxes, ha="center", va="center")
        ax.set_title(f"{run.name}: located features")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.grid(True, linewidth=0.3)
    return fig


# The range of interest of the error figure: the scorer's finite range bins end at 400 m
# (core/sim/src/scoring.cpp); beyond lie features on the horizon whose true point is kilometres away.
_RANGE_OF_INTEREST_M = 400.0


def _error_range(Figure, run):
    """Every feature's error against its range within the range of interest, the median per range
    bin at the bin's centre, and a note of what lies beyond the axes (far ranges, errors above the
    99th percentile), so a few horizon points cannot stretch the axes to 100 km."""
    fig = Figure(figsize=(8, 5), dpi=120)
    ax = fig.add_subplot()
    error, distance = _column(run.features, "error"), _column(run.features, "range")
    known = np.isfinite(error) & np.isfinite(distance)
    near = known & (distance <= _RANGE_OF_INTEREST_M)
    far = int((known & ~near).sum())
    top = float(np.percentile(error[near], 99)) * 1.15 if near.any() else 1.0
    top = max(top, 1.0)
    shown = near & (error <= top)
    above = int((near & ~shown).sum())
    if shown.any():
        ax.plot(distance[shown], error[shown], linestyle="none", marker=".", markersize=3, alpha=0.5,
                color="tab:blue", label=f"features ({int(shown.sum())} of {int(known.sum())})")
    bins = [b for b in (run.summary.get("features") or {}).get("error_by_range") or []
            if b.get("count") and b.get("median_error_m") is not None and b["to_m"] <= _RANGE_OF_INTEREST_M]
    if bins:
        centres = [(b["from_m"] + b["to_m"]) / 2 for b in bins]
        ax.plot(centres, [b["median_error_m"] for b in bins], marker="o", color="tab:red", linewidth=1.8,
                label="median per range bin")
    notes = []
    if far:
        far_errors = error[known & ~near]
        notes.append(f"{far} features beyond {_RANGE_OF_INTEREST_M:.0f} m (errors "
                     f"{far_errors.min():,.0f} to {far_errors.max():,.0f} m)")
    if above:
        notes.append(f"{above} with errors above {top:.1f} m")
    if notes:
        fig.subplots_adjust(bottom=0.17)
        fig.text(0.5, 0.015, "Not shown: " + "; ".join(notes) + ".", ha="center", va="bottom", fontsize=8,
                 color="0.3")
    if not shown.any() and not bins:
        ax.text(0.5, 0.5, "no located features" if not known.any() else "no features within the range of interest",
                transform=ax.transAxes, ha="center", va="center")
    else:
        ax.legend(loc="upper left", fontsize=8)
    ax.set_xlabel("true range at the last observation (m)")
    ax.set_ylabel("localisation error (m)")
    ax.set_title(f"{run.name}: localisation error against range")
    right = max(float(distance[shown].max()) if shown.any() else 0.0, max((b["to_m"] for b in bins), default=0.0))
    ax.set_xlim(0, min(_RANGE_OF_INTEREST_M, right * 1.05) if right > 0 else _RANGE_OF_INTEREST_M)
    ax.set_ylim(0, top)
    ax.grid(True, linewidth=0.3)
    return fig


def figures(run_dir):
    """figures(run_dir) -> list[pathlib.Path]

    Draws overhead.png, features_face.png and error_range.png into ``<run_dir>/figures/`` from the
    run's files and returns their paths. Raises FileNotFoundError when run_dir is not a folder and
    ImportError when matplotlib is missing (install python3-matplotlib).
    """
    Figure = _matplotlib()
    run_dir = pathlib.Path(run_dir)
    if not run_dir.is_dir():
        raise FileNotFoundError(f"figures: run folder {str(run_dir)!r} does not exist")
    run = _Run(run_dir)
    out = run_dir / "figures"
    out.mkdir(exist_ok=True)
    written = []
    for name, draw in (("overhead", _overhead), ("features_face", _features_face), ("error_range", _error_range)):
        path = out / f"{name}.png"
        save_figure_atomically(draw(Figure, run), path)
        written.append(path)
    return written


def main(argv=None):
    """``python3 -m sightline.figures RUN_DIR``: 0 when drawn, 2 for a bad folder, 1 without matplotlib."""
    import argparse

    parser = argparse.ArgumentParser(prog="python3 -m sightline.figures", description=__doc__.split("\n\n")[0])
    parser.add_argument("run_dir", help="a run's output folder (summary.json, trajectory.csv, ...)")
    args = parser.parse_args(argv)
    try:
        paths = figures(args.run_dir)
    except FileNotFoundError as e:
        print(f"sightline figures: error: {e}", file=sys.stderr)
        return 2
    except ImportError as e:
        print(f"sightline figures: {e}", file=sys.stderr)
        return 1
    for path in paths:
        print(path)
    return 0


class _CallableModule(types.ModuleType):
    """``import sightline.figures`` rebinds ``sightline.figures`` to this module; calling it still draws."""

    def __call__(self, run_dir):
        return figures(run_dir)


sys.modules[__name__].__class__ = _CallableModule

if __name__ == "__main__":
    sys.exit(main())
