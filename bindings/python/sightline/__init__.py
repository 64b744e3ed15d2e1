"""Sightline: vision-based obstacle avoidance, with bit-exact kernels on every backend.

The compiled core lives in ``sightline._sightline``; this package re-exports it. Backends are named
"scalar" (the reference), "simd" (the best SIMD target of this CPU, or a forced one) and "opencl"
(OpenCV's OpenCL device); "auto" picks OpenCL on a GPU, else SIMD. Every backend returns the same
bits.

Tracking (reference paper, II.C-D): ``select_features`` picks spread-out corners of a ``harris``
response, ``correlation_surface(s)`` scores templates against a search area (eq. 3), ``track``
follows points into the next frame with sub-pixel peaks and the paper's checks (``TrackResults``,
``TrackStatus``), and ``Tracker`` keeps tracks (``Track``, ``LostTrack``) across frames.

Simulation (sightline/sim): ``simulate`` flies a scenario in closed loop and returns its summary,
``scenario`` shows a scenario as it would run, ``figures`` draws a run folder's figures (matplotlib).
``python3 -m sightline fly`` is the ``sightline fly`` command. ``campaign`` flies a Monte-Carlo
campaign of sampled scenarios on Dask (``load_campaign`` reads and checks its file,
``campaign_figures`` draws its figures); ``python3 -m sightline campaign`` is ``sightline campaign``.

The pipeline itself: ``Pipeline`` runs fly's and replay's per-frame pipeline (tracking, localisation,
the map's cylinders, the avoidance decision) on frames and poses a program holds, returning a
``PipelineFrame`` per frame; ``FeatureLocalizer`` is its localisation stage alone (``LocatedFeature``).

``sightline.cv2compat`` holds drop-in replacements for OpenCV functions; it imports ``cv2`` and is
loaded on first use (``import sightline.cv2compat`` or ``sightline.cv2compat``).

Errors: ``sightline.Error`` (a ValueError) for bad arguments, with a message that names the argument;
``sightline.BackendUnavailableError`` (a sightline.Error and a RuntimeError) when a requested backend
does not work on this machine; TypeError for arrays of the wrong dtype or dimension.
"""

from ._sightline import (
    BackendUnavailableError,
    Error,
    LostTrack,
    Track,
    Tracker,
    TrackResults,
    TrackStatus,
    __version__,
    backends,
    correlation_surface,
    correlation_surfaces,
    harris,
    num_threads,
    opencl_device,
    opencl_unavailable_reason,
    select_features,
    set_num_threads,
    set_simd_target,
    simd_target,
    simd_targets,
    track,
)

# Geometry (geometry.hpp), mapping and terrain (mapping.hpp, terrain.hpp), guidance (guidance.hpp).
from ._sightline import (
    Camera,
    Gimbal,
    Pose,
    RayIntersection,
    RayStatus,
    body_to_ned,
    camera_centre,
    camera_to_ned,
    closest_points,
    intersect_rays,
    pixel_to_ray,
    project,
    rotation_homography,
    triangulate,
    Cylinder,
    FeatureMap,
    MapPoint,
    PathCrossing,
    Terrain,
    bounding_cylinders,
    cluster,
    minimum_enclosing_circle,
    nearest_crossing,
    path_crossing,
    GRAVITY,
    AvoidanceManager,
    AvoidanceStatus,
    OrbitController,
    VehicleCommand,
    VehicleModel,
    VehicleState,
    Waypoint,
    WaypointFollower,
    min_turn_radius,
    wrap_angle,
    FeatureLocalizer,
    LocatedFeature,
    PipelineFrame,
)

# The per-frame pipeline (sightline/pipeline.hpp) on frames and poses held in memory.
from .pipeline import Pipeline

# The closed-loop simulator (sightline/sim); figures are loaded on first use (they need matplotlib).
from .simulate import scenario, simulate

# Recorded flights: replay one through the pipeline, or record a simulated one (docs/telemetry.md).
from .replay import record, replay

# Monte-Carlo campaigns on Dask (Dask itself is imported only when a campaign runs).
from .campaign import campaign, campaign_figures, load_campaign

__all__ = [
    "BackendUnavailableError",
    "Error",
    "LostTrack",
    "Track",
    "TrackResults",
    "TrackStatus",
    "Tracker",
    "__version__",
    "backends",
    "correlation_surface",
    "correlation_surfaces",
    "cv2compat",
    "harris",
    "num_threads",
    "opencl_device",
    "opencl_unavailable_reason",
    "select_features",
    "set_num_threads",
    "set_simd_target",
    "simd_target",
    "simd_targets",
    "track",
    # Geometry, mapping and terrain, guidance.
    "Camera",
    "Gimbal",
    "Pose",
    "RayIntersection",
    "RayStatus",
    "body_to_ned",
    "camera_centre",
    "camera_to_ned",
    "closest_points",
    "intersect_rays",
    "pixel_to_ray",
    "project",
    "rotation_homography",
    "triangulate",
    "Cylinder",
    "FeatureMap",
    "MapPoint",
    "PathCrossing",
    "Terrain",
    "bounding_cylinders",
    "cluster",
    "minimum_enclosing_circle",
    "nearest_crossing",
    "path_crossing",
    "GRAVITY",
    "AvoidanceManager",
    "AvoidanceStatus",
    "OrbitController",
    "VehicleCommand",
    "VehicleModel",
    "VehicleState",
    "Waypoint",
    "WaypointFollower",
    "min_turn_radius",
    "wrap_angle",
    # The per-frame pipeline.
    "FeatureLocalizer",
    "LocatedFeature",
    "Pipeline",
    "PipelineFrame",
    # Simulation.
    "campaign",
    "campaign_figures",
    "figures",
    "load_campaign",
    "record",
    "replay",
    "scenario",
    "simulate",
]


def __getattr__(name):
    """Loads ``sightline.cv2compat`` and ``figures`` on first access, so that ``import sightline``
    needs neither cv2 nor matplotlib (and ``python3 -m sightline.figures`` finds it not yet loaded)."""
    if name == "cv2compat":
        import importlib

        return importlib.import_module(".cv2compat", __name__)
    if name == "figures":
        from .figures import figures

        globals()["figures"] = figures  # the submodule's import bound the name to the module
        return figures
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    """The public names, ``cv2compat`` and ``figures`` included."""
    return sorted(set(globals()) | {"cv2compat", "figures"})
