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
Points = npt.ArrayLike  # (N, 2) x, y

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
) -> npt.NDArray[np.float64]:
    """The strongest spread-out corners of a response: (N, 3) float64 x, y, strength, strongest first."""

def correlation_surface(
    prev: npt.NDArray[np.uint8],
    curr: npt.NDArray[np.uint8],
    x: int,
    y: int,
    template_size: int = 11,
    search_radius: int = 8,
    backend: BackendName | str = "auto",
    predicted: Optional[Sequence[int]] = None,
) -> npt.NDArray[np.float32]:
    """The (2s+1, 2s+1) correlation scores of the template at (x, y); [dy + s, dx + s] is offset (dx, dy)."""

def correlation_surfaces(
    prev: npt.NDArray[np.uint8],
    curr: npt.NDArray[np.uint8],
    templates: npt.ArrayLike,
    searches: npt.ArrayLike,
    template_size: int = 11,
    search_radius: int = 8,
    backend: BackendName | str = "auto",
) -> npt.NDArray[np.float32]:
    """The (N, 2s+1, 2s+1) correlation surfaces of (N, 2) integer templates and search centres."""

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
) -> TrackResults:
    """Tracks (N, 2) points of prev into curr by correlation, with sub-pixel peaks and the paper's checks."""

class Track:
    """One feature followed across frames by a Tracker (a snapshot)."""

    @property
    def id(self) -> int:
        """Unique within its Tracker, increasing."""
    @property
    def history(self) -> npt.NDArray[np.float64]:
        """(K, 2): positions, oldest first."""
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
    def position(self) -> tuple[float, float]:
        """The newest position (x, y)."""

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
