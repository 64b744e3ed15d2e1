"""One run, on a worker: the sampled scenario flown, and the figures the campaign keeps of it."""

import csv
import math
import pathlib
import tempfile
import time

from ..simulate import simulate as _simulate


def _read_rows(path):
    if not path.exists():
        return []
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def _float(cell):
    try:
        return float(cell) if cell not in (None, "") else math.nan
    except ValueError:
        return math.nan


def _figures_of_run(summary, run_dir):
    """Every summary figure as flat columns, plus what the campaign derives from the run's files."""
    f = summary.get("features") or {}
    rejections = summary.get("rejections") or {}
    avoidances = summary.get("avoidance") or []
    safety_margin = summary["scenario"]["avoidance"]["safety_margin"]
    row = {
        "collided": bool(summary["collided"]),
        "reached_final_waypoint": bool(summary["reached_final_waypoint"]),
        "min_clearance_m": summary.get("min_clearance_m"),
        "safety_margin_m": safety_margin,
        "frames": summary["frames"],
        "duration_s": summary["duration_s"],
        "localized": f.get("localized"),
        "outlier_fraction": f.get("outlier_fraction"),
        "median_error_m": f.get("median_error_m"),
        "avoidances": len(avoidances),
        "avoidance_began_s": avoidances[0]["began_s"] if avoidances else None,
        "avoidance_direction": avoidances[0]["direction"] if avoidances else "",
        "orbit_radius_m": avoidances[0]["orbit_radius_m"] if avoidances else None,
        "cannot_avoid": any(a.get("cannot_avoid", False) for a in avoidances)
        or (summary.get("terrain_guard") or {}).get("escapes", 0) > 0,
        "direction_changes": sum(a.get("direction_changes", 0) for a in avoidances),
        "handovers": sum(a.get("handed_over_s") is not None for a in avoidances),
        "collided_with": ((summary.get("collision") or {}).get("with") or ""),
        "collision_s": (summary.get("collision") or {}).get("time_s"),
        "min_terrain_clearance_m": (summary.get("min_terrain_clearance_m") or {}).get("vertical"),
        "min_terrain_slant_m": (summary.get("min_terrain_clearance_m") or {}).get("slant"),
        "terrain_climb_s": (summary.get("terrain_guard") or {}).get("climbing_s"),
        "terrain_turn_s": (summary.get("terrain_guard") or {}).get("turning_s"),
        "track_outside_view_s": summary.get("track_outside_view_s"),
    }
    c, t = summary.get("cylinder"), summary.get("cylinder_truth")
    row["cylinder_centre_error_m"] = math.hypot(c["center_n"] - t["center_n"], c["center_e"] - t["center_e"]) if c and t else None
    row["cylinder_radius_error_m"] = c["radius"] - t["radius"] if c and t else None
    for name in ("ambiguous", "forward_backward", "epipolar", "reprojection", "low_score", "other_lost"):
        row[f"rejected_{name}"] = rejections.get(name)

    trajectory = _read_rows(run_dir / "trajectory.csv")
    clearance_by_frame = {int(r["frame"]): _float(r["clearance"]) for r in trajectory}
    first = next(iter(_read_rows(run_dir / "cylinders.csv")), None)
    row["first_sight_s"] = _float(first["time"]) if first else None
    sight_range = clearance_by_frame.get(int(first["frame"]), math.nan) if first else math.nan
    row["first_sight_range_m"] = sight_range if math.isfinite(sight_range) else None
    rate = summary["scenario"]["camera"]["frame_rate"]
    step = max(1, int(round(rate / 2)))  # the path at 2 points a second
    picked = trajectory[::step] + ([trajectory[-1]] if trajectory and (len(trajectory) - 1) % step else [])
    path = [[round(_float(r["north"]), 2), round(_float(r["east"]), 2)] for r in picked]
    obstacles = _read_rows(run_dir / "obstacles.csv")
    return row, path, obstacles


def _status(row):
    return "collision" if row.get("collided") else "ok"


def fly_run(base, spec, run_dir=None):
    """Flies one RunSpec (on a Dask worker or here) and returns its journal record: never raises for
    a run that fails, which is recorded with its error."""
    started = time.perf_counter()
    record = {"run": spec.index, "seed": spec.seed, "values": spec.values}
    try:
        with tempfile.TemporaryDirectory(prefix="sightline-run-") as tmp:
            out = pathlib.Path(run_dir) if run_dir else pathlib.Path(tmp)
            summary = _simulate(base, out, threads=1, video=False, overrides=spec.overrides)
            row, path, obstacles = _figures_of_run(summary, out)
        record.update(figures=row, status=_status(row), error="", path=path, obstacles=obstacles)
    except Exception as e:  # noqa: BLE001 - a failed run is a result of the campaign, not its end
        record.update(figures={}, status="error", error=f"{type(e).__name__}: {e}", path=[], obstacles=[])
    record["wall_s"] = time.perf_counter() - started
    return record


