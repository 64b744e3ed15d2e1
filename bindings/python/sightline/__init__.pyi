# Type stubs of the package sightline (the compiled core sightline._sightline, re-exported).
from typing import Literal, Optional, Sequence

import numpy as np
import numpy.typing as npt

from . import cv2compat as cv2compat

__version__: str

BackendName = Literal["auto", "scalar", "simd", "opencl"]
BorderName = Literal["reflect101", "replicate", "reflect"]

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
