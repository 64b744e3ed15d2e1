"""Property-based tests (Hypothesis) of the whole Python API: random shapes, memory layouts, dtypes,
dimensions and parameters at the edges of their types. Every call either raises the documented
error (sightline.Error / ValueError / TypeError) whose message names the bad argument, or returns
what a reference returns: the scalar backend's bits for the accelerated backends and SIMD targets,
OpenCV, scipy or a plain numpy oracle otherwise. Inputs that crash the interpreter or give garbage
today are kept as strict xfail reproducers, run in a subprocess so that they cannot take pytest
down. Runs are derandomized, so CI sees the same examples every time."""

import math
import os
import subprocess
import sys
import textwrap

import cv2
import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import sightline
from sightline_testing import BORDERS, assert_same_bits
from strategies import (
    EDGE_FLOATS,
    edge_floats,
    edge_ints,
    finite_floats,
    images,
    is_int32,
    mostly,
    opencl,
    outcome,
    pair_of_ints,
    points_like,
    viewable,
    wrong_arrays,
)


def examples(n):
    """Deterministic settings sized to the ~60 s budget of this file on two cores."""
    return settings(
        max_examples=n,
        deadline=None,
        derandomize=True,
        database=None,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much],
    )


OPENCV_BORDER = {"reflect101": cv2.BORDER_REFLECT_101, "replicate": cv2.BORDER_REPLICATE, "reflect": cv2.BORDER_REFLECT}


def accelerated_runs():
    """(label, backend, SIMD target) of every backend and SIMD target besides the scalar reference."""
    runs = [(f"simd/{target}", "simd", target) for target in sightline.simd_targets()]
    runs.append(("simd/auto", "simd", "auto"))
    if opencl():
        runs.append(("opencl", "opencl", None))
    return runs


def on(backend, target):
    if target is not None:
        sightline.set_simd_target(target)
    return backend


def rois():
    """None, a small ROI near the origin (inside most images), or one with coordinates at the edges."""
    small = st.tuples(st.integers(0, 8), st.integers(0, 8), st.integers(1, 16), st.integers(1, 16))
    edges = st.tuples(edge_ints(-3, 45), edge_ints(-3, 45), edge_ints(-3, 45), edge_ints(-3, 45))
    return st.one_of(st.none(), st.none(), small, edges)


def roi_inside(roi, width, height):
    if roi is None:
        return True
    x, y, w, h = roi
    return w > 0 and h > 0 and x >= 0 and y >= 0 and x + w <= width and y + h <= height


def isolated(code):
    """A fresh interpreter running `code` (so that a segfault or abort cannot take pytest down),
    started now; the caller waits for it."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in [os.path.dirname(os.path.dirname(sightline.__file__)),
                                                      env.get("PYTHONPATH", "")] if p)
    prelude = "import numpy as np\nimport sightline\n"
    return subprocess.Popen([sys.executable, "-c", prelude + textwrap.dedent(code)], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, env=env)


def assert_isolated_ok(process, timeout=60):
    """The reproducer exits normally (rc 0): no crash, no hang, and its own asserts hold."""
    try:
        output, _ = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        process.kill()
        process.communicate()
        raise AssertionError(f"timed out after {timeout} s")
    assert process.returncode == 0, f"exit status {process.returncode}: {output[-2000:]}"


# ---------------------------------------------------------------------------------------------------
# harris, cv2compat.cornerHarris


def harris_failures(img, block_size, k, border, roi, backend="scalar"):
    """The names of every argument harris must reject, from its documentation."""
    failing = []
    if not viewable(img):
        failing.append("img")
    if not is_int32(block_size):
        failing.append("block_size")  # pybind11's TypeError lists the signature
    elif not (3 <= block_size <= 15 and block_size % 2 == 1):
        failing.append("block_size")
    if not math.isfinite(k):
        failing.append("k must")
    if border not in BORDERS:
        failing.append("border")
    if roi is not None and (not all(is_int32(v) for v in roi) or not roi_inside(roi, img.shape[1], img.shape[0])):
        failing.append("roi")
    return failing


# The scalar reference either rejects the call, naming exactly a bad argument, or returns a float32
# array of the ROI's shape without NaN; every SIMD target and OpenCL give the same error class or the
# same bits; a valid call on a viewable layout agrees with cv2.cornerHarris to float rounding.
@examples(150)
@given(
    image=images(max_side=40),
    block_size=mostly(st.sampled_from([3, 5, 7, 9, 15]), edge_ints(-3, 17)),
    k=mostly(finite_floats(-0.3, 0.3), st.sampled_from(EDGE_FLOATS)),
    border=mostly(st.sampled_from(BORDERS), st.sampled_from(["constant", "", "REFLECT101"])),
    roi=rois(),
)
def test_harris_every_backend_and_target_equals_the_reference(image, block_size, k, border, roi):
    img, layout = image
    failing = harris_failures(img, block_size, k, border, roi)
    status, reference = outcome(lambda: sightline.harris(img, block_size, k, border, roi, "scalar"),
                                *(failing or ["(none)"]))
    assert (status == "error") == bool(failing), f"{layout}: expected errors {failing}, got {reference!r}"
    for label, backend, target in accelerated_runs():
        other_status, result = outcome(lambda: sightline.harris(img, block_size, k, border, roi, on(backend, target)),
                                       *(failing or ["(none)"]))
        assert other_status == status, f"{label}: {result!r}"
        if status == "ok":
            assert_same_bits(result, reference, f"{label} {layout} {img.shape} block {block_size} k {k} {border} {roi}")
        else:
            assert type(result) is type(reference), f"{label}: {result!r} vs {reference!r}"
    if status == "error":
        return
    x, y, w, h = roi if roi is not None else (0, 0, img.shape[1], img.shape[0])
    assert reference.shape == (h, w) and reference.dtype == np.float32
    assert not np.isnan(reference).any(), "NaN in the response"
    if abs(k) <= 0.3:
        expected = cv2.cornerHarris(np.ascontiguousarray(img), block_size, 3, k, borderType=OPENCV_BORDER[border])
        expected = expected[y:y + h, x:x + w]
        scale = float(np.abs(expected).max())
        error = float(np.abs(reference.astype(np.float64) - expected).max())
        assert error <= 1e-5 * scale + 1e-30, f"max error {error:g} vs max|R| {scale:g}"


# Arrays that are not 2-D uint8 (other dtypes, 0-d, 1-d, 3-d, (N, 1, 2)) are a TypeError naming img;
# empty images a ValueError naming img; `out` of the wrong dtype or shape names out.
@examples(60)
@given(img=wrong_arrays(), backend=st.sampled_from(["scalar", "simd", "opencl"]),
       empty=st.sampled_from([(0, 0), (0, 5), (5, 0)]))
def test_harris_rejects_arrays_of_the_wrong_kind(img, backend, empty):
    if backend == "opencl" and not opencl():
        backend = "simd"
    with pytest.raises(TypeError, match="img"):
        sightline.harris(img, backend=backend)
    with pytest.raises(ValueError, match="img"):
        sightline.harris(np.zeros(empty, np.uint8), backend=backend)
    good = np.zeros((6, 7), np.uint8)
    status, error = outcome(lambda: sightline.harris(good, backend=backend, out=img), "out")
    assert status == "error"


# The drop-in: cv2compat.cornerHarris returns what cv2.cornerHarris returns (to float rounding where it
# accelerates, exactly where it delegates) and raises cv2.error where cv2 does.
@examples(120)
@given(
    image=images(max_side=32),
    block_size=st.sampled_from([-1, 0, 1, 2, 3, 5, 15, 17]),
    ksize=st.sampled_from([1, 3, 3, 3, 5, -1]),
    k=st.one_of(finite_floats(-0.3, 0.3), st.sampled_from([math.nan, math.inf, 5e-324, 0.0])),
    border=st.sampled_from([cv2.BORDER_REFLECT_101, cv2.BORDER_REPLICATE, cv2.BORDER_REFLECT,
                            cv2.BORDER_CONSTANT, cv2.BORDER_REFLECT_101 | cv2.BORDER_ISOLATED]),
    as_float=st.booleans(),
)
def test_cv2compat_cornerHarris_is_a_drop_in(image, block_size, ksize, k, border, as_float):
    from sightline.cv2compat import cornerHarris

    img, layout = image
    if as_float:
        img = img.astype(np.float32)
    try:
        expected = cv2.cornerHarris(img, block_size, ksize, k, borderType=border)
    except cv2.error:
        with pytest.raises(cv2.error):
            cornerHarris(img, block_size, ksize, k, borderType=border)
        return
    actual = cornerHarris(img, block_size, ksize, k, borderType=border)
    assert actual.shape == expected.shape and actual.dtype == expected.dtype
    finite = np.isfinite(expected)
    np.testing.assert_array_equal(np.isfinite(actual), finite, err_msg=f"{layout}: non-finite values differ")
    if finite.any():
        scale = float(np.abs(expected[finite]).max())
        error = float(np.abs(actual[finite].astype(np.float64) - expected[finite]).max())
        assert error <= 1e-5 * scale + 1e-30, f"{layout}: max error {error:g} vs max|R| {scale:g}"


# ---------------------------------------------------------------------------------------------------
# select_features


def selection_oracle(response, max_features, min_distance, min_strength, relative, roi, margin):
    """The documented selection in plain numpy (no epipole): the area is the ROI less the margin; the
    candidates are its 3x3 local maxima (v > 0, earlier neighbours strictly weaker, later ones no
    stronger, neighbours anywhere in the image) at least max(min_strength, relative * peak, 0); the
    strongest first (ties by row, then column), each more than min_distance from every stronger pick."""
    height, width = response.shape
    x0, y0, w, h = roi if roi is not None else (0, 0, width, height)
    x0, y0, x1, y1 = max(x0, margin), max(y0, margin), min(x0 + w, width - margin), min(y0 + h, height - margin)
    if x1 <= x0 or y1 <= y0:
        return np.zeros((0, 3))
    area = response[y0:y1, x0:x1].astype(np.float64)
    threshold = max(min_strength, relative * max(0.0, float(area.max())), 0.0)
    padded = np.full((height + 2, width + 2), -np.inf)
    padded[1:-1, 1:-1] = response
    candidates = []
    for y in range(y0, y1):
        for x in range(x0, x1):
            v = float(response[y, x])
            if not (v > 0 and v >= threshold):
                continue
            around = padded[y:y + 3, x:x + 3]
            earlier = [around[0, 0], around[0, 1], around[0, 2], around[1, 0]]
            later = [around[1, 2], around[2, 0], around[2, 1], around[2, 2]]
            if all(n < v for n in earlier) and all(n <= v for n in later):
                candidates.append((-v, y, x))
    candidates.sort()
    picks = []
    for negative, y, x in candidates:
        if len(picks) >= max_features:
            break
        if all(max(abs(x - px), abs(y - py)) > min_distance for px, py, _ in picks):
            picks.append((x, y, -negative))
    return np.array(picks, dtype=np.float64).reshape(-1, 3)


def select_features_takes_a_backend():
    """Whether this build has select_features(..., backend=...) (its signature's first line says)."""
    return "backend" in (sightline.select_features.__doc__ or "").splitlines()[0]


@st.composite
def responses(draw):
    """float32 responses: Harris responses of random images or plain noise, with NaN, infinities,
    FLT_MAX, subnormals or -0 sometimes planted, in every memory layout."""
    if draw(st.booleans()):
        img, _ = draw(images(min_side=1, max_side=40, layouts=("contiguous",)))
        values = sightline.harris(img, backend="scalar")
    else:
        values, _ = draw(images(dtype=np.float32, min_side=1, max_side=40, layouts=("contiguous",)))
    values = values.copy()
    for _ in range(draw(st.sampled_from([0, 0, 0, 1, 2]))):
        special = draw(st.sampled_from([np.nan, np.inf, -np.inf, 3.4028235e38, 1e-45, -0.0]))
        values[draw(st.integers(0, values.shape[0] - 1)), draw(st.integers(0, values.shape[1] - 1))] = special
    layout = draw(st.sampled_from(("contiguous", "padded", "fortran", "reversed_rows")))
    if layout == "padded":
        big = np.zeros((values.shape[0] + 2, values.shape[1] + 3), np.float32)
        big[1:-1, 1:-2] = values
        return big[1:-1, 1:-2], layout
    if layout == "fortran":
        return np.asfortranarray(values), layout
    if layout == "reversed_rows":
        return np.ascontiguousarray(values[::-1])[::-1], layout
    return values, layout


# select_features either names its bad argument or returns exactly the numpy oracle's picks; every
# backend picks the same (where the build has select_features(backend=...)). Not drawn here:
# min_distance near 2**31 and max_features near 2**31 (see the xfail reproducers below).
@examples(200)
@given(
    response=responses(),
    max_features=mostly(st.integers(0, 30), st.sampled_from([-1, -(2**31), 2**20, 2**40]), 6),
    min_distance=mostly(st.integers(1, 12), st.sampled_from([0, -1, -(2**31), 2**20, 2**30]), 6),
    min_strength=mostly(st.floats(-1e-3, 1e-2), st.sampled_from([math.nan, math.inf, -math.inf, 5e-324, -1e300]), 6),
    relative=mostly(st.floats(0, 1), st.sampled_from([math.nan, -0.0, -1e-300, 1.0000001, 0.0]), 6),
    roi=rois(),
    margin=mostly(st.one_of(st.none(), st.integers(0, 6)), st.sampled_from([-1, 2**31 - 1, -(2**31)]), 6),
)
def test_select_features_equals_the_oracle(response, max_features, min_distance, min_strength, relative, roi, margin):
    values, layout = response
    failing = []
    if not is_int32(max_features) or max_features < 0:
        failing.append("max_features")
    if min_distance < 1:
        failing.append("min_distance")
    if not math.isfinite(min_strength):
        failing.append("min_strength")
    if not (0 <= relative <= 1):
        failing.append("min_relative_strength")
    if margin is not None and margin < 0:
        failing.append("margin")
    if roi is not None and (not all(is_int32(v) for v in roi) or not roi_inside(roi, values.shape[1], values.shape[0])):
        failing.append("roi")
    if not viewable(values):
        failing.append("response")
    if not np.isfinite(values).all():
        failing.append("response")
    call = lambda **extra: sightline.select_features(values, max_features, min_distance, min_strength, relative, roi,
                                                     None, 0.0, margin, **extra)
    status, result = outcome(call, *(failing or ["(none)"]))
    assert (status == "error") == bool(failing), f"{layout}: expected errors {failing}, got {result!r}"
    if status == "error":
        return
    expected = selection_oracle(values, max_features, min_distance, min_strength, relative, roi,
                                13 if margin is None else margin)
    assert result.dtype == np.float64 and result.shape == expected.shape, f"{result} != {expected}"
    np.testing.assert_array_equal(result, expected)
    if select_features_takes_a_backend():
        for label, backend, target in accelerated_runs():
            np.testing.assert_array_equal(call(backend=on(backend, target)), result, err_msg=label)


# With an epipole the strengths are weighted: the picks stay in the area, sorted, spread out, and the
# same on every backend; a NaN or infinite epipole or a weight outside [0, 1] names itself.
@examples(60)
@given(
    response=responses(),
    epipole=mostly(st.tuples(finite_floats(-50, 100), finite_floats(-50, 100)),
                   st.tuples(edge_floats(-50, 100), edge_floats(-50, 100))),
    weight=mostly(st.floats(0, 1), st.sampled_from([math.nan, -1e-300, 1.5, math.inf])),
    min_distance=st.integers(1, 6),
)
def test_select_features_with_an_epipole(response, epipole, weight, min_distance):
    values, _ = response
    assume(viewable(values) and np.isfinite(values).all())
    failing = []
    if not all(math.isfinite(v) for v in epipole):
        failing.append("epipole")
    if not (0 <= weight <= 1):
        failing.append("epipole_weight")
    call = lambda **extra: sightline.select_features(values, 50, min_distance, 0.0, 0.0, None, epipole, weight, 0,
                                                     **extra)
    status, result = outcome(call, *(failing or ["(none)"]))
    assert (status == "error") == bool(failing), f"expected errors {failing}, got {result!r}"
    if status == "error":
        return
    assert np.isfinite(result).all()
    assert np.all(np.diff(result[:, 2]) <= 0), "not strongest first"
    xy = result[:, :2].astype(int)
    for i in range(len(xy)):
        for j in range(i):
            assert np.abs(xy[i] - xy[j]).max() > min_distance
    if select_features_takes_a_backend():
        for label, backend, target in accelerated_runs():
            np.testing.assert_array_equal(call(backend=on(backend, target)), result, err_msg=label)


# Responses that are not 2-D float32 arrays are a TypeError naming response.
@examples(30)
@given(response=wrong_arrays(good_dtype=np.float32))
def test_select_features_rejects_arrays_of_the_wrong_kind(response):
    with pytest.raises(TypeError, match="response"):
        sightline.select_features(response)


# ---------------------------------------------------------------------------------------------------
# correlation_surface(s)


def surface_oracle(prev, curr, x, y, px, py, w, s):
    """Eq. 3 in numpy: exact integer sums, the quotient in float64 rounded to float32; None when the
    template or the search area does not fit."""
    h = w // 2
    height, width = prev.shape
    if not (x - h >= 0 and y - h >= 0 and x + h < width and y + h < height):
        return None
    if not (px - s - h >= 0 and py - s - h >= 0 and px + s + h < width and py + s + h < height):
        return None
    t = prev[y - h:y + h + 1, x - h:x + h + 1].astype(np.int64)
    out = np.zeros((2 * s + 1, 2 * s + 1), np.float32)
    tt = int((t * t).sum())
    for dy in range(-s, s + 1):
        for dx in range(-s, s + 1):
            win = curr[py + dy - h:py + dy + h + 1, px + dx - h:px + dx + h + 1].astype(np.int64)
            den = tt + int((win * win).sum())
            out[dy + s, dx + s] = np.float32(2 * int((t * win).sum()) / den) if den else np.float32(0)
    return out


@st.composite
def frame_pairs(draw, max_side=40, min_side=1):
    """Two uint8 frames of one shape; the second often a shifted copy of the first."""
    prev, layout = draw(images(min_side=min_side, max_side=max_side))
    if draw(st.booleans()):
        curr = np.roll(np.ascontiguousarray(prev), (draw(st.integers(-3, 3)), draw(st.integers(-3, 3))), (0, 1))
    else:
        curr, _ = draw(images(min_side=prev.shape[0], max_side=prev.shape[0], layouts=("contiguous",)))
        curr = np.ascontiguousarray(np.resize(curr, prev.shape))
    return prev, curr, layout


# One surface: a bad size, an unusable layout or a template or search area outside the frame names
# itself; otherwise every backend returns the numpy oracle's bits. Positions reach 2**31 - 1 and -2**31.
@examples(200)
@given(
    frames=frame_pairs(min_side=4),
    template_size=mostly(st.sampled_from([3, 5, 7, 11]), edge_ints(-1, 33), 6),
    search_radius=mostly(st.integers(1, 4), edge_ints(-1, 33), 6),
    data=st.data(),
)
def test_correlation_surface_equals_the_oracle(frames, template_size, search_radius, data):
    prev, curr, layout = frames
    # Mostly positions whose template and search area fit (when any does), else anything.
    reach = template_size // 2 + search_radius if is_int32(template_size) and is_int32(search_radius) else 0
    height, width = prev.shape
    fitting = (st.tuples(st.integers(reach, width - 1 - reach), st.integers(reach, height - 1 - reach))
               if 0 <= reach and 2 * reach < min(width, height) else pair_of_ints())
    position = data.draw(mostly(fitting, pair_of_ints()), label="position")
    predicted = data.draw(st.one_of(st.none(), mostly(fitting, pair_of_ints())), label="predicted")
    x, y = position
    px, py = predicted if predicted is not None else position
    failing = []
    if not (is_int32(x) and is_int32(y)):
        failing += ["x", "y"]
    if predicted is not None and not all(is_int32(v) for v in predicted):
        failing.append("predicted")
    if not is_int32(template_size) or not (3 <= template_size <= 31 and template_size % 2 == 1):
        failing.append("template_size")
    if not is_int32(search_radius) or not (1 <= search_radius <= 32):
        failing.append("search_radius")
    if not viewable(prev):
        failing.append("prev")
    expected = None
    if not failing:
        expected = surface_oracle(prev, curr, x, y, px, py, template_size, search_radius)
        if expected is None:
            failing += ["prev", "curr"]  # "the 11x11 template at (x, y) does not fit in prev"
    for backend in sightline.backends():
        status, result = outcome(lambda: sightline.correlation_surface(prev, curr, x, y, template_size, search_radius,
                                                                       backend, predicted), *(failing or ["(none)"]))
        assert (status == "error") == bool(failing), f"{backend} {layout}: expected {failing}, got {result!r}"
        if status == "ok":
            assert_same_bits(result, expected, f"{backend} {layout} at {position} -> {predicted}")


def fits_int64(pair):
    return all(-(2**63) <= v < 2**63 for v in pair)


near = mostly(st.tuples(st.integers(4, 30), st.integers(4, 30)), pair_of_ints().filter(fits_int64), 8)


# A batch: the same surfaces as one call each, on every backend and SIMD target; a feature that does
# not fit is a ValueError naming it ("feature i"); empty batches give (0, 2s+1, 2s+1).
@examples(80)
@given(
    frames=frame_pairs(max_side=36, min_side=8),
    features=st.lists(st.tuples(near, near), max_size=6),
    template_size=st.sampled_from([3, 5, 7]),
    search_radius=st.integers(1, 4),
    dtype=st.sampled_from([np.int64, np.int32, np.int16]),
)
def test_correlation_surfaces_equal_one_call_each(frames, features, template_size, search_radius, dtype):
    prev, curr, _ = frames
    prev = np.ascontiguousarray(prev)
    templates = [t for t, _ in features]
    searches = [s for _, s in features]
    if any(not (np.iinfo(dtype).min <= v <= np.iinfo(dtype).max) for p in templates + searches for v in p):
        dtype = np.int64
    fits = [all(is_int32(v) for v in t + s) for t, s in features]
    t_array = np.array(templates, dtype=np.int64 if not all(fits) else dtype).reshape(-1, 2)
    s_array = np.array(searches, dtype=np.int64 if not all(fits) else dtype).reshape(-1, 2)
    oracles = [surface_oracle(prev, curr, *t, *s, template_size, search_radius) if ok else None
               for (t, s), ok in zip(features, fits)]
    runs = [("scalar", "scalar", None)] + accelerated_runs()
    for label, backend, target in runs:
        status, result = outcome(lambda: sightline.correlation_surfaces(
            prev, curr, t_array, s_array, template_size, search_radius, on(backend, target)),
            "feature", "templates", "searches")
        if all(o is not None for o in oracles):
            assert status == "ok", f"{label}: {result!r}"
            side = 2 * search_radius + 1
            assert result.shape == (len(features), side, side) and result.dtype == np.float32
            for i, expected in enumerate(oracles):
                assert_same_bits(result[i], expected, f"{label} feature {i}")
        else:
            assert status == "error", label
            first = next(i for i, o in enumerate(oracles) if o is None)
            if all(fits):
                assert f"feature {first}" in str(result), str(result)


# Positions that are not integer arrays (track: not numbers) are a TypeError naming them; 0-d, 1-d
# and 3-d arrays other than OpenCV's (N, 1, 2) a ValueError naming them (points_like(): the
# conventions, README); frames that are not 2-D uint8 a TypeError naming prev or curr.
@examples(40)
@given(bad=wrong_arrays(good_dtype=np.int64), frame=wrong_arrays())
def test_correlation_surfaces_reject_wrong_arrays(bad, frame):
    img = np.zeros((30, 30), np.uint8)
    good = np.array([[15, 15]])
    status, error = outcome(lambda: sightline.correlation_surfaces(img, img, bad, good, 5, 2), "templates")
    if status == "ok":  # an empty array of any shape is no features
        assert bad.size == 0 and error.shape[0] == 0
    status, error = outcome(lambda: sightline.correlation_surfaces(img, img, good, bad, 5, 2), "searches")
    assert status == "error" or bad.size == 0
    status, error = outcome(lambda: sightline.track(img, img, bad), "points")
    assert status == "error" or bad.size == 0 or points_like(bad)
    points = np.full((len(bad) if bad.ndim else 1, 2), 15.0)
    status, error = outcome(lambda: sightline.track(img, img, points, predicted=bad), "predicted")
    assert status == "error" or points_like(bad)
    with pytest.raises(TypeError, match="prev"):
        sightline.correlation_surface(frame, img, 15, 15)
    with pytest.raises(TypeError, match="curr"):
        sightline.correlation_surface(img, frame, 15, 15)


# ---------------------------------------------------------------------------------------------------
# track, Tracker


def same_track_results(a, b, label):
    for field in ("points", "ok", "status", "score", "residual"):
        x, y = getattr(a, field), getattr(b, field)
        assert x.dtype == y.dtype and x.shape == y.shape, f"{label} {field}"
        assert x.tobytes() == y.tobytes(), f"{label} {field}: {x} != {y}"


point_values = mostly(st.floats(-5, 45), st.sampled_from(EDGE_FLOATS + (2147483646.6, -2147483648.6, 2.0**31)))


# track: options out of range name themselves; otherwise every point gets a status (never an
# exception), non-finite or unrepresentable positions "invalid_input", untracked points keep their
# position, tracked ones move at most search_radius + 1 from their prediction, and every backend and
# SIMD target gives the same bits.
@examples(120)
@given(
    frames=frame_pairs(max_side=40, min_side=8),
    points=st.lists(st.tuples(point_values, point_values), max_size=5),
    shift=st.booleans(),
    template_size=mostly(st.sampled_from([5, 7, 11]), st.sampled_from([1, 4, 33, -1]), 8),
    search_radius=mostly(st.integers(1, 6), st.sampled_from([0, 33, -1]), 8),
    min_score=mostly(st.floats(-1, 1), st.sampled_from([math.nan, math.inf, -1e300]), 8),
    max_residual=mostly(st.floats(0, 1), st.sampled_from([math.nan, math.inf, -1.0, 5e-324]), 8),
    max_ambiguity=mostly(st.floats(0, 1), st.sampled_from([math.nan, math.inf, -1.0, 0.0]), 8),
    max_forward_backward=mostly(st.floats(0, 3), st.sampled_from([math.nan, math.inf, -1.0, 0.0]), 8),
    subpixel=mostly(st.sampled_from(["refined", "biquadratic"]), st.just("linear"), 8),
)
def test_track_statuses_and_backends(frames, points, shift, template_size, search_radius, min_score, max_residual,
                                     max_ambiguity, max_forward_backward, subpixel):
    prev, curr, layout = frames
    pts = np.array(points, dtype=np.float64).reshape(-1, 2)
    predicted = pts + 1.0 if shift and len(pts) else None
    failing = []
    if not (3 <= template_size <= 31 and template_size % 2 == 1):
        failing.append("template_size")
    if not (1 <= search_radius <= 32):
        failing.append("search_radius")
    if not math.isfinite(min_score):
        failing.append("min_score")
    if not (max_residual >= 0):
        failing.append("max_residual")
    if not (math.isfinite(max_ambiguity) and max_ambiguity >= 0):
        failing.append("max_ambiguity")
    if not (math.isfinite(max_forward_backward) and max_forward_backward >= 0):
        failing.append("max_forward_backward")
    if subpixel not in ("refined", "biquadratic"):
        failing.append("subpixel")
    if not viewable(prev):
        failing.append("prev")
    call = lambda backend: sightline.track(prev, curr, pts, template_size, search_radius, predicted, min_score,
                                           max_residual, subpixel, backend, max_ambiguity, max_forward_backward)
    status, reference = outcome(lambda: call("scalar"), *(failing or ["(none)"]))
    assert (status == "error") == bool(failing), f"{layout}: expected {failing}, got {reference!r}"
    if status == "error":
        return
    assert len(reference) == len(pts)
    codes = set(int(c) for c in sightline.TrackStatus)
    start = predicted if predicted is not None else pts
    for i in range(len(pts)):
        code = int(reference.status[i])
        assert code in codes
        assert bool(reference.ok[i]) == (code == sightline.TrackStatus.tracked)
        representable = all(math.isfinite(v) and abs(v) < 2**31 - 64 for v in (*pts[i], *start[i]))
        if not all(math.isfinite(v) for v in (*pts[i], *start[i])):
            assert code == sightline.TrackStatus.invalid_input, reference.status_names[i]
        if reference.ok[i]:
            assert representable
            assert np.isfinite(reference.points[i]).all()
            assert np.abs(reference.points[i] - np.round(start[i])).max() <= search_radius + 1
            assert min_score <= reference.score[i] <= 1
        else:
            np.testing.assert_array_equal(reference.points[i], pts[i])
    for label, backend, target in accelerated_runs():
        same_track_results(call(on(backend, target)), reference, label)


def tracker_frames(seed, shape, count):
    """A textured scene panned by one pixel a frame: something to track."""
    rng = np.random.default_rng(seed)
    scene = cv2.GaussianBlur(rng.integers(0, 256, (shape[0] + 2 * count, shape[1] + 2 * count)).astype(np.float64),
                              (0, 0), 1.5)
    scene = ((scene - scene.min()) / max(np.ptp(scene), 1e-9) * 255).astype(np.uint8)
    return [np.ascontiguousarray(scene[i:i + shape[0], i:i + shape[1]]) for i in range(count)]


def tracker_snapshot(tracks):
    return [(t.id, t.age, t.history.tobytes(), np.float32(t.score).tobytes()) for t in tracks]


# Tracker: a bad option names itself at construction; otherwise over a few frames (with homography or
# predicted at their edges) the live tracks are at most target_count, with unique increasing ids,
# at most max_history positions inside the frame, and the same on every backend.
@examples(60)
@given(
    seed=st.integers(0, 2**16),
    shape=st.one_of(st.just((1, 1)), st.tuples(st.integers(1, 48), st.integers(1, 48)),
                    st.tuples(st.integers(24, 48), st.integers(24, 48))),
    target_count=mostly(st.integers(0, 60), st.sampled_from([-1, -(2**31)]), 8),
    max_history=mostly(st.integers(1, 4), st.sampled_from([0, -1]), 8),
    min_distance=mostly(st.integers(1, 8), st.sampled_from([0, -1]), 8),
    margin=mostly(st.one_of(st.none(), st.integers(0, 10)), st.just(-1), 8),
    k=mostly(st.floats(0.0, 0.2), st.sampled_from([math.nan, math.inf]), 8),
    block_size=mostly(st.sampled_from([3, 5]), st.sampled_from([4, 17]), 8),
    guide=st.sampled_from(["none", "identity", "shift", "nan", "zeros", "flip", "predicted_far", "predicted_nan",
                           "predicted_wrong_length"]),
)
def test_tracker_updates(seed, shape, target_count, max_history, min_distance, margin, k, block_size, guide):
    failing = []
    if target_count < 0:
        failing.append("target_count")
    if max_history < 1:
        failing.append("max_history")
    if min_distance < 1:
        failing.append("min_distance")
    if margin is not None and margin < 0:
        failing.append("margin")
    if not math.isfinite(k):
        failing.append("k must")
    if block_size not in (3, 5):
        failing.append("block_size")
    options = dict(target_count=target_count, max_history=max_history, min_distance=min_distance, margin=margin,
                   k=k, block_size=block_size, template_size=7, search_radius=4)
    status, tracker = outcome(lambda: sightline.Tracker(backend="scalar", **options), *(failing or ["(none)"]))
    assert (status == "error") == bool(failing), f"expected {failing}, got {tracker!r}"
    if status == "error":
        return
    frames = tracker_frames(seed, shape, 3)
    runs = [("scalar", "scalar", None)] + accelerated_runs()[-2:]
    snapshots = {}
    for label, backend, target in runs:
        tracker = sightline.Tracker(backend=on(backend, target), **options)
        history = []
        for index, frame in enumerate(frames):
            n = len(tracker)
            kwargs = {}
            if index and guide == "identity":
                kwargs["homography"] = np.eye(3)
            elif index and guide == "shift":
                kwargs["homography"] = [[1, 0, -1], [0, 1, -1], [0, 0, 1]]
            elif index and guide == "nan":
                kwargs["homography"] = np.full((3, 3), np.nan)
            elif index and guide == "zeros":
                kwargs["homography"] = np.zeros((3, 3))
            elif index and guide == "flip":
                kwargs["homography"] = np.diag([1.0, 1.0, -1.0])
            elif index and guide == "predicted_far":
                kwargs["predicted"] = np.full((n, 2), 1e300)
            elif index and guide == "predicted_nan":
                kwargs["predicted"] = np.full((n, 2), np.nan)
            elif index and guide == "predicted_wrong_length":
                kwargs["predicted"] = np.zeros((n + 1, 2))
            step, tracks = outcome(lambda: tracker.update(frame, **kwargs), "homography", "predicted")
            if step == "error":
                assert guide in ("nan", "predicted_wrong_length"), f"{guide}: {tracks!r}"
                continue
            assert len(tracks) <= target_count
            ids = [t.id for t in tracks]
            assert len(set(ids)) == len(ids)
            for t in tracks:
                assert 1 <= len(t.history) <= max_history
                x, y = t.position
                assert 0 <= x <= shape[1] - 1 and 0 <= y <= shape[0] - 1, (x, y)
            history.append(tracker_snapshot(tracks))
        snapshots[label] = history
    reference = snapshots["scalar"]
    for label, history in snapshots.items():
        assert history == reference, label


# Frames that are not 2-D uint8 arrays are a TypeError naming frame; a frame of another shape than
# the first, a ValueError naming it.
@examples(20)
@given(frame=wrong_arrays())
def test_tracker_rejects_wrong_frames(frame):
    tracker = sightline.Tracker(backend="scalar")
    with pytest.raises(TypeError, match="frame"):
        tracker.update(frame)
    tracker.update(np.zeros((20, 20), np.uint8))
    with pytest.raises(ValueError, match="frame"):
        tracker.update(np.zeros((20, 21), np.uint8))


# ---------------------------------------------------------------------------------------------------
# Geometry: pixel_to_ray, project, intersect_rays, triangulate


@st.composite
def cameras(draw, distortion=True):
    width = draw(st.integers(1, 640))
    height = draw(st.integers(1, 480))
    # Normalised radii up to ~0.7 at the corners: the lens stays far from its fold.
    f = draw(st.floats(1.0, 3.0)) * max(width, height, 50)
    coefficients = draw(st.sampled_from([0, 4, 5, 8])) if distortion else 0
    # Mild distortion: monotonic well past the corners, so every pixel has a ray.
    d = [draw(st.floats(-0.05, 0.05)) for _ in range(coefficients)]
    if coefficients >= 4:
        d[2] *= 0.01
        d[3] *= 0.01
    return sightline.Camera(f, f * draw(st.floats(0.9, 1.1)), (width - 1) / 2, (height - 1) / 2, width, height, d)


@st.composite
def poses(draw, extent=1e4):
    return sightline.Pose(
        position=[draw(finite_floats(-extent, extent)) for _ in range(3)],
        yaw=draw(finite_floats(-10, 10)), pitch=draw(finite_floats(-1.5, 1.5)), roll=draw(finite_floats(-3, 3)),
    )


gimbals = st.one_of(st.none(), st.builds(lambda a, e, o: sightline.Gimbal(a, e, o), finite_floats(-3, 3),
                                         finite_floats(-1.5, 1.5), st.tuples(*[finite_floats(-1, 1)] * 3)))


# Every pixel of the image (and a little beyond) gives a unit ray from the camera centre that projects
# back onto the pixel; NaN or infinite pixels, or pixels of the wrong shape, are a ValueError naming
# pixels; non-numbers a TypeError naming pixels.
@examples(150)
@given(camera=cameras(), pose=poses(), gimbal=gimbals, data=st.data())
def test_pixel_to_ray_and_project_round_trip(camera, pose, gimbal, data):
    n = data.draw(st.integers(0, 5))
    pixels = np.array([[data.draw(st.floats(-0.1 * camera.width, 1.1 * camera.width)),
                        data.draw(st.floats(-0.1 * camera.height, 1.1 * camera.height))] for _ in range(n)]).reshape(-1, 2)
    origins, directions = sightline.pixel_to_ray(camera, pose, pixels, gimbal)
    assert origins.shape == (n, 3) and directions.shape == (n, 3)
    np.testing.assert_allclose(np.linalg.norm(directions, axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(origins, np.broadcast_to(sightline.camera_centre(pose, gimbal), (n, 3)), atol=0)
    distance = data.draw(st.floats(1, 1e4))
    back = sightline.project(camera, pose, origins + distance * directions, gimbal)
    np.testing.assert_allclose(back, pixels, atol=1e-6 * max(1.0, camera.width) + 1e-9 * distance)
    if n:
        one_origin, one_direction = sightline.pixel_to_ray(camera, pose, pixels[0], gimbal)
        assert one_origin.shape == (3,) and one_direction.shape == (3,)
        np.testing.assert_array_equal(one_direction, directions[0])
    bad = data.draw(st.sampled_from([math.nan, math.inf, -math.inf]))
    with pytest.raises(ValueError, match="pixels"):
        sightline.pixel_to_ray(camera, pose, [[1.0, bad]], gimbal)
    # (N, 1, 2), (N, 3) and one (3,) row are pixels too (the conventions, README).
    shaped = data.draw(st.sampled_from([np.zeros((3, 1, 3)), np.zeros(4), np.zeros((2, 4)), np.zeros((1, 2, 2))]))
    with pytest.raises(ValueError, match="pixels"):
        sightline.pixel_to_ray(camera, pose, shaped, gimbal)
    with pytest.raises(TypeError, match="pixels"):
        sightline.pixel_to_ray(camera, pose, data.draw(st.sampled_from(["ab", None, np.zeros((1, 2), bool),
                                                                            np.full((1, 2), 1, object)])), gimbal)


# Pixels far outside the image (up to 1e6 px) still give unit directions or a documented error;
# points anywhere project to finite pixels or (nan, nan) for those on or behind the image plane.
@examples(100)
@given(camera=cameras(distortion=False), pose=poses(), gimbal=gimbals,
       pixel=st.tuples(finite_floats(-1e6, 1e6), finite_floats(-1e6, 1e6)),
       point=st.tuples(edge_floats(-1e6, 1e6), edge_floats(-1e6, 1e6), edge_floats(-1e6, 1e6)))
def test_far_pixels_and_points(camera, pose, gimbal, pixel, point):
    _, direction = sightline.pixel_to_ray(camera, pose, pixel, gimbal)
    assert np.isfinite(direction).all() and abs(np.linalg.norm(direction) - 1) < 1e-9, direction
    status, result = outcome(lambda: sightline.project(camera, pose, point, gimbal), "points")
    assert (status == "error") == (not all(math.isfinite(v) for v in point))
    if status == "ok":
        assert result.shape == (2,)
        assert np.isnan(result).all() or np.isfinite(result).all(), result


# Two rays from different origins through one point meet there with a gap of (almost) zero, whatever
# the directions' lengths; zero, NaN or parallel directions and bad min_angle are ValueErrors naming
# the argument (or saying "parallel"/"behind").
@examples(150)
@given(
    target=st.tuples(*[finite_floats(-1e3, 1e3)] * 3),
    o1=st.tuples(*[finite_floats(-1e3, 1e3)] * 3),
    o2=st.tuples(*[finite_floats(-1e3, 1e3)] * 3),
    scale1=mostly(st.floats(1e-3, 1e3), st.sampled_from([0.0, 1e-150, 1e150, math.nan, math.inf])),
    scale2=st.floats(1e-3, 1e3),
    min_angle=mostly(st.just(1e-4), st.sampled_from([0.0, math.nan, -1e-300, 2.0, math.inf])),
)
def test_intersect_rays_meet_at_the_common_point(target, o1, o2, scale1, scale2, min_angle):
    p, a, b = np.array(target), np.array(o1), np.array(o2)
    v1, v2 = (p - a) * scale1, (p - b) * scale2
    failing = []
    if not (0 <= min_angle <= math.pi / 2):
        failing.append("min_angle")
    if not np.isfinite(v1).all():
        failing.append("v1")
    status, result = outcome(lambda: sightline.intersect_rays(a, v1, b, v2, min_angle), *(failing or ["(none)"]),
                             "v1", "v2", "parallel", "behind", "baseline")
    if failing:
        assert status == "error", result
        return
    u1, u2 = (p - a), (p - b)
    n1, n2 = np.linalg.norm(u1), np.linalg.norm(u2)
    if n1 < 1e-3 or n2 < 1e-3 or scale1 == 0:
        return  # a ray of (nearly) zero length: an error or any of its points
    angle = math.acos(max(-1.0, min(1.0, float(u1 @ u2) / (n1 * n2))))
    if status == "error":
        assert angle < 1e-3 or angle > math.pi - 1e-3, f"{result} at angle {angle}"
        return
    point, gap = result
    if angle > 1e-2:
        np.testing.assert_allclose(point, p, atol=1e-6 * (1 + max(n1, n2)) / math.sin(angle))
        assert 0 <= gap <= 1e-6 * (1 + max(n1, n2)) / math.sin(angle)


# N rays through one point triangulate to it with a finite, symmetric, positive semi-definite
# covariance; fewer than two rays and length mismatches are ValueErrors naming the problem.
@examples(100)
@given(
    target=st.tuples(*[finite_floats(-1e3, 1e3)] * 3),
    origins=st.lists(st.tuples(*[finite_floats(-1e3, 1e3)] * 3), min_size=0, max_size=6),
    sigma=mostly(st.floats(1e-6, 1e-1), st.sampled_from([0.0, -1.0, math.nan, math.inf])),
)
def test_triangulate_finds_the_common_point(target, origins, sigma):
    p = np.array(target)
    o = np.array(origins, dtype=np.float64).reshape(-1, 3)
    d = p - o
    names = ["sigma_angle"] if not (sigma > 0 and math.isfinite(sigma)) else []
    status, result = outcome(lambda: sightline.triangulate(o, d, sigma), *(names or ["cannot locate", "directions"]))
    if names:
        assert status == "error"
        return
    if status == "error":
        return  # fewer than two rays, zero-length or (nearly) parallel ones: named in the message
    point, covariance = result
    assert np.isfinite(point).all() and np.isfinite(covariance).all(), result
    np.testing.assert_allclose(covariance, covariance.T, rtol=1e-9, atol=1e-30)
    assert np.linalg.eigvalsh(covariance).min() >= -1e-9 * max(1e-300, np.abs(covariance).max())
    spread = np.linalg.norm(d, axis=1)
    if spread.min() > 1:
        # the point is determined when the rays are far from parallel
        units = d / spread[:, None]
        if np.linalg.svd(units, compute_uv=False)[1] > 0.05:
            np.testing.assert_allclose(point, p, atol=1e-6 * (1 + spread.max()))
    with pytest.raises(ValueError, match="origins and directions"):
        sightline.triangulate(o, np.vstack([d, [[1.0, 0, 0]]]), sigma)


# ---------------------------------------------------------------------------------------------------
# Mapping: cluster, minimum_enclosing_circle, bounding_cylinders, path_crossing, Terrain, FeatureMap


def canonical(labels):
    """Labels renumbered 0, 1, ... in the order of each cluster's first point."""
    order = {}
    return np.array([order.setdefault(label, len(order)) for label in labels], dtype=np.int64)


@st.composite
def point_clouds(draw, max_size=25, extent=100.0):
    n = draw(st.integers(0, max_size))
    points = [tuple(draw(finite_floats(-extent, extent)) for _ in range(3)) for _ in range(n)]
    for _ in range(draw(st.integers(0, 3)) if n else 0):  # duplicates
        points.append(points[draw(st.integers(0, n - 1))])
    return np.array(points, dtype=np.float64).reshape(-1, 3)


# cluster gives scipy's fcluster partition (criterion "distance") for every linkage, numbered in
# order of first appearance, with the clusters under min_size dropped to -1; a negative or
# non-finite threshold, min_size < 1, an unknown linkage or NaN points name themselves.
@examples(150)
@given(
    points=point_clouds(),
    threshold=st.one_of(st.floats(0, 150), st.sampled_from([0.0, 5e-324, 1e300, -1.0, math.nan, math.inf])),
    linkage=st.sampled_from(["single", "complete", "average", "ward"]),
    min_size=st.one_of(st.integers(1, 4), st.sampled_from([0, -1, 2**31 - 1])),
)
def test_cluster_equals_scipy(points, threshold, linkage, min_size):
    from scipy.cluster import hierarchy
    from scipy.spatial.distance import pdist

    failing = []
    if not (threshold >= 0 and math.isfinite(threshold)):
        failing.append("threshold")
    if linkage not in ("single", "complete", "average"):
        failing.append("linkage")
    if min_size < 1:
        failing.append("min_size")
    # Single linkage's stated domain: coordinates within 1e15 thresholds of the origin.
    tiny = linkage == "single" and len(points) and np.abs(points).max() > 1e15 * threshold
    status, labels = outcome(lambda: sightline.cluster(points, threshold, linkage, min_size),
                             *(failing or ["threshold"]))
    if status == "error" and not failing:
        assert tiny, labels
        return
    assert (status == "error") == bool(failing), f"expected {failing}, got {labels!r}"
    if status == "error":
        return
    assert labels.dtype == np.int64 and labels.shape == (len(points),)
    if len(points) == 0:
        return
    if len(points) == 1:
        expected = np.zeros(1, np.int64)
    else:
        tree = hierarchy.linkage(pdist(points), method=linkage)
        # Skip cuts within rounding of a merge height: there the partition depends on the last bit.
        heights = tree[:, 2]
        assume(np.all(np.abs(heights - threshold) > 1e-9 * max(1.0, threshold)))
        expected = canonical(hierarchy.fcluster(tree, threshold, criterion="distance"))
    sizes = np.bincount(expected)
    kept = sizes[expected] >= min_size
    expected = np.where(kept, expected, -1)
    survivors = expected[kept]
    expected[kept] = canonical(survivors) if len(survivors) else survivors
    np.testing.assert_array_equal(labels, expected)


# The circle encloses every point, is no larger than OpenCV's (float32) circle beyond rounding, and
# has a point (two, or three) on its boundary; no points or NaN ones name points.
@examples(150)
@given(
    n=st.integers(0, 30),
    extent=st.sampled_from([1e-3, 1.0, 1e3, 1e6]),
    offset=st.tuples(finite_floats(-1e3, 1e3), finite_floats(-1e3, 1e3)),
    seed=st.integers(0, 2**32 - 1),
    shape=st.sampled_from(["uniform", "line", "duplicates", "circle"]),
    poison=st.sampled_from([None, math.nan, math.inf]),
)
def test_minimum_enclosing_circle_contains_every_point(n, extent, offset, seed, shape, poison):
    rng = np.random.default_rng(seed)
    if shape == "uniform":
        points = rng.uniform(-extent, extent, (n, 2))
    elif shape == "line":
        points = np.outer(rng.uniform(-extent, extent, n), [0.6, 0.8])
    elif shape == "duplicates":
        points = np.repeat(rng.uniform(-extent, extent, (min(n, 2), 2)), 15, axis=0)[:n]
    else:
        angles = rng.uniform(0, 2 * math.pi, n)
        points = extent * np.stack([np.cos(angles), np.sin(angles)], axis=1)
    points = points + np.array(offset)
    if poison is not None and n:
        points[rng.integers(0, n)] = [poison, 0.0]
    if n == 0 or poison is not None:
        with pytest.raises(ValueError, match="points"):
            sightline.minimum_enclosing_circle(points)
        return
    centre, radius = sightline.minimum_enclosing_circle(points)
    assert centre.shape == (2,) and np.isfinite(centre).all() and math.isfinite(radius) and radius >= 0
    scale = extent + np.abs(offset).max()
    distances = np.linalg.norm(points - centre, axis=1)
    assert distances.max() <= radius + 1e-12 * scale + 1e-12 * radius
    assert radius - distances.max() <= 1e-9 * scale  # some point on the boundary
    (cx, cy), cv_radius = cv2.minEnclosingCircle(points.astype(np.float32))
    # OpenCV works in float32 and pads its radius by up to 1e-4.
    assert radius <= cv_radius * (1 + 1e-5) + 1e-5 * scale
    assert abs(radius - cv_radius) <= 1e-4 * scale + 2e-4


# One cylinder per label >= 0 in label order: its count, its top (the most negative down) and the
# minimum enclosing circle of its points' (north, east); floors from a flat terrain at -altitude.
@examples(100)
@given(
    points=point_clouds(max_size=15, extent=1e3),
    label_values=st.lists(st.sampled_from([-1, -1, 0, 1, 2, 7, 2**31 - 1, -(2**31)]), min_size=25, max_size=25),
    altitude=st.one_of(st.none(), finite_floats(-100, 100)),
)
def test_bounding_cylinders(points, label_values, altitude):
    labels = np.array(label_values[:len(points)], dtype=np.int64)
    terrain = None if altitude is None else sightline.Terrain.flat(altitude, 1e4)
    cylinders = sightline.bounding_cylinders(points, labels, terrain)
    wanted = sorted(set(int(v) for v in labels if v >= 0))
    assert [c.label for c in cylinders] == wanted
    for c in cylinders:
        members = points[labels == c.label]
        assert c.count == len(members)
        assert c.top == members[:, 2].min()
        centre, radius = sightline.minimum_enclosing_circle(members[:, :2])
        np.testing.assert_allclose(c.centre, centre, atol=1e-9 * 1e3)
        assert abs(c.radius - radius) <= 1e-9 * 1e3
        if altitude is None:
            assert c.floor is None
        else:
            # Embree's float32 geometry: a few float ulps
            assert c.floor == pytest.approx(-altitude, abs=1e-6 * (1 + abs(altitude)))
    with pytest.raises(ValueError, match="labels"):
        sightline.bounding_cylinders(points, np.zeros(len(points) + 1, np.int64), terrain)
    with pytest.raises(TypeError, match="labels"):
        sightline.bounding_cylinders(points, np.zeros(len(points) + 1, np.float64) + 0.5, terrain)


@np.errstate(all="ignore")
def crossing_oracle(centre, radius, top, floor, a, b, margin):
    """(entry, exit) fractions of the segment a -> b inside the inflated cylinder, or None."""
    d = b - a
    lo, hi = 0.0, 1.0
    # Height range: top <= down <= floor.
    for bound, sign in ((top, 1.0), (floor, -1.0)):
        if bound is None:
            continue
        # sign * (a_z + t d_z - bound) >= 0
        c0, c1 = sign * (a[2] - bound), sign * d[2]
        if c1 == 0:
            if c0 < 0:
                return None
        elif c1 > 0:
            lo = max(lo, -c0 / c1)
        else:
            hi = min(hi, -c0 / c1)
    r = radius + margin
    p = a[:2] - centre
    q = d[:2]
    qa, qb, qc = q @ q, 2 * p @ q, p @ p - r * r
    if qa == 0:
        if qc > 0:
            return None
    else:
        disc = qb * qb - 4 * qa * qc
        if disc < 0:
            return None
        root = math.sqrt(disc)
        lo, hi = max(lo, (-qb - root) / (2 * qa)), min(hi, (-qb + root) / (2 * qa))
    return (lo, hi) if lo <= hi else None


# path_crossing agrees with the analytic crossing of the segment and the inflated cylinder (away from
# tangency); non-finite points and a negative or non-finite margin name themselves.
@examples(200)
@given(
    centre=st.tuples(finite_floats(-50, 50), finite_floats(-50, 50)),
    radius=st.floats(0, 30),
    top=finite_floats(-50, 0),
    depth=st.one_of(st.none(), st.floats(0, 60)),
    start=st.tuples(finite_floats(-100, 100), finite_floats(-100, 100), finite_floats(-80, 20)),
    end=st.tuples(finite_floats(-100, 100), finite_floats(-100, 100), finite_floats(-80, 20)),
    margin=mostly(st.floats(0, 10), st.sampled_from([-1.0, math.nan, math.inf, 1e300])),
    poison=mostly(st.none(), st.sampled_from([math.nan, math.inf, 1e300])),
)
def test_path_crossing_equals_the_oracle(centre, radius, top, depth, start, end, margin, poison):
    floor = None if depth is None else top + depth
    cylinder = sightline.Cylinder(centre, radius, top, floor)
    a, b = np.array(start), np.array(end)
    if poison is not None:
        b[1] = poison
    failing = []
    if not (0 <= margin <= 1e9):
        failing.append("margin")
    if poison is not None:
        failing += ["end", "from and to"]
    status, crossing = outcome(lambda: sightline.path_crossing(cylinder, a, b, margin), *(failing or ["(none)"]))
    assert (status == "error") == bool(failing), f"expected {failing}, got {crossing!r}"
    if status == "error":
        return
    expected = crossing_oracle(np.array(centre), radius, top, floor, a, b, margin)
    if crossing is not None:
        assert 0 <= crossing.entry <= crossing.exit <= 1
        assert crossing.distance == pytest.approx(crossing.entry * np.linalg.norm(b - a), rel=1e-9, abs=1e-9)
    if expected is not None and expected[1] - expected[0] > 1e-6:
        assert crossing is not None, expected
        assert crossing.entry == pytest.approx(expected[0], abs=1e-7)
        assert crossing.exit == pytest.approx(expected[1], abs=1e-7)
    elif expected is None:
        # no crossing, unless within rounding of a tangent or an end of the height range
        grown = crossing_oracle(np.array(centre), radius + 1e-6, top - 1e-6, None if floor is None else floor + 1e-6,
                                a, b, margin)
        assert crossing is None or grown is not None, crossing


# A flat terrain has its altitude everywhere within its extent and nothing beyond; a ray reaches it
# after (-altitude - origin_down) / direction_down direction lengths when it points at it and hits
# within the extent, inf otherwise; bad altitudes, extents, origins and directions name themselves.
@examples(150)
@given(
    altitude=mostly(finite_floats(-1e3, 1e3), st.sampled_from([math.nan, math.inf, 1e300, 1e9, -1e9 - 1])),
    half_extent=mostly(st.floats(1, 1e4), st.sampled_from([0.0, -1.0, 5e-324, math.nan, 1e300])),
    where=st.tuples(edge_floats(-2e4, 2e4), edge_floats(-2e4, 2e4)),
    origin=st.tuples(finite_floats(-2e4, 2e4), finite_floats(-2e4, 2e4), finite_floats(-2e3, 2e3)),
    direction=st.tuples(edge_floats(-10, 10), edge_floats(-10, 10), edge_floats(-10, 10)),
)
def test_flat_terrain_height_and_raycast(altitude, half_extent, where, origin, direction):
    failing = []
    if not (math.isfinite(altitude) and abs(altitude) <= 1e9):
        failing.append("altitude")
    if not (half_extent > 0 and half_extent <= 1e9):
        failing.append("half_extent")
    status, terrain = outcome(lambda: sightline.Terrain.flat(altitude, half_extent), *(failing or ["(none)"]))
    assert (status == "error") == bool(failing), f"expected {failing}, got {terrain!r}"
    if status == "error" or abs(altitude) > 1e8:
        return  # altitudes near 1e9: see the terrain_near_its_altitude_limit reproducer
    north, east = where
    good_where = all(math.isfinite(v) and abs(v) <= 1e9 for v in where)
    status, height = outcome(lambda: terrain.height_at(north, east), "north", "east", "position")
    assert (status == "error") == (not good_where), height
    if status == "ok":
        inside = abs(north) < half_extent * (1 - 1e-9) and abs(east) < half_extent * (1 - 1e-9)
        outside = abs(north) > half_extent * (1 + 1e-9) or abs(east) > half_extent * (1 + 1e-9)
        if inside:
            assert height == pytest.approx(altitude, abs=1e-6 * (1 + abs(altitude)))  # float32 geometry
        elif outside:
            assert height is None
    o, d = np.array(origin), np.array(direction)
    good_direction = np.isfinite(d).all() and np.abs(d).max() <= 1e9 and float(np.linalg.norm(d)) >= 1e-30
    # A direction whose squared length underflows (in float32, Embree's precision) may count as zero.
    tiny = np.isfinite(d).all() and 0 < float(np.linalg.norm(d)) < 1e-30
    status, t = outcome(lambda: terrain.raycast(o, d), "direction", "origin")
    assert (status == "error") == (not good_direction) or tiny, t
    if status == "error" or tiny:
        return
    assert isinstance(t, float) and (t == math.inf or t >= 0)
    ground = -altitude
    if d[2] != 0:
        with np.errstate(all="ignore"):
            expected = (ground - o[2]) / d[2]
            hit = o + expected * d
        if expected > 1e-6 and abs(d[2]) > 1e-3 and np.abs(hit[:2]).max() < half_extent * (1 - 1e-6):
            assert t == pytest.approx(expected, rel=1e-4, abs=1e-4), (t, expected)
        elif expected < -1e-6 or np.abs(hit[:2]).max() > half_extent * (1 + 1e-6):
            assert t == math.inf, (t, expected)
    elif abs(o[2] - ground) > 1e-6:
        assert t == math.inf


# FeatureMap behaves like a dict keyed by id: update replaces, erase says whether it removed,
# age_out drops the points last seen before now - max_age; ids at the edges of int are fine, beyond
# them a TypeError; NaN positions and times name themselves.
@examples(100)
@given(
    max_age=st.one_of(st.floats(1e-3, 100), st.sampled_from([0.0, -1.0, math.nan, math.inf, 5e-324, 1e300])),
    operations=st.lists(st.one_of(
        st.tuples(st.just("update"), st.sampled_from([0, 1, -1, 2**31 - 1, -(2**31), 7]),
                  st.tuples(*[edge_floats(-1e3, 1e3)] * 3), finite_floats(-1e3, 1e3)),
        st.tuples(st.just("erase"), st.sampled_from([0, 1, -1, 2**31 - 1, -(2**31), 7, 2**31])),
        st.tuples(st.just("age_out"), edge_floats(-1e3, 1e3)),
    ), max_size=12),
)
def test_feature_map_is_a_dict_by_id(max_age, operations):
    status, feature_map = outcome(lambda: sightline.FeatureMap(max_age), "max_age")
    assert (status == "error") == (not (max_age > 0)), feature_map
    if status == "error":
        return
    model = {}
    for op in operations:
        if op[0] == "update":
            _, ident, position, seen = op
            status, point = outcome(lambda: sightline.MapPoint(ident, position, None, seen), "position")
            assert (status == "error") == (not all(math.isfinite(v) for v in position))
            if status == "ok":
                feature_map.update(point)
                model[ident] = (position, seen)
        elif op[0] == "erase":
            status, removed = outcome(lambda: feature_map.erase(op[1]), "id")
            assert (status == "error") == (not is_int32(op[1]))
            if status == "ok":
                assert removed == (op[1] in model)
                model.pop(op[1], None)
        else:
            now = op[1]
            status, dropped = outcome(lambda: feature_map.age_out(now), "now")
            assert (status == "error") == (not math.isfinite(now))
            if status == "ok":
                old = [i for i, (_, seen) in model.items() if seen < now - max_age]
                assert dropped == len(old)
                for i in old:
                    del model[i]
        assert len(feature_map) == len(model)
        assert [p.id for p in feature_map.points()] == sorted(model)
        np.testing.assert_array_equal(feature_map.positions().reshape(-1, 3),
                                      np.array([model[i][0] for i in sorted(model)]).reshape(-1, 3))


# Point arguments of the wrong dtype (bool, object) are a TypeError, of the wrong shape (0-d, 1-d of
# the wrong length, 3-d, (N, 1, 2), (N, 5)) a ValueError, each naming the argument.
@examples(60)
@given(bad=wrong_arrays(good_dtype=np.float64, good_ndim=-1))
def test_point_arguments_reject_wrong_arrays(bad):
    camera, pose = sightline.Camera(100, 100, 32, 24, 64, 48), sightline.Pose()
    terrain = sightline.Terrain.flat(0.0, 100.0)
    calls = {
        "cluster: points": lambda: sightline.cluster(bad, 1.0),
        "minimum_enclosing_circle: points": lambda: sightline.minimum_enclosing_circle(bad),
        "bounding_cylinders: points": lambda: sightline.bounding_cylinders(bad, np.zeros(len(bad.reshape(-1)), np.int64)),
        "triangulate: origins": lambda: sightline.triangulate(bad, [[1.0, 0, 0], [0, 1.0, 0]]),
        "project: points": lambda: sightline.project(camera, pose, bad),
        "pixel_to_ray: pixels": lambda: sightline.pixel_to_ray(camera, pose, bad),
        "Terrain.raycast: origins": lambda: terrain.raycast(bad, [0.0, 0.0, 1.0]),
        "Terrain.heights_at: north_east": lambda: terrain.heights_at(bad),
    }
    for name, call in calls.items():
        if name == "pixel_to_ray: pixels" and points_like(bad):
            continue  # OpenCV's (N, 1, 2) points are pixels (the conventions, README)
        status, error = outcome(call, name)
        assert status == "error", f"{name} accepted {bad.dtype} {bad.shape}: {error!r}"
        if bad.dtype in (np.bool_, object):
            assert isinstance(error, TypeError), f"{name}: {error!r}"


# ---------------------------------------------------------------------------------------------------
# Guidance: VehicleModel.step


# step either names a bad dt, or returns a finite state whose airspeed moved toward the clamped
# command, whose climb rate and course rate respect the limits, and which two half steps reproduce.
@examples(150)
@given(
    state=st.tuples(finite_floats(-1e4, 1e4), finite_floats(-1e4, 1e4), finite_floats(-1e3, 1e3),
                    finite_floats(-10, 10), st.floats(8, 25)),
    command=st.tuples(finite_floats(-10, 10), finite_floats(-1e3, 1e3), st.floats(1e-3, 100)),
    dt=st.one_of(st.floats(1e-4, 2.0), st.sampled_from([0.0, -1.0, 5e-324, math.nan, math.inf, 3600.0, 3600.5, 1e300])),
    wind=st.tuples(st.floats(-5, 5), st.floats(-5, 5)),
    max_bank=st.floats(0.1, 1.4),
)
def test_vehicle_model_step(state, command, dt, wind, max_bank):
    model = sightline.VehicleModel(wind=wind, max_bank=max_bank)
    s = sightline.VehicleState(*state)
    c = sightline.VehicleCommand(*command)
    status, after = outcome(lambda: model.step(s, c, dt), "dt")
    assert (status == "error") == (not (0 < dt <= 3600)), after
    if status == "error":
        return
    fields = ("north", "east", "altitude", "course", "airspeed", "heading", "ground_speed", "roll", "pitch",
              "course_rate", "climb_rate")
    values = [getattr(after, f) for f in fields]
    assert all(math.isfinite(v) for v in values), dict(zip(fields, values))
    target = min(max(command[2], model.min_airspeed), model.max_airspeed)
    lo, hi = min(state[4], target), max(state[4], target)
    assert lo - 1e-9 <= after.airspeed <= hi + 1e-9
    assert abs(after.climb_rate) <= model.max_climb_rate + 1e-9
    assert abs(after.roll) <= max_bank + 1e-9
    if dt <= 1.0 and dt >= 1e-3 and round(dt / 0.05, 9) == int(round(dt / 0.05, 9)) and int(round(dt / 0.05)) % 2 == 0:
        half = model.step(model.step(s, c, dt / 2), c, dt / 2)
        for f in ("north", "east", "altitude", "course", "airspeed"):
            assert getattr(half, f) == pytest.approx(getattr(after, f), rel=1e-9, abs=1e-9), f


# ---------------------------------------------------------------------------------------------------
# Reproducers of crashes and wrong results found by the properties above: each runs in its own
# interpreter and asserts the documented behaviour; strict xfails until the library is fixed, then
# plain regression tests (FIXED lists those).

CRASHES_AND_GARBAGE = {
    # Known (issue 10, being fixed): the suppression grid overflows.
    "select_features_min_distance_int_max": (
        "segfault: select_features(response, min_distance=2**31-1) (suppression grid overflow)",
        """
        response = sightline.harris(np.random.default_rng(0).integers(0, 256, (40, 40), dtype=np.uint8))
        picks = sightline.select_features(response, min_distance=2**31 - 1)
        assert len(picks) <= 1
        """,
        60,
    ),
    "tracker_min_distance_int_max": (
        "segfault: Tracker(min_distance=2**31-1).update(frame) (the same suppression grid overflow)",
        """
        frame = np.random.default_rng(0).integers(0, 256, (40, 40), dtype=np.uint8)
        tracker = sightline.Tracker(min_distance=2**31 - 1, margin=0)
        assert len(tracker.update(frame)) <= 1
        """,
        60,
    ),
    "select_features_max_features_int_max": (
        "MemoryError (std::bad_alloc): select_features(response, max_features=2**31-1) reserves max_features "
        "picks up front; 'at most this many' should cost what is found",
        """
        response = sightline.harris(np.random.default_rng(0).integers(0, 256, (40, 40), dtype=np.uint8))
        picks = sightline.select_features(response, max_features=2**31 - 1)
        assert picks.shape[1] == 3
        """,
        60,
    ),
    "tracker_target_count_int_max": (
        "MemoryError (std::bad_alloc): Tracker(target_count=2**31-1).update(frame) (the top-up asks "
        "select_features for 2**31-1 features)",
        """
        frame = np.random.default_rng(0).integers(0, 256, (40, 40), dtype=np.uint8)
        tracker = sightline.Tracker(target_count=2**31 - 1)
        assert len(tracker.update(frame)) >= 0
        """,
        60,
    ),
    "cluster_complete_huge_coordinates": (
        "abort ('double free or corruption'): cluster([[0,0,0],[1e200,0,0]], 1, 'complete'): a squared "
        "distance overflows to inf (any coordinate above ~1e154) and corrupts the heap",
        """
        try:
            sightline.cluster([[0, 0, 0], [1e200, 0, 0]], 1.0, "complete")
        except ValueError as e:
            assert "point 1" in str(e) and "1e9" in str(e), e
        else:
            raise AssertionError("accepted a point beyond the mapping domain")
        """,
        60,
    ),
    "cluster_average_huge_coordinates": (
        "abort ('double free or corruption'): cluster([[0,0,0],[1e300,0,0]], 1, 'average')",
        """
        try:
            sightline.cluster([[0, 0, 0], [1e300, 0, 0]], 1.0, "average")
        except ValueError as e:
            assert "point 1" in str(e) and "1e9" in str(e), e
        else:
            raise AssertionError("accepted a point beyond the mapping domain")
        """,
        60,
    ),
    "pixel_to_ray_huge_pixel": (
        "garbage: pixel_to_ray(camera, pose, [1e300, 1e300]) returns the direction (0, 0, 0) (NaN with "
        "distortion) instead of a unit vector or a ValueError naming pixels",
        """
        camera = sightline.Camera(500, 500, 32, 24, 64, 48)
        for d in ([], [0.1, 0.01, 0, 0]):
            camera.distortion = d
            try:
                _, direction = sightline.pixel_to_ray(camera, sightline.Pose(), [1e300, 1e300])
            except ValueError as e:
                assert "pixel" in str(e) and "1e9" in str(e), e
            else:
                assert np.isfinite(direction).all() and abs(np.linalg.norm(direction) - 1) < 1e-9, direction
        """,
        60,
    ),
    "intersect_rays_long_directions": (
        "wrong error: intersect_rays((0,0,0), (1e300,0,0), (0,1,0), (1e300,-1e300,0)) says the point lies "
        "behind a ray's origin; the rays meet at (1, 0, 0) in front of both (the norm overflows)",
        """
        point, gap = sightline.intersect_rays([0, 0, 0], [1e300, 0, 0], [0, 1, 0], [1e300, -1e300, 0])
        assert np.allclose(point, [1, 0, 0]) and gap < 1e-9
        """,
        60,
    ),
    "triangulate_extreme_sigma": (
        "garbage: triangulate(origins, directions, sigma_angle=5e-324 or 1e300) returns a NaN covariance "
        "for a valid positive finite sigma_angle",
        """
        for sigma in (5e-324, 1e300):
            try:
                sightline.triangulate([[0, 0, 0], [0, 1, 0]], [[1, 0, 0], [1, -1, 0]], sigma)
            except ValueError as e:
                assert "sigma_angle" in str(e), e
            else:
                raise AssertionError(f"sigma_angle {sigma} accepted")
        point, covariance = sightline.triangulate([[0, 0, 0], [0, 1, 0]], [[1, 0, 0], [1, -1, 0]], 1e-12)
        assert np.isfinite(covariance).all()
        """,
        60,
    ),
    "minimum_enclosing_circle_huge_coordinates": (
        "garbage: minimum_enclosing_circle([[1e300, 0], [-1e300, 0], [0, 1e300]]) gives radius inf; the "
        "circle is centre (0, 0), radius 1e300",
        """
        try:
            sightline.minimum_enclosing_circle([[1e300, 0], [-1e300, 0], [0, 1e300]])
        except ValueError as e:
            assert "1e9" in str(e), e
        else:
            raise AssertionError("accepted points beyond the mapping domain")
        centre, radius = sightline.minimum_enclosing_circle([[1e9, 0], [-1e9, 0], [0, 1e9]])
        assert np.allclose(centre, [0, 0], atol=1) and np.isclose(radius, 1e9), (centre, radius)
        """,
        60,
    ),
    "terrain_near_its_altitude_limit": (
        "wrong error: Terrain.flat(1e9 - 1) is accepted, but its height_at(0, 0), heights_at and "
        "lowest_ground raise 'ray 0's origin is not finite or lies beyond +-1e9 m' (the library's own "
        "probe ray starts above the limit); bounding_cylinders over it fails the same way",
        """
        terrain = sightline.Terrain.flat(1e9 - 1)
        assert abs(terrain.height_at(0.0, 0.0) - (1e9 - 1)) < 1e3
        assert abs(terrain.heights_at([[0.0, 0.0]])[0] - (1e9 - 1)) < 1e3
        assert abs(terrain.lowest_ground([0.0, 0.0], 1.0) + (1e9 - 1)) < 1e3
        """,
        60,
    ),
    "pixel_to_ray_nan_inside_the_image": (
        "garbage: pixel_to_ray(Camera(50, 50, 0, 57, 1, 115, [0]*7 + [0.03125]), Pose(), [0, 0]) returns a NaN "
        "direction for a pixel of the image with a monotonic lens (cv2.undistortPoints gives y = -1.309)",
        """
        camera = sightline.Camera(50, 50, 0, 57, 1, 115, [0, 0, 0, 0, 0, 0, 0, 0.03125])
        try:
            _, direction = sightline.pixel_to_ray(camera, sightline.Pose(), [0, 0])
        except ValueError as e:
            assert "cannot be undistorted" in str(e), e  # OpenCV's iteration diverges there: said so
        else:
            assert np.isfinite(direction).all(), direction
        """,
        60,
    ),
    "tracker_huge_k": (
        "wrong error: Tracker(k=1e300) is accepted (harris takes any finite k), but its first update(frame) "
        "raises 'Tracker.update: response contains NaN or infinite values (-inf at x=0, y=0)', naming an "
        "internal response rather than k",
        """
        frame = np.random.default_rng(0).integers(0, 256, (40, 40), dtype=np.uint8)
        try:
            tracker = sightline.Tracker(k=1e300)
        except ValueError as e:
            assert "k" in str(e)
        else:
            assert len(tracker.update(frame)) >= 0
        """,
        60,
    ),
    "bounding_cylinders_huge_coordinates": (
        "garbage: bounding_cylinders([[1e300,0,0],[-1e300,0,1e300]], [0, 0]) returns a Cylinder of radius "
        "inf (which Cylinder() itself rejects); with a terrain the error names Terrain.lowest_ground, not "
        "bounding_cylinders' points",
        """
        points, labels = [[1e300, 0, 0], [-1e300, 0, 1e300]], [0, 0]
        try:
            cylinders = sightline.bounding_cylinders(points, labels)
        except ValueError as e:
            assert "bounding_cylinders" in str(e) and "point" in str(e), e
        else:
            assert np.isfinite(cylinders[0].radius), cylinders
        try:
            sightline.bounding_cylinders(points, labels, sightline.Terrain.flat(0))
        except ValueError as e:
            assert "bounding_cylinders" in str(e), e
        """,
        60,
    ),
}


FIXED = {
    "select_features_min_distance_int_max", "tracker_min_distance_int_max", "select_features_max_features_int_max",
    "tracker_target_count_int_max", "cluster_complete_huge_coordinates", "cluster_average_huge_coordinates",
    "pixel_to_ray_huge_pixel", "intersect_rays_long_directions", "triangulate_extreme_sigma",
    "minimum_enclosing_circle_huge_coordinates", "terrain_near_its_altitude_limit", "pixel_to_ray_nan_inside_the_image",
    "bounding_cylinders_huge_coordinates", "tracker_huge_k",
}


@pytest.fixture(scope="module")
def reproducers():
    """Every reproducer's interpreter, all started at once (they take a second each to import)."""
    processes = {name: isolated(code) for name, (_, code, _) in CRASHES_AND_GARBAGE.items()}
    yield processes
    for process in processes.values():
        if process.poll() is None:
            process.kill()
            process.communicate()


# Each reproducer is a strict xfail with its reason: it turns XPASS (and fails) once the library
# handles the input, so that the maintainer flips it into a plain property.
@pytest.mark.parametrize("name", [
    pytest.param(name, marks=[] if name in FIXED else pytest.mark.xfail(strict=True, reason=reason))
    for name, (reason, _, _) in sorted(CRASHES_AND_GARBAGE.items())
])
def test_reproducer(name, reproducers):
    assert_isolated_ok(reproducers[name], timeout=CRASHES_AND_GARBAGE[name][2])


# The correlation window test near INT_MAX (once a segfault, fixed in ac1b35b) stays covered here
# in a subprocess too, so that a regression cannot take the suite down.
def test_correlation_surface_near_int_max_does_not_crash():
    assert_isolated_ok(isolated("""
    a = np.zeros((40, 40), np.uint8)
    for x, y in ((2**31 - 1, 60), (20, 2**31 - 1), (-2**31, 20)):
        try:
            sightline.correlation_surface(a, a, x, y)
        except ValueError as e:
            assert "does not fit" in str(e)
        else:
            raise AssertionError("accepted")
    for predicted in ((2**31 - 1, 20), (20, 2**31 - 1)):
        try:
            sightline.correlation_surface(a, a, 20, 20, predicted=predicted)
        except ValueError as e:
            assert "does not fit" in str(e)
        else:
            raise AssertionError("accepted")
    """))


# A target count far beyond what a frame holds (the top-up once quadratic in it) finishes in seconds.
def test_tracker_with_a_huge_target_count_finishes():
    assert_isolated_ok(isolated("""
    frame = np.random.default_rng(1).integers(0, 256, (240, 320), dtype=np.uint8)
    tracker = sightline.Tracker(target_count=10**6, min_distance=1, margin=0, min_relative_strength=0)
    first = len(tracker.update(frame))
    assert first > 1000
    assert len(tracker.update(np.roll(frame, 1, axis=1))) >= first // 2
    """), timeout=30)
