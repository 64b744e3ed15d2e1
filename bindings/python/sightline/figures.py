"""The figures of a simulated run (the reference paper's figs. 4, 5, 6 and 8), drawn from its folder.

``figures(run_dir)`` reads the files ``sightline.simulate`` / ``sightline fly`` write (summary.json,
trajectory.csv, features.csv, cylinders.csv, obstacles.csv; columns in sightline/sim/flight.hpp)
and draws into ``<run_dir>/figures/``:

- ``overhead.png`` (figs. 6 and 8): north up, east right; the known terrain (shaded, with contours)
  when it is not flat, the obstacles' true footprints, the path flown coloured by mode, the
  waypoints, each avoidance's own cylinder (bold: its mean estimate; faint: a few estimates along
  it) and orbit, the located features, and the collision (a cross with its time) if there was one.
  The view holds the path, the waypoints and the obstacles; features beyond it are not drawn;
- ``profile.png``: the vehicle's altitude and its command along the distance flown, against the
  terrain straight below (filled), the terrain guard's climbs and turns shaded, the lowest
  clearance and any collision marked;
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
_MODE_COLOURS = {"following": "tab:blue", "avoiding": "tab:red", "climbing": "tab:cyan", "turning": "tab:olive"}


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


def _avoidance_spans(run):
    """Each avoidance's (first, last) time, from the summary's began/resumed times."""
    times = _column(run.trajectory, "time")
    end = float(times[-1]) if times.size else math.inf
    spans = []
    for a in run.summary.get("avoidance") or []:
        resumed = a.get("resumed_s")
        spans.append((a.get("began_s", 0.0), resumed if resumed is not None else end))
    return spans


def _draw_avoidance(ax, run):
    avoided = run.avoided_cylinders()
    avoidances = run.summary.get("avoidance") or []
    spans = _avoidance_spans(run)
    times = _column(avoided, "time")
    for i, a in enumerate(avoidances):
        # Each avoidance's own estimates: a few along it, faint (how the cylinder changed as the
        # view did), and bold its mean over the frames avoided, which the summary compares with the
        # truth; its orbit around that mean.
        began, ended = spans[i]
        own = [row for row, t in zip(avoided, times) if began - 1e-9 <= t <= ended + 1e-9]
        if own:
            picks = own[:: max(1, len(own) // 4)][:4] + [own[-1]]
            for row in picks:
                _circle(ax, float(row["center_n"]), float(row["center_e"]), float(row["radius"]),
                        color="tab:orange", linewidth=0.8, alpha=0.4,
                        label="estimates while avoiding" if i == 0 and row is picks[0] else None)
        model = a.get("cylinder")
        if model:
            _circle(ax, model["center_n"], model["center_e"], model["radius"], color="tab:orange", linewidth=2.4,
                    label="avoided cylinder (mean of its estimates)" if i == 0 else None)
            ax.annotate(f"{i + 1}", (model["center_e"], model["center_n"]), color="tab:orange", fontsize=9,
                        ha="center", va="center", fontweight="bold")
        elif own:
            model = {"center_n": float(np.mean(_column(own, "center_n"))),
                     "center_e": float(np.mean(_column(own, "center_e")))}
        radius = a.get("orbit_radius_m", a.get("orbit_radius"))
        if model and radius:
            _circle(ax, model["center_n"], model["center_e"], radius, color="tab:purple", linestyle="--",
                    linewidth=1.2, label="orbit" if i == 0 else None)


def _scenario_terrain(run):
    """The run's known terrain as a sightline.Terrain, or None when flat or its file is not found."""
    spec = (run.summary.get("scenario") or {}).get("terrain") or {}
    kind, path = spec.get("kind"), spec.get("path")
    if kind not in ("heightmap", "mesh") or not path:
        return None
    candidates = [pathlib.Path(path), pathlib.Path.cwd() / path, run.dir / path]
    found = next((c for c in candidates if c.is_file()), None)
    if found is None:
        return None
    from . import _sightline

    try:
        if kind == "mesh":
            return _sightline.Terrain.from_mesh(str(found))
        return _sightline.Terrain.from_heightmap(
            str(found), origin=(spec.get("origin_north", 0.0), spec.get("origin_east", 0.0)),
            cell_size=spec.get("cell_size", 1.0), height_scale=spec.get("height_scale", 1.0),
            height_offset=spec.get("height_offset", 0.0))
    except (ValueError, RuntimeError):
        return None


def _extent(run):
    """(east_min, east_max, north_min, north_max) holding the path, the waypoints and the obstacles,
    with a margin of a tenth of the larger side (at least 20 m)."""
    east = [_column(run.trajectory, "east"), run.waypoints()[:, 1]]
    north = [_column(run.trajectory, "north"), run.waypoints()[:, 0]]
    flown_e, flown_n = np.concatenate(east), np.concatenate(north)
    flown_e, flown_n = flown_e[np.isfinite(flown_e)], flown_n[np.isfinite(flown_n)]
    # Obstacles far from everything flown (a campaign parks unused ones kilometres away) stay out.
    reach = max(300.0, np.ptp(flown_e) if flown_e.size else 0.0, np.ptp(flown_n) if flown_n.size else 0.0)
    for row in run.obstacles:
        n, e = _footprint(row)
        if flown_e.size and (np.min(e) > flown_e.max() + reach or np.max(e) < flown_e.min() - reach
                             or np.min(n) > flown_n.max() + reach or np.max(n) < flown_n.min() - reach):
            continue
        north.append(n)
        east.append(e)
    e, n = np.concatenate(east), np.concatenate(north)
    e, n = e[np.isfinite(e)], n[np.isfinite(n)]
    if not e.size:
        return None
    pad = max(20.0, 0.1 * max(np.ptp(e), np.ptp(n)))
    e0, e1, n0, n1 = e.min() - pad, e.max() + pad, n.min() - pad, n.max() + pad
    # Neither side under 40% of the other: a long straight path still leaves room to see a detour.
    width, height = max(e1 - e0, 0.4 * (n1 - n0)), max(n1 - n0, 0.4 * (e1 - e0))
    ce, cn = (e0 + e1) / 2, (n0 + n1) / 2
    return ce - width / 2, ce + width / 2, cn - height / 2, cn + height / 2


def _draw_terrain(ax, run, extent):
    terrain = _scenario_terrain(run)
    if terrain is None or extent is None:
        return
    e0, e1, n0, n1 = extent
    east, north = np.meshgrid(np.linspace(e0, e1, 240), np.linspace(n0, n1, 240))
    heights = terrain.heights_at(np.column_stack([north.ravel(), east.ravel()])).reshape(north.shape)
    if not np.isfinite(heights).any() or np.nanmax(heights) - np.nanmin(heights) < 0.5:
        return
    # A hill shade (light from the north-west) under contours every "nice" step.
    dn, de = np.gradient(np.nan_to_num(heights, nan=np.nanmin(heights)), north[:, 0], east[0, :])
    slope = np.arctan(np.hypot(dn, de))
    aspect = np.arctan2(-de, dn)
    shade = np.cos(slope) * math.cos(math.radians(45)) + np.sin(slope) * math.sin(math.radians(45)) * np.cos(
        aspect - math.radians(315 - 180))
    ax.imshow(shade, extent=(e0, e1, n0, n1), origin="lower", cmap="gray", vmin=-1, vmax=1.3, alpha=0.55,
              zorder=0)
    span = np.nanmax(heights) - np.nanmin(heights)
    step = next(s for s in (1, 2, 5, 10, 20, 25, 50, 100, 200, 500, 1000) if span / s <= 12)
    # From the first level above the lowest ground: a contour on a plain traces its quantisation.
    levels = np.arange(math.floor(np.nanmin(heights) / step) * step + step, np.nanmax(heights) + step, step)
    lines = ax.contour(east, north, heights, levels=levels, colors="tab:brown", linewidths=0.6, alpha=0.8,
                       zorder=1)
    ax.clabel(lines, fontsize=6, fmt="%g m")
    ax.plot([], [], color="tab:brown", linewidth=0.6, label=f"terrain contours ({step:g} m)")


def _draw_collision(ax, run):
    collision = run.summary.get("collision")
    if not collision:
        return
    what = "terrain" if collision.get("with") == "terrain" else f"obstacle {collision.get('obstacle')}"
    ax.plot([collision["east"]], [collision["north"]], marker="X", markersize=13, color="crimson",
            markeredgecolor="black", linestyle="none", zorder=6,
            label=f"collision with {what} at t = {collision['time_s']:.1f} s")


def _overhead(Figure, run):
    extent = _extent(run)
    # The axes take the scene's shape, and the legend goes under them, off the drawing.
    aspect = (extent[3] - extent[2]) / (extent[1] - extent[0]) if extent is not None else 0.8
    fig = Figure(figsize=(9, min(10.0, max(4.0, 7.6 * aspect + 1.7))), dpi=120, layout="constrained")
    ax = fig.add_subplot()
    _draw_terrain(ax, run, extent)
    _draw_obstacles(ax, run)
    north, east = _column(run.features, "north"), _column(run.features, "east")
    if extent is not None:
        inside = (east >= extent[0]) & (east <= extent[1]) & (north >= extent[2]) & (north <= extent[3])
        north, east = north[inside], east[inside]
    if north.size:
        ax.plot(east, north, linestyle="none", marker=".", markersize=2, color="0.35", label="located features")
    _draw_avoidance(ax, run)
    _draw_path(ax, run)
    _draw_collision(ax, run)
    waypoints = run.waypoints()
    if waypoints.size:
        ax.plot(waypoints[:, 1], waypoints[:, 0], linestyle=":", color="0.5", marker="s", markersize=6,
                markerfacecolor="white", markeredgecolor="black", label="waypoints")
    if extent is not None:
        ax.set_xlim(extent[0], extent[1])
        ax.set_ylim(extent[2], extent[3])
    ax.set_aspect("equal", adjustable="box" if extent is not None else "datalim")
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.set_title(f"{run.name}: overhead view")
    ax.grid(True, linewidth=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=3, fontsize=8, frameon=False)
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


def _profile(Figure, run):
    fig = Figure(figsize=(9, 4.2), dpi=120)
    ax = fig.add_subplot()
    north, east = _column(run.trajectory, "north"), _column(run.trajectory, "east")
    altitude, command = _column(run.trajectory, "altitude"), _column(run.trajectory, "command_altitude")
    ground, slant = _column(run.trajectory, "ground_altitude"), _column(run.trajectory, "terrain_clearance")
    modes = [row.get("mode", "following") for row in run.trajectory]
    if not north.size:
        ax.text(0.5, 0.5, "no trajectory", ha="center", va="center", transform=ax.transAxes)
        return fig
    distance = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(north), np.diff(east)))])
    finite = np.isfinite(ground)
    if finite.any():
        floor = np.nanmin(ground) - 5
        ax.fill_between(distance, floor, np.where(finite, ground, np.nan), color="tab:brown", alpha=0.35,
                        label="terrain below")
    for mode, colour in (("climbing", "tab:cyan"), ("turning", "tab:olive"), ("avoiding", "tab:red")):
        on = np.array([m == mode for m in modes])
        if on.any():
            ax.fill_between(distance, 0, 1, where=on, transform=ax.get_xaxis_transform(), color=colour,
                            alpha=0.12, linewidth=0, label=f"{mode}")
    ax.plot(distance, command, color="0.4", linestyle="--", linewidth=1.0, label="commanded altitude")
    ax.plot(distance, altitude, color="tab:blue", linewidth=1.6, label="vehicle altitude")
    if np.isfinite(slant).any():
        i = int(np.nanargmin(slant))
        ax.annotate(f"lowest clearance {slant[i]:.1f} m", (distance[i], altitude[i]), xytext=(0, -28),
                    textcoords="offset points", ha="center", fontsize=8,
                    arrowprops={"arrowstyle": "->", "color": "0.3"})
    collision = run.summary.get("collision")
    if collision:
        times = _column(run.trajectory, "time")
        i = int(np.argmin(np.abs(times - collision["time_s"])))
        what = "terrain" if collision.get("with") == "terrain" else f"obstacle {collision.get('obstacle')}"
        ax.plot([distance[i]], [altitude[i]], marker="X", markersize=12, color="crimson", markeredgecolor="black",
                linestyle="none", label=f"collision with {what} at t = {collision['time_s']:.1f} s")
    top = np.nanmax(np.concatenate([altitude, command, ground[np.isfinite(ground)]]))
    ax.set_ylim(top=top + 0.15 * max(top - ax.get_ylim()[0], 10))
    ax.set_xlabel("distance flown (m)")
    ax.set_ylabel("altitude (m)")
    ax.set_title(f"{run.name}: altitude profile over the terrain")
    ax.grid(True, linewidth=0.3)
    ax.legend(loc="best", fontsize=8)
    return fig


def figures(run_dir):
    """figures(run_dir) -> list[pathlib.Path]

    Draws overhead.png, profile.png, features_face.png and error_range.png into ``<run_dir>/figures/`` from the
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
    for name, draw in (("overhead", _overhead), ("profile", _profile), ("features_face", _features_face),
                       ("error_range", _error_range)):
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
