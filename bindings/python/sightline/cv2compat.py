"""Drop-in replacements for OpenCV functions, with OpenCV's exact signatures.

``from sightline.cv2compat import cornerHarris`` and call it wherever ``cv2.cornerHarris`` was
called: the accelerated domain runs Sightline's SIMD backend (results equal OpenCV's to float
rounding, and are bit-identical across Sightline's backends); every other call is passed to
``cv2`` unchanged, so its result, errors included, is OpenCV's own.
"""

from __future__ import annotations

import math
import numbers
from typing import Any, Optional

import cv2
import numpy as np

from . import _sightline

__all__ = ["cornerHarris"]

# OpenCV border types the Sightline kernels implement (BORDER_ISOLATED combinations are not among
# them; they go to cv2).
_BORDERS = {
    cv2.BORDER_REFLECT_101: "reflect101",  # == cv2.BORDER_DEFAULT
    cv2.BORDER_REPLICATE: "replicate",
    cv2.BORDER_REFLECT: "reflect",
}


def _is_int(value: Any) -> bool:
    return isinstance(value, numbers.Integral) and not isinstance(value, (bool, np.bool_))


def _viewable(array: np.ndarray, item: int) -> bool:
    """True when (pointer, positive row stride, unit column stride) describes ``array``."""
    height, width = array.shape
    return (width <= 1 or array.strides[1] == item) and (height <= 1 or array.strides[0] >= width * item)


def _accelerated_source(src: Any) -> bool:
    return (
        isinstance(src, np.ndarray)
        and src.ndim == 2
        and src.dtype == np.uint8
        and src.size > 0
        and _viewable(src, 1)
    )


def _accelerated_destination(dst: Any, src: np.ndarray) -> bool:
    if dst is None:
        return True
    return (
        isinstance(dst, np.ndarray)
        and dst.ndim == 2
        and dst.dtype == np.float32
        and dst.shape == src.shape
        and dst.flags.writeable
        and _viewable(dst, 4)
        and not np.may_share_memory(dst, src)
    )


def cornerHarris(
    src: Any,
    blockSize: int,
    ksize: int,
    k: float,
    dst: Optional[Any] = None,
    borderType: int = cv2.BORDER_DEFAULT,
) -> Any:
    """cornerHarris(src, blockSize, ksize, k[, dst[, borderType]]) -> dst

    A drop-in for ``cv2.cornerHarris`` with the same signature, keywords and result: the Harris
    response ``det M - k (trace M)^2`` as a float32 array of ``src``'s shape.

    Runs Sightline's SIMD backend when all of these hold:

    * ``src`` is a non-empty 2-D ``uint8`` numpy array with unit column stride and a positive row
      stride (slices are viewed in place, not copied);
    * ``ksize == 3``, ``blockSize`` is an odd int in 3..15 and ``k`` is a finite real number;
    * ``borderType`` is ``cv2.BORDER_REFLECT_101`` (``cv2.BORDER_DEFAULT``),
      ``cv2.BORDER_REPLICATE`` or ``cv2.BORDER_REFLECT`` (without ``cv2.BORDER_ISOLATED``);
    * ``dst`` is None, or a writable float32 array of ``src``'s shape with unit column stride that
      does not overlap ``src``: the result is written into it and ``dst`` itself is returned, as
      cv2 does.

    The result then equals cv2's within float rounding (relative to ``max|R|``). Every other call --
    other ``ksize``, block sizes or borders, float32 or multi-channel input, ``cv2.UMat`` input or
    output, other array layouts, a ``dst`` cv2 would reallocate or reject, non-integer arguments --
    is delegated unchanged to ``cv2.cornerHarris(src, blockSize, ksize, k, dst, borderType)``.
    """
    border = _BORDERS.get(borderType) if _is_int(borderType) else None
    if (
        border is not None
        and _is_int(ksize)
        and ksize == 3
        and _is_int(blockSize)
        and 3 <= blockSize <= 15
        and blockSize % 2 == 1
        and isinstance(k, numbers.Real)
        and not isinstance(k, (bool, np.bool_))
        and math.isfinite(k)
        and _accelerated_source(src)
        and _accelerated_destination(dst, src)
    ):
        return _sightline.harris(src, int(blockSize), float(k), border, None, "simd", out=dst)
    return cv2.cornerHarris(src, blockSize, ksize, k, dst, borderType)
