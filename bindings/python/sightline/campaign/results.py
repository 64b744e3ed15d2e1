"""What a campaign keeps: runs.csv, the runs.jsonl journal that makes it resumable, and the totals."""

import csv
import io
import json
import math
import os
import pathlib

import numpy as np

from .. import _sightline


def _cell(value):
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else ""
    if isinstance(value, (list, dict)):
        return json.dumps(value)
    return str(value)


_FIGURE_COLUMNS = [
    "collided", "reached_final_waypoint", "min_clearance_m", "safety_margin_m", "frames", "duration_s",
    "localized", "outlier_fraction", "median_error_m", "avoidances", "avoidance_began_s", "avoidance_direction",
    "orbit_radius_m", "cannot_avoid", "direction_changes", "handovers", "collided_with", "collision_s", "min_terrain_clearance_m",
    "min_terrain_slant_m", "terrain_climb_s", "terrain_turn_s", "track_outside_view_s",
    "cylinder_centre_error_m", "cylinder_radius_error_m", "first_sight_s",
    "first_sight_range_m", "rejected_ambiguous", "rejected_forward_backward", "rejected_epipolar",
    "rejected_reprojection", "rejected_low_score", "rejected_other_lost",
]


def runs_csv_text(records, variable_names):
    """runs.csv of journal records: one row per run, sorted by run."""
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(["run", "seed", *variable_names, "status", *_FIGURE_COLUMNS, "error"])
    for r in sorted(records, key=lambda r: r["run"]):
        fig = r.get("figures") or {}
        writer.writerow([r["run"], r["seed"], *[_cell(r["values"].get(n)) for n in variable_names], r["status"],
                         *[_cell(fig.get(c)) for c in _FIGURE_COLUMNS], r.get("error", "")])
    return out.getvalue()


class _Journal:
    """runs.jsonl: one JSON line per finished run, appended and synced; a torn last line (a crash
    while writing) is ignored on reading."""

    def __init__(self, path):
        self.path = pathlib.Path(path)
        self.records = {}
        if self.path.exists():
            with open(self.path, encoding="utf-8") as f:
                for line in f:
                    try:
                        record = json.loads(line)
                    except json.JSONDecodeError:
                        continue  # the torn tail of an interrupted append
                    self.records.setdefault(record["run"], record)
        self._file = None

    def append(self, record):
        if record["run"] in self.records:
            return False  # a run retried after its worker died and finished twice: counted once
        if self._file is None:
            self._file = open(self.path, "a", encoding="utf-8")
            if self._file.tell() > 0:  # a torn tail must not swallow the next record
                with open(self.path, "rb") as f:
                    f.seek(-1, os.SEEK_END)
                    if f.read(1) != b"\n":
                        self._file.write("\n")
        self._file.write(json.dumps(record, separators=(",", ":")) + "\n")
        self._file.flush()
        os.fsync(self._file.fileno())
        self.records[record["run"]] = record
        return True

    def close(self):
        if self._file is not None:
            self._file.close()
            self._file = None


def _percentiles(values, ps):
    values = np.asarray([v for v in values if v is not None and math.isfinite(v)], dtype=float)
    if values.size == 0:
        return {f"p{p}": None for p in ps}
    return {f"p{p}": float(np.percentile(values, p)) for p in ps}


def totals(records, elapsed_s, engine, workers, ran):
    """campaign.json's figures from the journal records."""
    done = list(records)
    ok = [r for r in done if r["status"] != "error"]
    figs = [r["figures"] for r in ok]
    # Clearance is to built obstacles' footprints: a terrain-only encounter has none (its collision
    # with the ground still counts), so the share of clear runs is over the runs that have one.
    clearance = [f["min_clearance_m"] for f in figs]
    half_margin = [f["min_clearance_m"] >= f["safety_margin_m"] / 2 for f in figs if f["min_clearance_m"] is not None]
    return {
        "runs": len(done),
        "completed": len(ok),
        "errors": len(done) - len(ok),
        "collisions": sum(bool(f["collided"]) for f in figs),
        "collisions_with_terrain": sum(f.get("collided_with") == "terrain" for f in figs),
        "terrain_clearance_m": _percentiles([f.get("min_terrain_slant_m") for f in figs], (1, 5, 50)),
        "reached_final_waypoint": sum(bool(f["reached_final_waypoint"]) for f in figs),
        "avoided": sum(f["avoidances"] > 0 for f in figs),
        "cannot_avoid": sum(bool(f["cannot_avoid"]) for f in figs),
        "clearance_m": _percentiles(clearance, (1, 5, 50)),
        "runs_with_clearance": len(half_margin),
        "clearance_at_least_half_margin": (sum(half_margin) / len(half_margin)) if half_margin else None,
        "outlier_fraction": _percentiles([f["outlier_fraction"] for f in figs], (50, 95)),
        "cylinder_centre_error_m": _percentiles([f["cylinder_centre_error_m"] for f in figs], (50, 95)),
        "cylinder_radius_error_m": _percentiles([f["cylinder_radius_error_m"] for f in figs], (5, 50, 95)),
        "this_session": {"runs": ran, "elapsed_s": elapsed_s,
                         "runs_per_minute": ran / elapsed_s * 60 if elapsed_s > 0 and ran else None,
                         "mean_run_s": float(np.mean([r["wall_s"] for r in done])) if done else None},
        "run_seconds_total": float(sum(r["wall_s"] for r in done)),  # every run's own wall time, all sessions
        "engine": engine,
        "workers": workers,
        "version": _sightline.__version__,
    }


