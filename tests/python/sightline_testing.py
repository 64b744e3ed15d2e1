"""Shared helpers of the Python tests: seeded inputs, bit comparisons, the OpenCL requirement."""

import os
import zlib

import numpy as np

import sightline

# The base seed; every test derives its own from it and its name (see the rng fixture).
SEED = int(os.environ.get("SIGHTLINE_TEST_SEED", "20240607"))

# CTest sets SIGHTLINE_REQUIRE_OPENCL=ON: a missing OpenCL backend is then a failure, not a skip.
REQUIRE_OPENCL = os.environ.get("SIGHTLINE_REQUIRE_OPENCL", "").strip().upper() in {"ON", "1", "TRUE", "YES"}

BORDERS = ("reflect101", "replicate", "reflect")
BLOCK_SIZES = tuple(range(3, 16, 2))


def seed_for(name):
    """A stable per-test seed (crc32 of the test id mixed with SEED)."""
    return (SEED * 1_000_003 + zlib.crc32(name.encode())) % 2**32


def random_image(rng, height, width):
    return rng.integers(0, 256, size=(height, width), dtype=np.uint8)


def natural_image(rng, height, width):
    """Smooth structure plus a gradient: blurred noise, like a scene rather than static."""
    import cv2

    noise = cv2.GaussianBlur(rng.normal(0.0, 1.0, (height, width)), (0, 0), 4.0)
    noise = (noise - noise.min()) / max(noise.max() - noise.min(), 1e-12) * 180.0
    ramp = np.linspace(0.0, 60.0, width)[None, :] + np.linspace(0.0, 15.0, height)[:, None]
    return np.clip(noise + ramp, 0, 255).astype(np.uint8)


def assert_same_bits(actual, expected, what):
    """Bitwise equality of two float32 arrays; on a mismatch names the first (x, y) and both values."""
    assert isinstance(actual, np.ndarray), f"{what}: got {type(actual).__name__}"
    assert actual.dtype == np.float32, f"{what}: dtype {actual.dtype}"
    assert actual.shape == expected.shape, f"{what}: shape {actual.shape} != {expected.shape}"
    a_bits = np.ascontiguousarray(actual).view(np.uint32)
    e_bits = np.ascontiguousarray(expected).view(np.uint32)
    if not np.array_equal(a_bits, e_bits):
        y, x = map(int, np.argwhere(a_bits != e_bits)[0])
        count = int(np.count_nonzero(a_bits != e_bits))
        raise AssertionError(
            f"{what}: {count} pixels differ (seed base {SEED}); first at (x={x}, y={y}): "
            f"{actual[y, x]!r} (0x{int(a_bits[y, x]):08x}) != {expected[y, x]!r} (0x{int(e_bits[y, x]):08x})"
        )


def assert_close_to_opencv(actual, expected, what, relative=1e-5):
    """|actual - expected| <= relative * max|expected| everywhere (float rounding, not exactness)."""
    assert actual.shape == expected.shape, f"{what}: shape {actual.shape} != {expected.shape}"
    scale = float(np.abs(expected).max())
    error = float(np.abs(actual.astype(np.float64) - expected.astype(np.float64)).max())
    limit = relative * scale
    assert error <= limit, f"{what}: max error {error:g} > {relative:g} * max|R| = {limit:g}"


def opencl_available():
    return "opencl" in sightline.backends()


def assert_documented(classes, functions):
    """Every class, its public members (and __init__/__repr__/__len__) and every function has a docstring."""
    for cls in classes:
        assert (cls.__doc__ or "").strip(), cls.__name__
        for name, member in vars(cls).items():
            if name.startswith("_") and name not in ("__init__", "__repr__", "__len__"):
                continue
            if isinstance(member, cls) or name == "value":  # enum members; pybind11's own .value
                continue
            assert (getattr(member, "__doc__", None) or "").strip(), f"{cls.__name__}.{name} has no docstring"
    for function in functions:
        assert (function.__doc__ or "").strip(), function.__name__
