# Type stubs of the package sightline (the compiled core sightline._sightline, re-exported).
import enum
from typing import Literal, Optional, Sequence

import numpy as np
import numpy.typing as npt

from . import cv2compat as cv2compat

__version__: str

BackendName = Literal["auto", "scalar", "simd", "opencl"]
BorderName = Literal["reflect101", "replicate", "reflect"]
SubpixelName = Literal["refined", "biquadratic"]
# Conventions (README "Conventions"): pixel points are (N, 2) x, y, OpenCV's (N, 1, 2) or
# select_features' (N, 3) (the third column ignored); integer pixels take integral floats; frames of
# any layout (copied once when no row view describes them); coordinates NED, names with altitude or
# height up; arrays read from an object are read-only.
Points = npt.ArrayLike  # (N, 2), (N, 1, 2) or (N, 3): x, y[, ignored]

class Error(ValueError):
    """A bad argument to Sightline; the message names the argument and the value."""

class BackendUnavailableError(Error, RuntimeError):
    """A requested backend (or the OpenCL device) is not available on this machine."""

def backends() -> list[str]:
    """The concrete backends that work here, in the order "scalar", "simd", "opencl"."""

def simd_targets() -> list[str]:
    """SIMD targets compiled in and supported by this CPU, best first."""

def simd_target() -> str:
    """The SIMD target the "simd" backend runs now."""

def set_simd_target(name: str) -> None:
    """Forces a SIMD target for the whole process; "auto" or "" restores the best one."""

def opencl_device() -> str:
    """The OpenCL device of the "opencl" backend; raises BackendUnavailableError without one."""

def opencl_unavailable_reason() -> str:
    """Why the "opencl" backend is unavailable ("" when it is available)."""

def set_num_threads(n: int) -> None:
    """Threads of the CPU backends; 0 or negative restores the default."""

def num_threads() -> int:
    """Threads the CPU backends use now."""

def harris(
    img: npt.NDArray[np.uint8],
    block_size: int = 3,
    k: float = 0.04,
    border: BorderName | str = "reflect101",
    roi: Optional[Sequence[int]] = None,
    backend: BackendName | str = "auto",
    *,
    out: Optional[npt.NDArray[np.float32]] = None,
) -> npt.NDArray[np.float32]:
    """The Harris response of a 2-D uint8 image (or of its ROI (x, y, width, height))."""

def select_features(
    response: npt.NDArray[np.float32],
    max_features: int = 200,
    min_distance: int = 8,
    min_strength: float = 0.0,
    min_relative_strength: float = 0.01,
    roi: Optional[Sequence[int]] = None,
    epipole: Optional[Sequence[float]] = None,
    epipole_weight: float = 0.0,
    margin: Optional[int] = None,
    backend: BackendName | str = "auto",
) -> npt.NDArray[np.float64]:
    """The strongest spread-out corners of a response: (N, 3) float64 x, y, strength, strongest first."""

def correlation_surface(
    prev: npt.NDArray[np.uint8],
    curr: npt.NDArray[np.uint8],
    x: int | float,
    y: int | float,
    template_size: int = 11,
    search_radius: int = 8,
    backend: BackendName | str = "auto",
    predicted: Optional[Sequence[int | float]] = None,
) -> npt.NDArray[np.float32]:
    """The (2s+1, 2s+1) correlation scores of the template at (x, y); [dy + s, dx + s] is offset (dx, dy)."""

def correlation_surfaces(
    prev: npt.NDArray[np.uint8],
    curr: npt.NDArray[np.uint8],
    templates: Points,
    searches: Points,
    template_size: int = 11,
    search_radius: int = 8,
    backend: BackendName | str = "auto",
) -> npt.NDArray[np.float32]:
    """The (N, 2s+1, 2s+1) correlation surfaces of (N, 2) integer (or integral float) templates and search centres."""

class TrackStatus(enum.IntEnum):
    """What became of a tracked point: the codes of TrackResults.status."""

    tracked = 0
    out_of_image = 1
    peak_on_border = 2
    low_score = 3
    not_a_maximum = 4
    subpixel_jump = 5
    bad_fit = 6
    invalid_input = 7
    ambiguous = 8
    inconsistent = 9

class TrackResults:
    """The results of track(), one entry per point."""

    @property
    def points(self) -> npt.NDArray[np.float64]:
        """(N, 2): the new positions (the old ones where not tracked)."""
    @property
    def ok(self) -> npt.NDArray[np.bool_]:
        """(N,): whether each point was tracked."""
    @property
    def status(self) -> npt.NDArray[np.uint8]:
        """(N,): TrackStatus codes."""
    @property
    def score(self) -> npt.NDArray[np.float32]:
        """(N,): the best correlation score."""
    @property
    def residual(self) -> npt.NDArray[np.float64]:
        """(N,): residual variance of the quadric fit."""
    @property
    def status_names(self) -> list[str]:
        """The status of each point by name."""
    def __len__(self) -> int: ...

def track(
    prev: npt.NDArray[np.uint8],
    curr: npt.NDArray[np.uint8],
    points: Points,
    template_size: int = 11,
    search_radius: int = 8,
    predicted: Optional[Points] = None,
    min_score: float = 0.8,
    max_residual: float = 1e-3,
    subpixel: SubpixelName | str = "refined",
    backend: BackendName | str = "auto",
    max_ambiguity: float = 0.4,
    max_forward_backward: float = 1.0,
) -> TrackResults:
    """Tracks (N, 2) points of prev into curr by correlation, with sub-pixel peaks, the paper's checks
    and the rejection of wrong correlations (ambiguous second peaks, forward-backward mismatch; 0 turns each off)."""

class Track:
    """One feature followed across frames by a Tracker (a snapshot)."""

    @property
    def id(self) -> int:
        """Unique within its Tracker, increasing."""
    @property
    def history(self) -> npt.NDArray[np.float64]:
        """(K, 2): positions, oldest first (read-only)."""
    @property
    def window(self) -> Optional[npt.NDArray[np.uint8]]:
        """(w, w): the template searched for in the next frame; None when it does not fit."""
    @property
    def age(self) -> int:
        """Frames tracked through (0 when just found)."""
    @property
    def score(self) -> float:
        """Correlation score of the last match (0 when just found)."""
    @property
    def position(self) -> npt.NDArray[np.float64]:
        """(2,) read-only: the newest position (x, y), history[-1]."""

class LostTrack:
    """A track that ended in the last Tracker.update(), and why."""

    @property
    def track(self) -> Track:
        """The track as it was before it was lost."""
    @property
    def status(self) -> TrackStatus:
        """Why it was lost."""
    @property
    def status_name(self) -> str:
        """The status's name."""

class Tracker:
    """Follows features frame to frame, topping them up with new Harris features."""

    def __init__(
        self,
        *,
        template_size: int = 11,
        search_radius: int = 8,
        target_count: int = 150,
        max_history: int = 64,
        min_score: float = 0.8,
        max_residual: float = 1e-3,
        max_ambiguity: float = 0.4,
        max_forward_backward: float = 1.0,
        subpixel: SubpixelName | str = "refined",
        backend: BackendName | str = "auto",
        min_distance: int = 8,
        min_strength: float = 0.0,
        min_relative_strength: float = 0.01,
        margin: Optional[int] = None,
        roi: Optional[Sequence[int]] = None,
        epipole: Optional[Sequence[float]] = None,
        epipole_weight: float = 0.0,
        block_size: int = 3,
        k: float = 0.04,
        border: BorderName | str = "reflect101",
    ) -> None: ...
    def update(
        self,
        frame: npt.NDArray[np.uint8],
        homography: Optional[npt.ArrayLike] = None,
        predicted: Optional[Points] = None,
    ) -> list[Track]:
        """Tracks the live tracks into the next frame, then tops them up; returns the live tracks."""
    @property
    def tracks(self) -> list[Track]:
        """The live tracks."""
    @property
    def lost(self) -> list[LostTrack]:
        """The tracks lost in the last update."""
    def reset(self) -> None:
        """Forgets every track and the previous frame."""
    def __len__(self) -> int: ...

# ---------------------------------------------------------------------------------------------
# Geometry (geometry.hpp), mapping and terrain (mapping.hpp, terrain.hpp), guidance (guidance.hpp).
# Metres, radians, seconds; NED (north, east, down); course from north, clockwise positive.
import os
from typing import overload

Vector2 = npt.ArrayLike  # (2,) numbers
Vector3 = npt.ArrayLike  # (3,) numbers
Rows2 = npt.ArrayLike  # (N, 2) numbers
Rows3 = npt.ArrayLike  # (N, 3) numbers
PathLike = str | os.PathLike[str]

class Camera:
    """Pinhole intrinsics with OpenCV's distortion model (k1 k2 p1 p2 [k3 [k4 k5 k6]])."""

    def __init__(
        self,
        fx: float,
        fy: float,
        cx: float,
        cy: float,
        width: int,
        height: int,
        distortion: Sequence[float] | npt.ArrayLike = (),
    ) -> None: ...
    @staticmethod
    def from_fov(width: int, height: int, fov: float) -> Camera:
        """A distortion-free camera with horizontal field of view fov (radians), centred."""
    def matrix(self) -> npt.NDArray[np.float64]:
        """The 3x3 intrinsic matrix K."""
    fx: float
    fy: float
    cx: float
    cy: float
    width: int
    height: int
    @property
    def distortion(self) -> npt.NDArray[np.float64]:
        """The distortion coefficients (read-only; assign the whole sequence); empty for none."""
    @distortion.setter
    def distortion(self, value: Sequence[float] | npt.ArrayLike) -> None: ...

class Pose:
    """Position (north, east, down) and Z-Y-X attitude (yaw, pitch, roll)."""

    def __init__(self, position: Vector3 = (0, 0, 0), yaw: float = 0.0, pitch: float = 0.0, roll: float = 0.0) -> None: ...
    @property
    def position(self) -> npt.NDArray[np.float64]:
        """(north, east, down), read-only (assign the whole vector)."""
    @position.setter
    def position(self, value: Vector3) -> None: ...
    altitude: float  # -position[2], up positive
    yaw: float
    pitch: float
    roll: float

class Gimbal:
    """Camera azimuth (right positive) and elevation (up positive), and its body-frame offset."""

    def __init__(self, azimuth: float = 0.0, elevation: float = 0.0, offset: Vector3 = (0, 0, 0)) -> None: ...
    azimuth: float
    elevation: float
    @property
    def offset(self) -> npt.NDArray[np.float64]:
        """(forward, right, down) metres, read-only (assign the whole vector)."""
    @offset.setter
    def offset(self, value: Vector3) -> None: ...

def body_to_ned(pose: Pose) -> npt.NDArray[np.float64]:
    """The 3x3 body-to-NED rotation Rz(yaw) Ry(pitch) Rx(roll)."""

def camera_to_ned(pose: Pose, gimbal: Optional[Gimbal] = None) -> npt.NDArray[np.float64]:
    """The 3x3 camera-to-NED rotation (camera x right, y down, z optical axis)."""

def camera_centre(pose: Pose, gimbal: Optional[Gimbal] = None) -> npt.NDArray[np.float64]:
    """The camera centre in NED, (3,)."""

def pixel_to_ray(
    camera: Camera, pose: Pose, pixels: npt.ArrayLike, gimbal: Optional[Gimbal] = None
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """(origin, unit direction): (3,) and (3,) for one pixel (x, y), (N, 3) and (N, 3) for (N, 2) pixels."""

def project(
    camera: Camera, pose: Pose, points: npt.ArrayLike, gimbal: Optional[Gimbal] = None
) -> npt.NDArray[np.float64]:
    """Pixels (2,) of one NED point or (N, 2) of (N, 3) points; NaN for points behind the camera."""

def rotation_homography(
    camera: Camera, pose_from: Pose, pose_to: Pose, gimbal: Optional[Gimbal] = None
) -> npt.NDArray[np.float64]:
    """The 3x3 homography K R K^-1 between the two poses' images for points at infinity."""

class RayStatus(enum.IntEnum):
    """Why a feature could not be localised from its rays."""

    ok = 0
    parallel = 1
    behind_camera = 2
    non_finite = 3
    no_baseline = 4

class RayIntersection:
    """The closest points of two rays (closest_points())."""

    @property
    def status(self) -> RayStatus: ...
    @property
    def point(self) -> npt.NDArray[np.float64]:
        """The midpoint of the closest points, (3,)."""
    @property
    def gap(self) -> float: ...
    @property
    def k1(self) -> float: ...
    @property
    def k2(self) -> float: ...
    @property
    def ok(self) -> bool: ...

def closest_points(p1: Vector3, v1: Vector3, p2: Vector3, v2: Vector3, min_angle: float = 1e-4) -> RayIntersection:
    """The closest points of two rays; failures in .status, not raised."""

def intersect_rays(
    p1: Vector3, v1: Vector3, p2: Vector3, v2: Vector3, min_angle: float = 1e-4
) -> tuple[npt.NDArray[np.float64], float]:
    """(midpoint of the closest points, gap); ValueError on parallel or behind-camera rays."""

def triangulate(
    origins: Rows3, directions: Rows3, sigma_angle: float = 1e-3, min_angle: float = 1e-4
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """(point (3,), covariance (3, 3)) of N >= 2 rays; ValueError naming the RayStatus on failure."""

LinkageName = Literal["single", "complete", "average"]

def cluster(
    points: Rows3, threshold: float, linkage: LinkageName | str = "single", min_size: int = 1
) -> npt.NDArray[np.int64]:
    """Flat agglomerative clusters cut at threshold (as scipy's fcluster); -1 for dropped points."""

def minimum_enclosing_circle(points: Rows2) -> tuple[npt.NDArray[np.float64], float]:
    """(centre (2,), radius) of the smallest circle enclosing (N, 2) points."""

class Terrain:
    """The known ground: an Embree scene of triangles (altitude up positive)."""

    @staticmethod
    def flat(altitude: float, half_extent: float = 1e5) -> Terrain:
        """A horizontal plane at altitude."""
    @staticmethod
    def from_heightmap(
        heightmap: npt.ArrayLike | PathLike,
        origin: Vector2 = (0, 0),
        cell_size: float = 1.0,
        height_scale: float = 1.0,
        height_offset: float = 0.0,
    ) -> Terrain:
        """A grid of triangles from a 2-D array or a 8/16-bit PNG or TIFF path; row 0 is the northern edge."""
    @staticmethod
    def from_mesh(path: PathLike) -> Terrain:
        """A mesh from an OBJ or PLY file of (north, east, altitude) vertices."""
    @staticmethod
    def from_triangles(vertices: Rows3, triangles: npt.ArrayLike) -> Terrain:
        """A mesh from (N, 3) vertices (north, east, altitude) and (M, 3) vertex indices."""
    def height_at(self, north: float, east: float) -> Optional[float]:
        """The altitude of the highest ground there, or None."""
    def heights_at(self, north_east: Rows2) -> npt.NDArray[np.float64]:
        """(N,) altitudes of (N, 2) positions; NaN where there is no ground."""
    @overload
    def raycast(self, origins: Vector3, directions: Vector3) -> float: ...
    @overload
    def raycast(self, origins: npt.ArrayLike, directions: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """(N,) distances along each ray (in direction lengths) to its first hit; inf for none."""
    def lowest_ground(self, centre: Vector2, radius: float) -> Optional[float]:
        """NED down (not altitude; the name predates the conventions) of the lowest ground under the disc, or None."""
    def lowest_ground_altitude(self, centre: Vector2, radius: float) -> Optional[float]:
        """The altitude (up) of the lowest ground under the disc: -lowest_ground(), or None."""
    @property
    def triangle_count(self) -> int: ...

class Cylinder:
    """A vertical cylinder around an obstacle cluster; floor None when open below."""

    def __init__(
        self, centre: Vector2, radius: float, top: float, floor: Optional[float] = None, label: int = 0, count: int = 0
    ) -> None: ...
    label: int
    count: int
    @property
    def centre(self) -> npt.NDArray[np.float64]:
        """(north, east), read-only (assign the whole vector)."""
    @centre.setter
    def centre(self, value: Vector2) -> None: ...
    radius: float
    top: float  # NED down of the top: -40 for a 40 m wall on ground at 0
    floor: Optional[float]  # NED down of the ground under the disc, None when open
    top_altitude: float  # -top, up positive
    floor_altitude: Optional[float]  # -floor, up positive
    def spans(self, down: float) -> bool:
        """Whether NED down lies within the cylinder's height range."""

def bounding_cylinders(points: Rows3, labels: npt.ArrayLike, terrain: Optional[Terrain] = None) -> list[Cylinder]:
    """One cylinder per label >= 0, in label order; floors from the terrain (None: open)."""

class PathCrossing:
    """Where a segment crosses a cylinder."""

    @property
    def entry(self) -> float: ...
    @property
    def exit(self) -> float: ...
    @property
    def distance(self) -> float: ...

def path_crossing(cylinder: Cylinder, start: Vector3, end: Vector3, margin: float = 0.0) -> Optional[PathCrossing]:
    """Where the segment start -> end enters the cylinder inflated by margin, or None."""

def nearest_crossing(cylinders: Sequence[Cylinder], start: Vector3, end: Vector3, margin: float = 0.0) -> Optional[int]:
    """The index of the cylinder crossed nearest start, or None."""

class MapPoint:
    """A located feature: track id, NED position, covariance, time last seen."""

    def __init__(
        self, id: int, position: Vector3, covariance: Optional[npt.ArrayLike] = None, last_seen: float = 0.0
    ) -> None: ...
    id: int
    @property
    def position(self) -> npt.NDArray[np.float64]: ...
    @position.setter
    def position(self, value: Vector3) -> None: ...
    @property
    def covariance(self) -> npt.NDArray[np.float64]: ...
    @covariance.setter
    def covariance(self, value: npt.ArrayLike) -> None: ...
    last_seen: float

class FeatureMap:
    """A sparse map of located features keyed by track id."""

    def __init__(self, max_age: float = 10.0) -> None: ...
    def update(self, point: MapPoint) -> None: ...
    def erase(self, id: int) -> bool: ...
    def age_out(self, now: float) -> int: ...
    def points(self) -> list[MapPoint]: ...
    def positions(self) -> npt.NDArray[np.float64]: ...
    @property
    def max_age(self) -> float: ...
    def __len__(self) -> int: ...

GRAVITY: float

@overload
def wrap_angle(angle: float) -> float: ...
@overload
def wrap_angle(angle: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """The angle wrapped into (-pi, pi], element-wise."""

def min_turn_radius(airspeed: float, max_bank: float = 0.5235987755982988) -> float:  # radians(30)
    """V^2 / (g tan max_bank); max_bank defaults to 30 degrees."""

class VehicleState:
    """The kinematic model's state; heading onward are derived by VehicleModel."""

    def __init__(
        self,
        north: float = 0.0,
        east: float = 0.0,
        altitude: float = 0.0,
        course: float = 0.0,
        airspeed: float = 13.0,
        *,
        heading: Optional[float] = None,
        ground_speed: Optional[float] = None,
        roll: float = 0.0,
        pitch: float = 0.0,
        course_rate: float = 0.0,
        climb_rate: float = 0.0,
    ) -> None: ...
    north: float
    east: float
    altitude: float
    course: float
    airspeed: float
    heading: float
    ground_speed: float
    roll: float
    pitch: float
    course_rate: float
    climb_rate: float
    @property
    def position(self) -> npt.NDArray[np.float64]:
        """(north, east, -altitude)."""
    def pose(self) -> Pose:
        """The body pose for the camera."""

class VehicleCommand:
    """Commanded course, altitude and airspeed."""

    def __init__(self, course: float = 0.0, altitude: float = 0.0, airspeed: float = 13.0) -> None: ...
    course: float
    altitude: float
    airspeed: float

class VehicleModel:
    """Beard & McLain's kinematic guidance model with first-order responses, limits and wind."""

    def __init__(
        self,
        *,
        alpha_course: float = 1.5,
        alpha_altitude: float = 0.8,
        alpha_airspeed: float = 1.0,
        max_bank: float = 0.5235987755982988,  # radians(30)
        max_climb_rate: float = 3.0,
        min_airspeed: float = 8.0,
        max_airspeed: float = 25.0,
        wind: Vector2 = (0, 0),
    ) -> None: ...
    def step(self, state: VehicleState, command: VehicleCommand, dt: float) -> VehicleState:
        """The state dt seconds later (RK4)."""
    def derive(self, state: VehicleState, command: VehicleCommand) -> VehicleState:
        """The state with its derived quantities."""
    def min_turn_radius(self, airspeed: float) -> float:
        """V^2 / (g tan max_bank)."""
    @property
    def alpha_course(self) -> float: ...
    @property
    def alpha_altitude(self) -> float: ...
    @property
    def alpha_airspeed(self) -> float: ...
    @property
    def max_bank(self) -> float: ...
    @property
    def max_climb_rate(self) -> float: ...
    @property
    def min_airspeed(self) -> float: ...
    @property
    def max_airspeed(self) -> float: ...
    @property
    def wind(self) -> npt.NDArray[np.float64]: ...

class Waypoint:
    """A point of the path (altitude up positive)."""

    def __init__(self, north: float, east: float, altitude: float) -> None: ...
    north: float
    east: float
    altitude: float
    @property
    def position(self) -> npt.NDArray[np.float64]: ...

Waypoints = Sequence[Waypoint | Sequence[float]] | npt.NDArray[np.float64]

class WaypointFollower:
    """Straight-line path following with half-plane switching."""

    def __init__(self, waypoints: Waypoints, *, chi_inf: float = 1.0472, k_path: float = 0.02) -> None: ...
    def command(self, state: VehicleState, airspeed: float) -> VehicleCommand: ...
    def restart_from(self, north_east: Vector2) -> None: ...
    @property
    def finished(self) -> bool: ...
    @property
    def target_index(self) -> int: ...
    @property
    def target(self) -> Waypoint: ...
    @property
    def leg_start(self) -> npt.NDArray[np.float64]: ...
    @property
    def waypoints(self) -> list[Waypoint]: ...

class OrbitController:
    """The sliding-mode orbit law; direction +1 clockwise, -1 counter-clockwise."""

    def __init__(self, *, k: float = 0.05, kappa: float = 0.6, epsilon: float = 0.1, alpha: float = 1.5) -> None: ...
    def command(self, state: VehicleState, centre: Vector2, radius: float, direction: int) -> float: ...
    def desired_course(self, position: Vector2, centre: Vector2, radius: float, direction: int) -> float: ...
    @property
    def k(self) -> float: ...
    @property
    def kappa(self) -> float: ...
    @property
    def epsilon(self) -> float: ...
    @property
    def alpha(self) -> float: ...

class AvoidanceStatus:
    """What the AvoidanceManager is doing and why."""

    @property
    def avoiding(self) -> bool: ...
    @property
    def obstacle(self) -> Optional[Cylinder]: ...
    @property
    def direction(self) -> int: ...
    @property
    def orbit_radius(self) -> float: ...
    @property
    def radius_raised(self) -> bool: ...
    @property
    def cannot_avoid(self) -> bool: ...
    @property
    def direction_changes(self) -> int: ...
    @property
    def episode(self) -> int: ...
    @property
    def message(self) -> str: ...

class AvoidanceManager:
    """Waypoint following that flies around the cylinders crossing the path."""

    def __init__(
        self,
        waypoints: Waypoints,
        model: Optional[VehicleModel] = None,
        *,
        safety_margin: float = 15.0,
        association_distance: float = 30.0,
        k: float = 0.05,
        kappa: float = 0.6,
        epsilon: float = 0.1,
        chi_inf: float = 1.0472,
        k_path: float = 0.02,
    ) -> None: ...
    def update(self, state: VehicleState, cylinders: Sequence[Cylinder], airspeed: float) -> VehicleCommand: ...
    @property
    def status(self) -> AvoidanceStatus: ...
    @property
    def finished(self) -> bool: ...
    @property
    def target_index(self) -> int: ...
    @property
    def target(self) -> Waypoint: ...

# Simulation (sightline/sim; sightline/simulate.py, sightline/figures.py).
import os as _os
import pathlib as _pathlib
from typing import Any as _Any, Callable as _Callable, Mapping as _Mapping, Union as _Union

ScenarioSource = _Union[None, str, _os.PathLike[str], _Mapping[str, _Any]]  # None: built-in; path; YAML text; dict

def simulate(
    scenario: ScenarioSource = None,
    out_dir: Optional[_Union[str, _os.PathLike[str]]] = None,
    *,
    backend: BackendName = "auto",
    threads: int = 0,
    video: bool = False,
    progress: Optional[_Callable[[dict[str, _Any]], None]] = None,
    overrides: Optional[_Union[_Mapping[str, _Any], Sequence[str]]] = None,
    **keyword_overrides: _Any,
) -> dict[str, _Any]:
    """Flies the scenario in closed loop and returns summary.json as a dict; writes the run's files
    into out_dir when given. Overrides: ``camera__width=320`` or ``overrides={"camera.width": 320}``.
    progress gets a dict (frame, time, fps, avoiding, message, event) about every 0.5 s and at mode
    changes. A bad scenario or override raises ValueError naming the file, line and key."""

def scenario(
    scenario: ScenarioSource = None,
    *,
    overrides: Optional[_Union[_Mapping[str, _Any], Sequence[str]]] = None,
    **keyword_overrides: _Any,
) -> dict[str, _Any]:
    """The scenario as simulate() would run it (file units), after the overrides."""

def figures(run_dir: _Union[str, _os.PathLike[str]]) -> list[_pathlib.Path]:
    """Draws overhead.png, features_face.png and error_range.png into <run_dir>/figures/ (matplotlib)
    and returns their paths."""

# Recorded flights (sightline/replay.py; docs/telemetry.md).
PathLike = _Union[str, _os.PathLike[str]]

def replay(
    video: PathLike,
    telemetry: PathLike,
    calibration: PathLike,
    *,
    mount: Optional[PathLike] = None,
    terrain: Optional[_Union[float, PathLike]] = None,
    waypoints: Optional[PathLike] = None,
    settings: Optional[PathLike] = None,
    fps: Optional[float] = None,
    time_offset: float = 0.0,
    origin: Optional[tuple[float, float, float]] = None,
    out_dir: Optional[PathLike] = None,
    backend: BackendName = "auto",
    threads: int = 0,
    video_out: bool = False,
    overrides: Optional[_Union[_Mapping[str, _Any], Sequence[str]]] = None,
    **keyword_overrides: _Any,
) -> dict[str, _Any]:
    """Replays a recorded flight (video, telemetry CSV or PX4 ulog2csv folder, OpenCV calibration)
    and returns {"features", "cylinders", "decisions", "trajectory": dicts of 1-D arrays named and in
    the units of the CSV columns, "summary": dict}. Bad inputs raise ValueError before any frame."""

def record(
    scenario: ScenarioSource,
    record_dir: PathLike,
    out_dir: Optional[PathLike] = None,
    *,
    backend: BackendName = "auto",
    threads: int = 0,
    video: bool = False,
    overrides: Optional[_Union[_Mapping[str, _Any], Sequence[str]]] = None,
    **keyword_overrides: _Any,
) -> dict[str, _Any]:
    """Flies the scenario and writes it into record_dir as a recorded flight replay() reads; returns
    the summary as a dict."""

# Monte-Carlo campaigns (sightline/campaign.py; Dask).
def campaign(
    campaign_file: _Union[str, _os.PathLike[str]],
    out_dir: Optional[_Union[str, _os.PathLike[str]]] = None,
    *,
    runs: Optional[int] = None,
    scheduler: Optional[str] = None,
    workers: Optional[int] = None,
    keep_runs: bool = False,
    progress: _Union[None, bool, _Callable[[dict[str, _Any]], None]] = None,
    figures: bool = True,
    quiet: bool = True,
) -> dict[str, _Any]:
    """Flies the campaign's runs on Dask (a LocalCluster of `workers`, or the cluster at `scheduler`)
    and returns campaign.json as a dict; out_dir (default campaigns/<name>/) gets runs.jsonl, runs.csv,
    campaign.json and figures/. Runs already in its journal are skipped. A bad campaign file raises
    ValueError naming the file, line and key, before any run."""

def load_campaign(path_or_text: _Union[str, _os.PathLike[str]]) -> _Any:
    """Reads and checks a campaign file (or YAML text); .run(i) gives run i's seed, values and overrides."""

def campaign_figures(out_dir: _Union[str, _os.PathLike[str]], records: Optional[Sequence[dict[str, _Any]]] = None,
                     spec: _Any = None) -> list[_pathlib.Path]:
    """Draws success.png, clearance.png, cylinder_error.png and paths.png into <out_dir>/figures/."""

# The per-frame pipeline (sightline/pipeline.hpp; sightline/pipeline.py).
class LocatedFeature:
    """A track localised by a FeatureLocalizer in one frame."""

    id: int
    @property
    def point(self) -> npt.NDArray[np.float64]: ...
    @property
    def covariance(self) -> npt.NDArray[np.float64]: ...
    range: float
    observations: int
    track_length: int
    first_frame: int

class FeatureLocalizer:
    """From tracks to 3D points: epipolar and ray checks, triangulation, the FeatureMap. The keyword
    defaults are the library's (sightline/localization.hpp)."""

    def __init__(
        self,
        camera: Camera,
        gimbal: Gimbal = Gimbal(),
        *,
        min_parallax: float = 0.02,
        min_observations: int = 3,
        max_rays: int = 16,
        two_ray: bool = False,
        pixel_sigma: float = 0.5,
        max_epipolar_error: float = 0.004,
        min_baseline: float = 0.5,
        max_reprojection_error: float = 1.5,
        max_relative_sigma: float = 0.0,
        min_range: float = 1.0,
        max_range: float = 1000.0,
        map_max_age: float = 60.0,
    ) -> None: ...
    def update(self, frame: int, time: float, pose: Pose, tracks: Sequence[Track]) -> list[LocatedFeature]: ...
    @property
    def located(self) -> list[LocatedFeature]: ...
    @property
    def rejected(self) -> npt.NDArray[np.int32]: ...
    @property
    def counts(self) -> dict[str, int]: ...
    @property
    def totals(self) -> dict[str, int]: ...
    @property
    def map(self) -> FeatureMap: ...
    def pose(self, frame: int) -> Pose: ...
    def reset(self) -> None: ...

class PipelineFrame:
    """One frame's result of Pipeline.process() (copies)."""

    frame: int
    time: float
    tracks: list[Track]
    lost: list[LostTrack]
    @property
    def started(self) -> npt.NDArray[np.float64]: ...  # (N, 3) id, x, y
    located: list[LocatedFeature]
    @property
    def rejected(self) -> npt.NDArray[np.int32]: ...
    @property
    def counts(self) -> dict[str, int]: ...
    points: list[MapPoint]
    @property
    def positions(self) -> npt.NDArray[np.float64]: ...
    @property
    def labels(self) -> npt.NDArray[np.int32]: ...
    cylinders: list[Cylinder]
    command: Optional[VehicleCommand]
    avoidance: Optional[AvoidanceStatus]
    avoided_label: Optional[int]
    @property
    def times_ms(self) -> dict[str, float]: ...

class Pipeline:
    """fly's and replay's per-frame pipeline on frames and poses held in memory; every parameter from a
    scenario (as simulate() takes one) and its overrides."""

    def __init__(
        self,
        scenario: ScenarioSource = None,
        *,
        camera: Optional[Camera] = None,
        gimbal: Optional[Gimbal] = None,
        waypoints: Optional[Sequence[Waypoint]] = None,
        terrain: Optional[Terrain] = None,
        backend: BackendName = "auto",
        overrides: Optional[_Union[_Mapping[str, _Any], Sequence[str]]] = None,
        **keyword_overrides: _Any,
    ) -> None: ...
    def process(
        self, frame: npt.ArrayLike, time: float, pose: Pose, state: Optional[VehicleState] = None
    ) -> PipelineFrame: ...
    @property
    def backend(self) -> str: ...
    @property
    def guided(self) -> bool: ...
    @property
    def camera(self) -> Camera: ...
    @property
    def gimbal(self) -> Gimbal: ...
    @property
    def waypoints(self) -> list[Waypoint]: ...
