"""``sightline.replay`` and ``sightline.record``: recorded flights from Python.

``replay`` runs a recorded flight (the camera's video, its telemetry and an OpenCV camera
calibration; formats in docs/telemetry.md) through the pipeline, as ``sightline replay`` does, and
returns its tables as dicts of numpy arrays, one per CSV column with the CSV's name and units.
``record`` flies a scenario and writes it as such a recording (``sightline fly --record``).
"""

import json
import os

from . import _sightline
from .simulate import _override_strings, _source

__all__ = ["record", "replay"]


def _path(value, name, optional=True):
    if value is None and optional:
        return ""
    if isinstance(value, (str, os.PathLike)):
        return os.fspath(value)
    raise TypeError(f"replay: {name} must be a path (str or os.PathLike), got {type(value).__name__}")


def replay(video, telemetry, calibration, *, mount=None, terrain=None, waypoints=None, settings=None,
           fps=None, time_offset=0.0, origin=None, out_dir=None, backend="auto", threads=0, video_out=False,
           overrides=None, **keyword_overrides):
    """replay(video, telemetry, calibration, *, mount=None, terrain=None, waypoints=None, settings=None, fps=None, time_offset=0.0, origin=None, out_dir=None, backend="auto", threads=0, video_out=False, overrides=None, **overrides) -> dict

    Replays a recorded flight: tracking, localisation, the map, its clusters and cylinders, and with
    ``waypoints`` the avoidance decision at each frame (the vehicle is not moved).

    video: a file or image-sequence pattern OpenCV's VideoCapture opens; telemetry: the native CSV
    or a folder of PX4 ulog2csv files; calibration: OpenCV's FileStorage YAML/XML; mount: the
    camera's mounting (YAML); terrain: an altitude (flat ground), a .obj/.ply mesh or a scenario
    file whose terrain is used; waypoints: CSV north,east,altitude; settings: a scenario file for
    the pipeline's parameters, with overrides as for simulate(). fps: frame i at i / fps seconds
    (default: the container's timestamps); time_offset: seconds added to video time to get
    telemetry time; origin: (latitude, longitude, altitude) of NED's origin for geodetic telemetry.
    With out_dir the run's files are written there as the CLI writes them (the overlay video only
    with video_out=True).

    Returns {"features", "cylinders", "decisions", "trajectory": dicts of 1-D arrays (the CSV
    columns: features id, north, east, down, range, track_length, observations, frame; cylinders
    frame, time, label, count, center_n, center_e, radius, top, bottom (NaN when open), avoided;
    decisions frame, time, avoiding, command_course (degrees), command_altitude, command_airspeed,
    target_waypoint, obstacle_label (-1 when none), obstacle_n, obstacle_e, obstacle_radius,
    direction, orbit_radius, cannot_avoid; trajectory frame, time, video_time, north, east,
    altitude, yaw, pitch, roll (degrees)), "summary": dict}.

    Every bad input raises ValueError (sightline.Error) naming the file and the problem before any
    frame is processed.
    """
    if terrain is not None and not isinstance(terrain, (str, os.PathLike)):
        if isinstance(terrain, bool) or not isinstance(terrain, (int, float)):
            raise TypeError(f"replay: terrain must be an altitude or a path, got {type(terrain).__name__}")
        terrain = repr(float(terrain))
    if origin is not None:
        origin = tuple(float(v) for v in origin)
        if len(origin) != 3:
            raise ValueError(f"replay: origin must be (latitude, longitude, altitude), got {len(origin)} values")
    result = _sightline._replay(
        _path(video, "video", False), _path(telemetry, "telemetry", False), _path(calibration, "calibration", False),
        _path(mount, "mount"), "" if terrain is None else os.fspath(terrain), _path(waypoints, "waypoints"),
        _path(settings, "settings"), _override_strings(overrides, keyword_overrides),
        None if fps is None else float(fps), float(time_offset), origin,
        None if out_dir is None else os.fspath(out_dir), backend, int(threads), bool(video_out),
    )
    result["summary"] = json.loads(result.pop("summary_json"))
    return result


def record(scenario, record_dir, out_dir=None, *, backend="auto", threads=0, video=False, overrides=None,
           **keyword_overrides):
    """record(scenario, record_dir, out_dir=None, *, backend="auto", threads=0, video=False, overrides=None, **overrides) -> dict

    Flies the scenario like simulate() and writes it into record_dir as a recorded flight that
    replay() reads: video.mkv (lossless FFV1), telemetry.csv (the noisy telemetry the pipeline saw),
    calibration.yaml, mount.yaml, waypoints.csv and settings.json. Returns the summary as a dict.
    """
    text, source, base_dir = _source(scenario)
    summary = _sightline._record(
        text, source, _override_strings(overrides, keyword_overrides), base_dir, os.fspath(record_dir),
        None if out_dir is None else os.fspath(out_dir), backend, int(threads), bool(video),
    )
    return json.loads(summary)
