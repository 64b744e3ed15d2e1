"""Hypothesis strategies shared by the property tests: images in every numpy layout, arrays of the
wrong dtype or dimension, integers and floats at the edges of their types, and the check that a
call either raises the documented error naming its argument or returns a result."""

import math

import numpy as np
from hypothesis import event
from hypothesis import strategies as st

import sightline

# Integers at the edges of C's int and beyond it (pybind11 rejects those with a TypeError).
EDGE_INTS = (0, -1, 1, 2, 2**31 - 1, -(2**31), 2**31, -(2**31) - 1, 2**63 - 1, 10**30)
# Floats at the edges: NaN, infinities, the smallest subnormal, huge and tiny magnitudes.
EDGE_FLOATS = (math.nan, math.inf, -math.inf, 5e-324, -5e-324, 2.2e-308, 1e300, -1e300, 0.0, -0.0, 1e-300)

BAD_DTYPES = (np.int8, np.uint16, np.int32, np.float32, np.float64, np.bool_, object)


def mostly(valid, invalid, weight=3):
    """`valid` `weight` times as often as `invalid`: most examples get past argument checking."""
    return st.sampled_from([True] * weight + [False]).flatmap(lambda good: valid if good else invalid)


def edge_ints(low=-5, high=40):
    """Mostly ordinary ints in [low, high], sometimes the edges of int32 and beyond."""
    return st.one_of(st.integers(low, high), st.sampled_from(EDGE_INTS))


def edge_floats(low=-1e3, high=1e3):
    """Mostly ordinary floats in [low, high], sometimes NaN, infinities, subnormals, 1e300."""
    return st.one_of(st.floats(low, high, allow_nan=False), st.sampled_from(EDGE_FLOATS))


def finite_floats(low=-1e3, high=1e3):
    return st.floats(low, high, allow_nan=False, allow_infinity=False)


# The library views the first two in place; the others are a ValueError naming the array. The
# viewable ones are listed twice so that most examples reach the computation.
LAYOUTS = ("contiguous", "padded", "contiguous", "padded", "fortran", "reversed_rows", "reversed_columns",
           "every_other_column")


@st.composite
def images(draw, dtype=np.uint8, min_side=1, max_side=48, layouts=LAYOUTS):
    """(array, layout): a 2-D array of `dtype` whose memory layout is one of LAYOUTS; the values are
    random, constant (0 or the top) or a few levels, so flat and textured images both appear."""
    height = draw(st.integers(min_side, max_side))
    width = draw(st.integers(min_side, max_side))
    layout = draw(st.sampled_from(layouts))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    kind = draw(st.sampled_from(("random", "random", "zeros", "top", "levels")))
    if np.dtype(dtype) == np.uint8:
        top = 255
        if kind == "random":
            values = rng.integers(0, 256, (height, width), dtype=np.uint8)
        elif kind == "zeros":
            values = np.zeros((height, width), np.uint8)
        elif kind == "top":
            values = np.full((height, width), top, np.uint8)
        else:
            values = (rng.integers(0, 3, (height, width)) * 120).astype(np.uint8)
    else:
        values = rng.standard_normal((height, width)).astype(dtype)
        if kind == "zeros":
            values[:] = 0
    if layout == "contiguous":
        return values, layout
    if layout == "padded":  # a view into a larger array: row stride > width
        big = np.zeros((height + 3, width + 5), values.dtype)
        big[1:height + 1, 2:width + 2] = values
        return big[1:height + 1, 2:width + 2], layout
    if layout == "fortran":
        return np.asfortranarray(values), layout
    if layout == "reversed_rows":
        return np.ascontiguousarray(values[::-1])[::-1], layout
    if layout == "reversed_columns":
        return np.ascontiguousarray(values[:, ::-1])[:, ::-1], layout
    big = np.zeros((height, 2 * width), values.dtype)
    big[:, ::2] = values
    return big[:, ::2], layout


def row_view(array):
    """Whether (pointer, positive row stride, unit column stride) describes `array`: the layouts the
    library views in place."""
    height, width = array.shape
    item = array.itemsize
    return (width <= 1 or array.strides[1] == item) and (height <= 1 or array.strides[0] >= width * item)


def viewable(array):
    """Whether the library takes `array` as an input frame: always, since the conventions (README):
    layouts without a row view (row_view() false) are copied once rather than refused. Outputs
    (harris's out) must still have a row view."""
    return True


@st.composite
def wrong_arrays(draw, good_dtype=np.uint8, good_ndim=2):
    """Arrays that are not a 2-D `good_dtype` array: other dtypes, 0-d, 1-d, 3-d, (N, 1, 2)."""
    dtype = draw(st.sampled_from(BAD_DTYPES + (good_dtype,)))
    shape = draw(st.sampled_from(((), (5,), (4, 5, 1), (3, 1, 2), (4, 5), (1, 1))))
    if np.dtype(dtype) == np.dtype(good_dtype) and len(shape) == good_ndim:
        shape = (3, 1, 2)
    if dtype is object:
        return np.full(shape, 1, dtype=object)
    return np.zeros(shape, dtype=dtype)


def points_like(array):
    """Whether `array` is pixel points by the conventions (README): numbers of shape (N, 2), OpenCV's
    (N, 1, 2), or select_features' (N, 3)."""
    if array.dtype.kind not in "iuf":
        return False
    return (array.ndim == 2 and array.shape[1] in (2, 3)) or (array.ndim == 3 and array.shape[1:] == (1, 2))


def pair_of_ints():
    return st.tuples(edge_ints(-5, 60), edge_ints(-5, 60))


def outcome(call, *names, errors=(ValueError, TypeError)):
    """Runs call(): returns ("ok", result), or ("error", exception) when it raised one of `errors`
    whose message names one of `names` (the argument, as the documentation promises). Any other
    exception (MemoryError, RuntimeError, SystemError) propagates and fails the property."""
    try:
        result = call()
        event("call returned")
        return "ok", result
    except errors as e:
        event("call raised")
        message = str(e)
        assert any(name in message for name in names), (
            f"{type(e).__name__} does not name any of {names}: {message[:400]}"
        )
        return "error", e


def is_int32(value):
    return -(2**31) <= value < 2**31


def opencl():
    return "opencl" in sightline.backends()
