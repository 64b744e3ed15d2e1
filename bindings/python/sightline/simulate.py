"""``sightline.simulate`` and ``sightline.scenario``: the closed-loop simulator from Python.

A scenario is given as None (the built-in reproduction of the reference paper's experiment), a path
to a YAML file (str or pathlib.Path), YAML text, or a dict (written as JSON, which is YAML).
Overrides are the CLI's ``--set key.path=value``: keyword arguments with ``__`` for the dot
(``camera__width=320``; ``obstacles__0__height=55`` for ``obstacles[0].height``) or an
``overrides={"camera.width": 320}`` dict; values are written as JSON (so as YAML).
"""

import json
import os
import pathlib

from . import _sightline

__all__ = ["scenario", "simulate"]


def _source(scenario):
    """(yaml_text, source, base_dir) for any accepted form of scenario."""
    if scenario is None:
        return "{}", "<built-in>", ""
    if isinstance(scenario, dict):
        return json.dumps(scenario, default=_plain), "<dict>", ""
    if isinstance(scenario, os.PathLike) or (
        isinstance(scenario, str)
        and "\n" not in scenario
        and (scenario.strip().endswith((".yaml", ".yml")) or os.path.isfile(scenario))
    ):
        path = pathlib.Path(scenario)
        if not path.is_file():
            raise _sightline.Error(f"scenario: file {str(path)!r} does not exist")
        return path.read_text(encoding="utf-8"), str(path), str(path.parent)
    if isinstance(scenario, str):
        return scenario, "<string>", ""
    raise TypeError(
        f"scenario must be None, a path, YAML text or a dict, got {type(scenario).__name__}"
    )


def _plain(value):
    """numpy scalars and arrays as plain JSON values."""
    if hasattr(value, "tolist"):
        return value.tolist()
    raise TypeError(f"override values must be JSON-serialisable, got {type(value).__name__}")


def _key_path(keyword):
    """``camera__width`` -> ``camera.width``; ``obstacles__0__height`` -> ``obstacles[0].height``."""
    path = ""
    for part in keyword.split("__"):
        path += f"[{part}]" if part.isdigit() and path else (f".{part}" if path else part)
    return path


def _override_strings(overrides, keywords):
    """The ``key.path=value`` strings of an overrides dict (or list of strings) and keyword overrides."""
    strings = []
    if overrides is not None:
        if isinstance(overrides, dict):
            strings += [f"{key}={json.dumps(value, default=_plain)}" for key, value in overrides.items()]
        elif isinstance(overrides, (list, tuple)) and all(isinstance(s, str) for s in overrides):
            strings += list(overrides)
        else:
            raise TypeError(
                f"overrides must be a dict or a list of 'key=value' strings, got {type(overrides).__name__}"
            )
    strings += [f"{_key_path(key)}={json.dumps(value, default=_plain)}" for key, value in keywords.items()]
    return strings


def simulate(scenario=None, out_dir=None, *, backend="auto", threads=0, video=False, progress=None,
             overrides=None, **keyword_overrides):
    """simulate(scenario=None, out_dir=None, *, backend="auto", threads=0, video=False, progress=None, overrides=None, **overrides) -> dict

    Flies the scenario in closed loop and returns summary.json as a dict (collided,
    reached_final_waypoint, min_clearance_m, frames, fps, stages_ms, features, cylinder, avoidance,
    scenario, seed, version, ...). With out_dir the run's files are written there (summary.json,
    trajectory.csv, features.csv, cylinders.csv, obstacles.csv, overlay.mp4 when video is True);
    without it nothing is written. Draw the figures afterwards with ``sightline.figures(out_dir)``.

    backend: "auto", "scalar", "simd" or "opencl"; threads: for the CPU backends and the renderer
    (0: all cores). The results do not depend on either. progress: called with a dict (frame, time,
    fps, avoiding, message, event) about every half second and whenever the mode changes; an
    exception it raises stops the flight (as does Ctrl-C), leaving no files.

    A bad scenario or override raises ValueError (sightline.Error) naming the file, line and key.
    """
    text, source, base_dir = _source(scenario)
    if progress is not None and not callable(progress):
        raise TypeError(f"progress must be callable or None, got {type(progress).__name__}")
    summary = _sightline._simulate(
        text, source, _override_strings(overrides, keyword_overrides), base_dir,
        None if out_dir is None else os.fspath(out_dir), backend, int(threads), bool(video), progress,
    )
    return json.loads(summary)


def scenario(scenario=None, *, overrides=None, **keyword_overrides):
    """scenario(scenario=None, *, overrides=None, **overrides) -> dict

    The scenario as simulate() would run it (every key, in the file's units: metres, seconds,
    degrees), after the overrides. Takes the same scenario and override forms as simulate(); a bad
    one raises ValueError (sightline.Error) naming the file, line and key.
    """
    text, source, base_dir = _source(scenario)
    return json.loads(_sightline._scenario_json(text, source, _override_strings(overrides, keyword_overrides), base_dir))
