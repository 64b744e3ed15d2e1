"""``sightline.Pipeline``: the per-frame pipeline of ``sightline fly`` and ``sightline replay``, on
frames and poses a Python program holds.

Each ``process(frame, time, pose)`` runs the Tracker (Harris, selection, correlation tracking with
the rotation homography from the attitude change), the FeatureLocalizer (epipolar and ray checks,
triangulation), the map clustered into bounding cylinders over the known terrain, and, with
waypoints, the avoidance manager's command: the same C++ class the CLI runs, so the same frames and
poses give the same map bit for bit.

Every parameter comes from a scenario, in any form ``sightline.simulate`` takes (None: the built-in
defaults; a path; YAML text; a dict), with the same overrides (``mapping__cluster_threshold=15``
or ``overrides={"tracking.search_radius": 12}``): the scenario's tracking, harris, features,
localization, mapping and avoidance sections, its vehicle (for the avoidance decisions), its
camera, gimbal, waypoints and terrain, each of the last four replaceable by an argument. The
defaults are the scenario reader's (scenarios/README.md), written nowhere in Python.
"""

from . import _sightline
from .simulate import _override_strings, _source

__all__ = ["Pipeline"]


class Pipeline:
    """Pipeline(scenario=None, *, camera=None, gimbal=None, waypoints=None, terrain=None, backend="auto", overrides=None, **overrides)

    camera     sightline.Camera of the frames (default: the scenario's)
    gimbal     sightline.Gimbal, the camera's mount (default: the scenario's)
    waypoints  a list of sightline.Waypoint for avoidance decisions; [] for mapping only
               (default: the scenario's waypoints)
    terrain    sightline.Terrain the cylinders stand on (default: the scenario's terrain; open
               cylinders with ``mapping__terrain_floors=False``)
    backend    "auto", "scalar", "simd" or "opencl"

    Raises ValueError (sightline.Error) naming the key for a bad scenario or override, TypeError for
    arguments of the wrong kind. One Pipeline may be shared by threads (calls are serialised; the
    GIL is released while a frame is processed).
    """

    def __init__(self, scenario=None, *, camera=None, gimbal=None, waypoints=None, terrain=None,
                 backend="auto", overrides=None, **keyword_overrides):
        text, source, base_dir = _source(scenario)
        if waypoints is not None:
            waypoints = [w if isinstance(w, _sightline.Waypoint) else _sightline.Waypoint(*w) for w in waypoints]
        self._pipeline = _sightline._Pipeline(
            text, source, _override_strings(overrides, keyword_overrides), base_dir,
            camera, gimbal, waypoints, terrain, backend)

    def process(self, frame, time, pose, state=None):
        """process(frame, time, pose, state=None) -> sightline.PipelineFrame

        One frame: ``frame`` a 2-D uint8 array (the size of the first), taken at ``time`` seconds
        (never decreasing) from the telemetry pose ``pose`` (sightline.Pose); ``state`` the
        navigation filter's sightline.VehicleState (position, course, speeds), needed with
        waypoints. Frames are consecutive: give every one. A refused frame (ValueError naming the
        argument) leaves the pipeline as it was.
        """
        if not isinstance(pose, _sightline.Pose):
            raise TypeError(f"Pipeline.process: pose must be a sightline.Pose, got {type(pose).__name__}")
        if state is not None and not isinstance(state, _sightline.VehicleState):
            raise TypeError(f"Pipeline.process: state must be a sightline.VehicleState or None, got {type(state).__name__}")
        return self._pipeline.process(frame, float(time), pose, state)

    @property
    def backend(self):
        """str: the backend the pipeline runs on ("auto" resolved)."""
        return self._pipeline.backend

    @property
    def guided(self):
        """bool: whether it has waypoints, and so makes avoidance decisions."""
        return self._pipeline.guided

    @property
    def camera(self):
        """sightline.Camera: the camera it was made with."""
        return self._pipeline.camera

    @property
    def gimbal(self):
        """sightline.Gimbal: the camera's mount."""
        return self._pipeline.gimbal

    @property
    def waypoints(self):
        """list[sightline.Waypoint]: the path it avoids along (empty: mapping only)."""
        return self._pipeline.waypoints

    def __repr__(self):
        return f"Pipeline(backend={self.backend!r}, guided={self.guided})"
