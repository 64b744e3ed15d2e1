"""Feature selection, correlation surfaces, track() and Tracker: exact scores on every backend,
sub-pixel accuracy on known shifts, statuses, frames viewed in place, errors naming the argument."""

import collections
import concurrent.futures
import math
import subprocess
import sys
import tracemalloc

import numpy as np
import pytest

import sightline
from sightline_testing import SEED, assert_same_bits, random_image

STATUS_NAMES = [
    "tracked",
    "out_of_image",
    "peak_on_border",
    "low_score",
    "not_a_maximum",
    "subpixel_jump",
    "bad_fit",
    "invalid_input",
    "ambiguous",
    "inconsistent",
]


def other_runs():
    """(label, backend, simd target) for every backend and SIMD target besides the scalar reference."""
    runs = [(backend, backend, None) for backend in sightline.backends() if backend not in ("scalar", "simd")]
    runs += [(f"simd/{target}", "simd", target) for target in sightline.simd_targets()]
    return runs


def force_target(target):
    if target is not None:
        sightline.set_simd_target(target)


def smooth_pair(rng, height, width, dx=0.0, dy=0.0, sigma=2.0):
    """A smooth random texture and the same texture moved by (dx, dy) pixels, both uint8.

    Gaussian-filtered noise, shifted exactly by a phase ramp in the Fourier domain (so it is
    periodic, and the shift is band-limited), quantised on a common scale."""
    noise = rng.normal(size=(height, width))
    ky = np.fft.fftfreq(height)[:, None]
    kx = np.fft.fftfreq(width)[None, :]
    spectrum = np.fft.fft2(noise) * np.exp(-2.0 * (np.pi * sigma) ** 2 * (kx**2 + ky**2))
    first = np.fft.ifft2(spectrum).real
    second = np.fft.ifft2(spectrum * np.exp(-2j * np.pi * (kx * dx + ky * dy))).real
    low, high = first.min(), first.max()

    def quantised(f):
        scaled = np.clip(np.rint(20 + (f - low) / (high - low) * 215), 0, 255)
        return np.ascontiguousarray(scaled.astype(np.uint8))

    return quantised(first), quantised(second)


def reference_surface(prev, curr, x, y, template_size, search_radius, px=None, py=None):
    """Eq. 3 in numpy: exact integer sums (int64), the division in float64, rounded to float32."""
    px, py = (x, y) if px is None else (px, py)
    h, s = template_size // 2, search_radius
    t = prev[y - h : y + h + 1, x - h : x + h + 1].astype(np.int64)
    area = curr[py - s - h : py + s + h + 1, px - s - h : px + s + h + 1].astype(np.int64)
    windows = np.lib.stride_tricks.sliding_window_view(area, (template_size, template_size))
    tw = np.einsum("ij,abij->ab", t, windows)
    ww = np.einsum("abij,abij->ab", windows, windows)
    den = (t * t).sum() + ww
    with np.errstate(invalid="ignore", divide="ignore"):
        score = (2 * tw).astype(np.float64) / den.astype(np.float64)
    return np.where(den == 0, 0.0, score).astype(np.float32)


def features_of(img, **kwargs):
    return sightline.select_features(sightline.harris(img), **kwargs)


# ---- select_features -------------------------------------------------------------------------------


def test_select_features_are_spread_out_local_maxima_strongest_first(rng):
    img, _ = smooth_pair(rng, 240, 320)
    response = sightline.harris(img)
    for min_distance in (1, 8, 20):
        f = sightline.select_features(response, min_distance=min_distance)
        assert f.dtype == np.float64 and f.ndim == 2 and f.shape[1] == 3 and 10 <= len(f) <= 200
        x, y, strength = f[:, 0].astype(int), f[:, 1].astype(int), f[:, 2]
        assert np.array_equal(f[:, 0], x) and np.array_equal(f[:, 1], y), "positions are whole pixels"
        assert np.all(strength[:-1] >= strength[1:]), "strongest first"
        assert np.array_equal(strength, response[y, x].astype(np.float64)), "strength is the response"
        assert x.min() >= 13 and y.min() >= 13, "default margin 13"
        assert x.max() < 320 - 13 and y.max() < 240 - 13, "default margin 13"
        chebyshev = np.maximum(abs(x[:, None] - x[None, :]), abs(y[:, None] - y[None, :]))
        np.fill_diagonal(chebyshev, np.iinfo(chebyshev.dtype).max)
        assert chebyshev.min() > min_distance, f"two picks within {min_distance} px"
        for xi, yi in zip(x, y):
            assert response[yi, xi] >= response[yi - 1 : yi + 2, xi - 1 : xi + 2].max(), "not a 3x3 maximum"
        interior = response[13:-13, 13:-13].max()
        assert strength.min() >= 0.01 * interior, "min_relative_strength"


def reference_features(
    response,
    max_features=200,
    min_distance=8,
    min_strength=0.0,
    min_relative_strength=0.01,
    roi=None,
    margin=13,
):
    """The selection in numpy: 3x3 maxima (earlier neighbours strictly weaker, later ones no
    stronger), thresholds in float64, strongest first (ties by row, column), greedy suppression."""
    height, width = response.shape
    rx, ry, rw, rh = roi or (0, 0, width, height)
    x0, y0 = max(rx, margin), max(ry, margin)
    x1, y1 = min(rx + rw, width - margin), min(ry + rh, height - margin)
    if x0 >= x1 or y0 >= y1 or max_features == 0:
        return np.zeros((0, 3))
    v = response.astype(np.float64)
    threshold = max(min_strength, min_relative_strength * float(v[y0:y1, x0:x1].max()), 0.0)
    padded = np.pad(v, 1, constant_values=-np.inf)

    def neighbour(dy, dx):
        return padded[1 + dy : 1 + dy + height, 1 + dx : 1 + dx + width]

    chosen = (v > 0) & (v >= threshold)
    for dy, dx in [(-1, -1), (-1, 0), (-1, 1), (0, -1)]:
        chosen &= neighbour(dy, dx) < v
    for dy, dx in [(0, 1), (1, -1), (1, 0), (1, 1)]:
        chosen &= neighbour(dy, dx) <= v
    inside = np.zeros_like(chosen)
    inside[y0:y1, x0:x1] = True
    ys, xs = np.nonzero(chosen & inside)
    strengths = v[ys, xs]
    picked = []
    for i in np.lexsort((xs, ys, -strengths)):
        if picked:
            p = np.array(picked)
            if np.maximum(abs(p[:, 0] - xs[i]), abs(p[:, 1] - ys[i])).min() <= min_distance:
                continue
        picked.append((xs[i], ys[i], strengths[i]))
        if len(picked) == max_features:
            break
    return np.array(picked, np.float64).reshape(-1, 3)


SELECTION_OPTIONS = [
    {},
    {"min_distance": 1, "max_features": 5000},
    {"min_distance": 3, "max_features": 1000, "min_relative_strength": 0.0},
    {"max_features": 7, "min_distance": 4},
    {"max_features": 0},
    {"min_strength": 1e-3, "max_features": 1000},
    {"margin": 0, "max_features": 1000, "min_distance": 2},
    {"margin": 40},
    {"roi": (70, 50, 120, 90), "max_features": 1000, "min_distance": 4},
    {"roi": (0, 0, 40, 40)},
    {"roi": (200, 150, 60, 50), "margin": 0, "min_distance": 2},
    {"min_relative_strength": 1.0},
]


@pytest.mark.parametrize(
    "options", SELECTION_OPTIONS, ids=lambda o: ",".join(f"{k}={v}" for k, v in o.items()) or "defaults"
)
def test_select_features_equal_the_reference_selection(options, rng):
    img, _ = smooth_pair(rng, 200, 260)
    response = sightline.harris(img)
    response[::37, ::41] = response.max()  # ties between equal maxima
    f = sightline.select_features(response, **options)
    expected = reference_features(response, **options)
    assert f.dtype == np.float64 and f.shape == expected.shape, (f.shape, expected.shape)
    assert np.array_equal(f, expected)
    if "roi" in options:
        x0, y0, w, h = options["roi"]
        assert np.all((f[:, 0] >= x0) & (f[:, 0] < x0 + w) & (f[:, 1] >= y0) & (f[:, 1] < y0 + h))
    if options.get("margin") == 0 and "roi" not in options:
        assert (f[:, :2].min() < 13) or (f[:, 0].max() >= 260 - 13) or (f[:, 1].max() >= 200 - 13)


def test_select_features_of_nothing():
    assert sightline.select_features(np.zeros((50, 60), np.float32)).shape == (0, 3)
    assert sightline.select_features(-np.ones((50, 60), np.float32)).shape == (0, 3)
    assert sightline.select_features(np.ones((20, 20), np.float32), margin=10).shape == (0, 3)


def test_select_features_epipole_weighting(rng):
    img, _ = smooth_pair(rng, 200, 260)
    response = sightline.harris(img)
    epipole = (130.0, 100.0)
    plain = sightline.select_features(response, max_features=60)
    assert np.array_equal(sightline.select_features(response, max_features=60, epipole=epipole), plain)
    for weight in (0.5, 1.0):
        f = sightline.select_features(response, max_features=60, epipole=epipole, epipole_weight=weight)
        x, y = f[:, 0].astype(int), f[:, 1].astype(int)
        d = np.hypot(x - epipole[0], y - epipole[1])
        d_max = max(math.hypot(cx - epipole[0], cy - epipole[1]) for cx in (0, 259) for cy in (0, 199))
        expected = response[y, x].astype(np.float64) * ((1 - weight) + weight * d / d_max)
        np.testing.assert_allclose(f[:, 2], expected, rtol=1e-6)
        assert np.all(f[:-1, 2] >= f[1:, 2])
    far = sightline.select_features(response, max_features=60, epipole=epipole, epipole_weight=1.0)
    distance = lambda f: np.hypot(f[:, 0] - epipole[0], f[:, 1] - epipole[1]).mean()  # noqa: E731
    assert distance(far) > distance(plain) + 5, "weighting favours features away from the epipole"


def test_select_features_views_equal_copies(rng):
    img, _ = smooth_pair(rng, 160, 200)
    response = sightline.harris(img)
    big = np.zeros((200, 260), np.float32)
    big[20:180, 30:230] = response
    view = big[20:180, 30:230]
    assert not view.flags.c_contiguous
    assert np.array_equal(sightline.select_features(view), sightline.select_features(response))
    # A layout no row view describes is copied once (the conventions, README), with the same picks.
    strided = np.ascontiguousarray(np.repeat(response, 2, axis=1))[:, ::2]
    assert np.array_equal(sightline.select_features(strided), sightline.select_features(response))


# ---- correlation surfaces --------------------------------------------------------------------------


def random_queries(rng, shape, template_size, search_radius, count):
    h, reach = template_size // 2, template_size // 2 + search_radius
    height, width = shape
    templates = np.stack([rng.integers(h, width - h, count), rng.integers(h, height - h, count)], axis=1)
    searches = np.stack(
        [rng.integers(reach, width - reach, count), rng.integers(reach, height - reach, count)], axis=1
    )
    return templates, searches


@pytest.mark.parametrize("template_size,search_radius", [(3, 1), (5, 4), (11, 8), (15, 3), (31, 32)])
def test_surfaces_are_the_same_bits_on_every_backend_and_equal_eq_3(template_size, search_radius, rng):
    reach = template_size // 2 + search_radius
    shape = (2 * reach + 1 + int(rng.integers(0, 40)), 100 + int(rng.integers(0, 37)))
    frames = {
        "random": (random_image(rng, *shape), random_image(rng, *shape)),
        "smooth": smooth_pair(rng, *shape, dx=1.3, dy=-0.7),
        "zeros and 255": (np.zeros(shape, np.uint8), np.full(shape, 255, np.uint8)),
        "zeros": (np.zeros(shape, np.uint8), np.zeros(shape, np.uint8)),
    }
    for name, (prev, curr) in frames.items():
        templates, searches = random_queries(rng, shape, template_size, search_radius, 13)
        args = dict(template_size=template_size, search_radius=search_radius)
        reference = sightline.correlation_surfaces(prev, curr, templates, searches, backend="scalar", **args)
        side = 2 * search_radius + 1
        assert reference.shape == (13, side, side) and reference.dtype == np.float32
        for i, ((x, y), (px, py)) in enumerate(zip(templates, searches)):
            expected = reference_surface(prev, curr, x, y, template_size, search_radius, px, py)
            what = f"{name} w={template_size} s={search_radius} feature {i} vs numpy"
            assert_same_bits(reference[i], expected, what)
        for label, backend, target in other_runs():
            force_target(target)
            result = sightline.correlation_surfaces(prev, curr, templates, searches, backend=backend, **args)
            what = f"{label} {name} w={template_size} s={search_radius} (y = feature * {side} + dy + s)"
            assert_same_bits(result.reshape(13 * side, side), reference.reshape(13 * side, side), what)
        sightline.set_simd_target("auto")
        if name == "zeros":
            assert not reference.any(), "two black windows score 0"


def test_one_score_by_the_formula(rng):
    prev, curr = random_image(rng, 60, 70), random_image(rng, 60, 70)
    x, y, dx, dy = 30, 25, 3, -2
    surface = sightline.correlation_surface(prev, curr, x, y)
    t = prev[y - 5 : y + 6, x - 5 : x + 6].astype(np.float64)
    w = curr[y + dy - 5 : y + dy + 6, x + dx - 5 : x + dx + 6].astype(np.float64)
    expected = np.float32(2 * (t * w).sum() / ((t * t).sum() + (w * w).sum()))
    actual = surface[dy + 8, dx + 8]
    assert actual.view(np.uint32) == expected.view(np.uint32), (actual, expected)


def test_peak_is_at_the_true_integer_shift(rng):
    prev = random_image(rng, 90, 110)
    for dx, dy in [(0, 0), (3, -2), (-8, 8), (5, 7), (-1, -6)]:
        curr = np.roll(prev, (dy, dx), axis=(0, 1))
        for backend in sightline.backends():
            surface = sightline.correlation_surface(prev, curr, 50, 40, backend=backend)
            assert surface.shape == (17, 17) and surface.dtype == np.float32
            peak = np.unravel_index(np.argmax(surface), surface.shape)
            assert peak == (dy + 8, dx + 8), f"{backend}: peak {peak} for shift ({dx}, {dy})"
            assert surface[dy + 8, dx + 8] == 1.0
            assert np.count_nonzero(surface == 1.0) == 1


def test_self_correlation_is_one_at_the_centre(rng):
    img = random_image(rng, 70, 80)
    smooth, _ = smooth_pair(rng, 70, 80)
    for frame in (img, smooth):
        for template_size, search_radius in [(3, 1), (11, 8), (21, 5)]:
            s = search_radius
            surface = sightline.correlation_surface(frame, frame, 40, 35, template_size, search_radius)
            assert surface.shape == (2 * s + 1, 2 * s + 1)
            assert surface[s, s] == 1.0
            assert surface.max() == 1.0 and np.all(surface >= 0)


def test_predicted_moves_the_search_and_batches_equal_single_calls(rng):
    prev, curr = random_image(rng, 80, 90), random_image(rng, 80, 90)
    surface = sightline.correlation_surface(prev, curr, 30, 40, 7, 5, predicted=(50, 35))
    assert_same_bits(surface, reference_surface(prev, curr, 30, 40, 7, 5, 50, 35), "predicted")
    templates, searches = random_queries(rng, prev.shape, 7, 5, 9)
    batch = sightline.correlation_surfaces(prev, curr, templates.tolist(), searches.astype(np.int32), 7, 5)
    for i, ((x, y), (px, py)) in enumerate(zip(templates, searches)):
        single = sightline.correlation_surface(prev, curr, int(x), int(y), 7, 5, predicted=(px, py))
        assert_same_bits(batch[i], single, f"feature {i}")
    assert sightline.correlation_surface(prev, curr, np.int64(30), np.int32(40)).shape == (17, 17)
    for empty in ([], np.zeros((0, 2), np.int64)):
        assert sightline.correlation_surfaces(prev, curr, empty, empty, search_radius=3).shape == (0, 7, 7)


# ---- track() ----------------------------------------------------------------------------------------


@pytest.mark.parametrize("subpixel,median_limit", [("refined", 0.1), ("biquadratic", 0.2)])
def test_track_recovers_known_subpixel_shifts(subpixel, median_limit, rng):
    errors, tracked, total, medians = [], 0, 0, []
    for _ in range(3):
        dx, dy = rng.uniform(-3.5, 3.5, 2)
        prev, curr = smooth_pair(rng, 240, 320, dx, dy)
        points = features_of(prev)[:, :2]
        result = sightline.track(prev, curr, points, subpixel=subpixel)
        total += len(points)
        tracked += int(result.ok.sum())
        e = np.hypot(*(result.points[result.ok] - points[result.ok] - (dx, dy)).T)
        errors.append(e)
        medians.append(float(np.median(e)))
    errors = np.concatenate(errors)
    summary = (
        f"{subpixel}: median {np.median(errors):.4f} px, p95 {np.percentile(errors, 95):.4f}, "
        f"tracked {tracked}/{total} (seed base {SEED})"
    )
    assert np.median(errors) < median_limit, summary
    assert np.percentile(errors, 95) < 2 * median_limit, summary
    assert tracked >= 0.9 * total, summary


# Photographs that Debian packages ship, several kinds of texture: a portrait (python3-matplotlib), and
# scikit-image's data (python3-skimage): faces, a street scene, a cat, and brick, grass and gravel.
SKIMAGE_DATA = "/usr/lib/python3/dist-packages/skimage/data/"
PHOTOGRAPHS = {
    "grace_hopper": "/usr/share/matplotlib/mpl-data/sample_data/grace_hopper.jpg",
    "astronaut": SKIMAGE_DATA + "astronaut.png",
    "camera": SKIMAGE_DATA + "camera.png",
    "coffee": SKIMAGE_DATA + "coffee.png",
    "chelsea": SKIMAGE_DATA + "chelsea.png",
    "brick": SKIMAGE_DATA + "brick.png",
    "grass": SKIMAGE_DATA + "grass.png",
    "gravel": SKIMAGE_DATA + "gravel.png",
}


def photograph(name):
    import os

    cv2 = pytest.importorskip("cv2")
    path = PHOTOGRAPHS[name]
    if name != "grace_hopper" and not os.path.exists(path):
        pytest.skip(f"{path} missing: install python3-skimage (scripts/setup.sh does)")
    img = cv2.imread(path, cv2.IMREAD_GRAYSCALE)
    assert img is not None, path
    return img.astype(np.float64)


def band_limited_shift(img, dx, dy):
    """img(x - dx, y - dy) for the band-limited image through these samples: a phase ramp on the
    even (mirrored) extension, so the edges do not wrap around; rounded to 8 bits."""
    h, w = img.shape
    big = np.pad(img, ((0, h), (0, w)), mode="symmetric")
    fy, fx = np.fft.fftfreq(2 * h)[:, None], np.fft.fftfreq(2 * w)[None, :]
    out = np.fft.ifft2(np.fft.fft2(big) * np.exp(-2j * np.pi * (fx * dx + fy * dy))).real[:h, :w]
    return np.ascontiguousarray(np.clip(np.rint(out), 0, 255).astype(np.uint8))


def error_summary(errors, kept, total):
    e = np.asarray(errors)
    return {"median": float(np.median(e)), "p95": float(np.percentile(e, 95)), "wrong": float(np.mean(e > 0.5)),
            "kept": kept / total}


@pytest.mark.parametrize("name", list(PHOTOGRAPHS))
def test_refined_tracking_of_photographs_beats_opencvs_pyramidal_lucas_kanade(name):
    """As a new user would try it: Harris features of a photograph, known band-limited sub-pixel shifts,
    track() with its defaults against calcOpticalFlowPyrLK (11 x 11, 3 levels, 30 iterations, eps 0.001)
    from the same features. Median and p95 no worse, at most 0.5% over half a pixel, 95% kept (90% of
    the repetitive brick)."""
    cv2 = pytest.importorskip("cv2")
    img = photograph(name)
    prev = np.ascontiguousarray(np.clip(np.rint(img), 0, 255).astype(np.uint8))
    points = sightline.select_features(sightline.harris(prev), margin=20)[:, :2]
    rng = np.random.default_rng(SEED)
    ours, theirs, kept, kept_cv, total = [], [], 0, 0, 0
    for _ in range(4):
        dx, dy = rng.uniform(-3.5, 3.5, 2)
        curr = band_limited_shift(img, dx, dy)
        r = sightline.track(prev, curr, points)
        ours += list(np.hypot(*(r.points[r.ok] - points[r.ok] - (dx, dy)).T))
        p1, status, _ = cv2.calcOpticalFlowPyrLK(
            prev, curr, points.astype(np.float32).reshape(-1, 1, 2), None, winSize=(11, 11), maxLevel=3,
            criteria=(cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 30, 0.001))
        ok = status.ravel() == 1
        theirs += list(np.hypot(*(p1.reshape(-1, 2)[ok] - points[ok] - (dx, dy)).T))
        kept, kept_cv, total = kept + int(r.ok.sum()), kept_cv + int(ok.sum()), total + len(points)
    a, b = error_summary(ours, kept, total), error_summary(theirs, kept_cv, total)
    summary = f"{name} (seed {SEED}, {total} features): sightline {a}, OpenCV {b}"
    assert total >= 150, summary
    assert a["median"] <= b["median"], summary
    assert a["p95"] <= b["p95"], summary
    assert a["wrong"] <= 0.005, summary
    # Brick is a repetitive texture: 8-9% of its features have a rival (another brick's corner
    # within the search radius) that matches nearly as well after refinement too, and are Ambiguous;
    # keeping them (as OpenCV does, with no such test) made the closed loop's localisation worse.
    assert a["kept"] >= (0.9 if name == "brick" else 0.95), summary


def test_both_subpixel_methods_are_selectable_and_refined_is_more_accurate(rng):
    dx, dy = 1.37, -2.61
    prev, curr = smooth_pair(rng, 240, 320, dx, dy)
    points = features_of(prev)[:, :2]
    refined = sightline.track(prev, curr, points)
    assert np.array_equal(sightline.track(prev, curr, points, subpixel="refined").points, refined.points)
    quadric = sightline.track(prev, curr, points, subpixel="biquadratic")
    both = refined.ok & quadric.ok
    assert both.sum() > 0.9 * len(points)
    assert not np.array_equal(refined.points[both], quadric.points[both])
    error = lambda r: np.median(np.hypot(*(r.points[both] - points[both] - (dx, dy)).T))  # noqa: E731
    assert error(refined) < error(quadric), (error(refined), error(quadric))
    # Same integer peak, so the same score and fit either way.
    assert np.array_equal(refined.score, quadric.score) and np.array_equal(refined.residual, quadric.residual)


def test_track_gives_the_same_bits_on_every_backend(rng):
    prev, curr = smooth_pair(rng, 200, 240, 1.7, -2.2)
    points = np.vstack([features_of(prev)[:, :2] + (0.25, -0.5), [(2, 2), (np.nan, 10)]])
    for subpixel in ("biquadratic", "refined"):
        reference = sightline.track(prev, curr, points, subpixel=subpixel, backend="scalar")
        for label, backend, target in other_runs():
            force_target(target)
            result = sightline.track(prev, curr, points, subpixel=subpixel, backend=backend)
            what = f"{label} {subpixel} seed base {SEED}"
            assert np.array_equal(result.status, reference.status), what
            assert np.array_equal(result.score.view(np.uint32), reference.score.view(np.uint32)), what
            assert np.array_equal(result.points.view(np.uint64), reference.points.view(np.uint64)), what
            assert np.array_equal(result.residual.view(np.uint64), reference.residual.view(np.uint64)), what
        sightline.set_simd_target("auto")


def test_track_results_arrays_and_statuses(rng):
    prev, curr = smooth_pair(rng, 120, 160, 0.6, 0.3)
    inner = features_of(prev, max_features=5)[:, :2]
    points = np.vstack([inner, [(2, 2), (158, 60), (-100, 5), (np.nan, 40), (50, np.inf), (1e12, 3)]])
    result = sightline.track(prev, curr, points)
    n = len(points)
    assert len(result) == n
    for name, dtype, shape in [
        ("points", np.float64, (n, 2)),
        ("ok", np.bool_, (n,)),
        ("status", np.uint8, (n,)),
        ("score", np.float32, (n,)),
        ("residual", np.float64, (n,)),
    ]:
        array = getattr(result, name)
        assert isinstance(array, np.ndarray) and array.dtype == dtype and array.shape == shape, name
    assert result.status_names[5:] == ["out_of_image"] * 3 + ["invalid_input"] * 3
    assert list(result.status[5:]) == [1, 1, 1, 7, 7, 7]
    assert np.array_equal(result.ok, result.status == sightline.TrackStatus.tracked)
    assert result.ok[:5].all(), result.status_names
    assert result.status_names == [sightline.TrackStatus(code).name for code in result.status]
    # Untracked points keep their position (NaN stays NaN) and score 0.
    np.testing.assert_array_equal(result.points[5:], points[5:])
    assert not result.score[5:].any()
    assert repr(result) == f"TrackResults({n} points, 5 tracked)"


def test_track_status_enum():
    assert [s.name for s in sightline.TrackStatus] == STATUS_NAMES
    assert [int(s) for s in sightline.TrackStatus] == list(range(10))
    assert sightline.TrackStatus.out_of_image == 1 and sightline.TrackStatus["bad_fit"] == 6
    assert sightline.TrackStatus.ambiguous == 8 and sightline.TrackStatus["inconsistent"] == 9
    assert (np.array([0, 3], np.uint8) == sightline.TrackStatus.low_score).tolist() == [False, True]


def test_track_reports_each_failure(rng):
    prev, curr = smooth_pair(rng, 200, 240, 9.3, 0.4)  # beyond the search radius of 8
    points = features_of(prev, max_features=60)[:, :2]
    counts = collections.Counter(sightline.track(prev, curr, points).status_names)
    assert counts["peak_on_border"] >= 0.8 * len(points), counts
    same = sightline.track(prev, prev, points, min_score=1.01)
    assert same.status_names == ["low_score"] * len(points)
    assert np.all(same.score == 1.0), "self-correlation peaks at 1"
    # A prediction outside the frame: the search area does not fit.
    outside = sightline.track(prev, prev, points[:3], predicted=[(5, 5), (-50, 100), (100, 1e3)])
    assert outside.status_names == ["out_of_image"] * 3
    nan_prediction = sightline.track(prev, prev, points[:1], predicted=[(np.nan, 3.0)])
    assert nan_prediction.status_names == ["invalid_input"]


def periodic_pair(dx=1.3, dy=-0.6):
    """A sin x sin y pattern of period 8 (it also repeats under a (4, 4) shift), shifted exactly."""
    y, x = np.mgrid[0:120, 0:160].astype(float)
    f = 128 + 50 * np.sin(2 * np.pi * x / 8) * np.sin(2 * np.pi * y / 8)
    fy, fx = np.fft.fftfreq(f.shape[0])[:, None], np.fft.fftfreq(f.shape[1])[None, :]
    moved = np.real(np.fft.ifft2(np.fft.fft2(f) * np.exp(-2j * np.pi * (fx * dx + fy * dy))))
    as_uint8 = lambda a: np.ascontiguousarray(np.clip(np.rint(a), 0, 255).astype(np.uint8))
    points = np.array([(x, y) for y in range(30, 90, 11) for x in range(30, 130, 13)], float)
    return as_uint8(f), as_uint8(moved), points


def test_track_rejects_a_repetitive_pattern_as_ambiguous():
    prev, curr, points = periodic_pair()
    unchecked = sightline.track(prev, curr, points, max_ambiguity=0, max_forward_backward=0)
    assert unchecked.ok.all(), collections.Counter(unchecked.status_names)
    error = np.hypot(*(unchecked.points - points - (1.3, -0.6)).T)
    assert (error > 1).any(), "without the checks the search settles on a copy of the pattern"
    ambiguous = sightline.track(prev, curr, points, max_forward_backward=0)
    assert ambiguous.status_names == ["ambiguous"] * len(points)
    np.testing.assert_array_equal(ambiguous.points, points)  # rejected points stay in place
    backward = sightline.track(prev, curr, points, max_ambiguity=0)
    assert set(backward.status_names) <= {"tracked", "inconsistent"}
    assert "inconsistent" in backward.status_names
    assert not sightline.track(prev, curr, points).ok.any()


def test_track_wrong_correlation_checks_keep_correct_tracks(rng):
    kept = correct = 0
    for _ in range(4):
        dx, dy = rng.uniform(-3.5, 3.5, 2)
        prev, curr = smooth_pair(rng, 160, 200, dx, dy)
        points = features_of(prev, max_features=80)[:, :2]
        unchecked = sightline.track(prev, curr, points, max_ambiguity=0, max_forward_backward=0)
        checked = sightline.track(prev, curr, points)
        right = unchecked.ok & (np.hypot(*(unchecked.points - points - (dx, dy)).T) < 1)
        correct += right.sum()
        kept += (right & checked.ok).sum()
        both = unchecked.ok & checked.ok
        np.testing.assert_array_equal(checked.points[both], unchecked.points[both])
    assert correct > 100 and kept >= 0.97 * correct, (kept, correct)


def test_wrong_correlation_checks_give_the_same_bits_on_every_backend():
    prev, curr, points = periodic_pair()
    points = np.vstack([points, points + (0.4, -0.3)])
    for options in [{}, {"max_ambiguity": 0}, {"max_forward_backward": 0}]:
        expected = sightline.track(prev, curr, points, backend="scalar", **options)
        for label, backend, target in other_runs():
            force_target(target)
            actual = sightline.track(prev, curr, points, backend=backend, **options)
            what = f"{label} {options}"
            assert actual.status_names == expected.status_names, what
            assert np.array_equal(actual.points.view(np.uint64), expected.points.view(np.uint64)), what
            assert np.array_equal(actual.score.view(np.uint32), expected.score.view(np.uint32)), what
        sightline.set_simd_target("auto")


def test_tracker_takes_the_wrong_correlation_options():
    prev, curr, _ = periodic_pair()
    checked, unchecked = sightline.Tracker(target_count=30), sightline.Tracker(
        target_count=30, max_ambiguity=0, max_forward_backward=0
    )
    for tracker in (checked, unchecked):
        tracker.update(prev)
        tracker.update(curr)
    assert any(t.age == 1 for t in unchecked.tracks)
    assert not any(t.age == 1 for t in checked.tracks)
    assert {lost.status.name for lost in checked.lost} <= {"ambiguous", "inconsistent", "peak_on_border", "out_of_image"}, [
        lost.status.name for lost in checked.lost
    ]
    assert any(lost.status.name == "ambiguous" for lost in checked.lost)


def test_track_follows_the_prediction_beyond_the_search_radius(rng):
    dx, dy = 12.4, -7.3
    prev, curr = smooth_pair(rng, 200, 240, dx, dy)
    points = features_of(prev, max_features=80, margin=30)[:, :2]
    error = lambda r: np.hypot(*(r.points[r.ok] - points[r.ok] - (dx, dy)).T)  # noqa: E731
    # Without a prediction the search cannot reach the true position: whatever it accepts lies
    # within the search radius, and is wrong.
    blind = sightline.track(prev, curr, points)
    assert np.all(np.abs(blind.points[blind.ok] - points[blind.ok]) <= 8 + 1)
    assert np.all(error(blind) > 1)
    result = sightline.track(prev, curr, points, predicted=points + (12, -7))
    assert result.ok.mean() > 0.9 and np.median(error(result)) < 0.1
    # A larger search radius finds it too.
    wide = sightline.track(prev, curr, points, search_radius=16)
    assert wide.ok.mean() > 0.8 and np.median(error(wide)) < 0.1


def test_track_points_accept_array_likes_and_subpixel_positions(rng):
    prev, curr = smooth_pair(rng, 120, 160, 1.2, 0.8)
    pixels = features_of(prev, max_features=10)[:, :2].astype(np.int64)
    expected = sightline.track(prev, curr, pixels.astype(np.float64))
    as_tuples = [tuple(p) for p in pixels]
    for points in (pixels, pixels.tolist(), as_tuples, pixels.astype(np.float32), pixels.T.copy().T):
        result = sightline.track(prev, curr, points)
        assert np.array_equal(result.points, expected.points), type(points)
    # The template is the window at the nearest pixel; its displacement carries over to the point.
    shifted = sightline.track(prev, curr, pixels + (0.25, -0.375))
    assert np.array_equal(shifted.status, expected.status)
    displacement = shifted.points - (pixels + (0.25, -0.375))
    np.testing.assert_allclose(displacement, expected.points - pixels, atol=1e-9)
    for empty in ([], (), np.zeros((0, 2)), np.zeros(0, np.int32)):
        result = sightline.track(prev, curr, empty)
        assert result.points.shape == (0, 2) and result.ok.shape == (0,) and result.status_names == []
        assert result.points.dtype == np.float64 and result.status.dtype == np.uint8


def test_frames_are_viewed_not_copied(rng):
    big_prev, big_curr = smooth_pair(rng, 1100, 1500, 0.7, -0.4)
    prev, curr = big_prev[40:1060, 30:1470], big_curr[40:1060, 30:1470]
    assert not prev.flags.c_contiguous
    points = features_of(np.ascontiguousarray(prev))[:, :2]
    prev_copy, curr_copy = np.ascontiguousarray(prev), np.ascontiguousarray(curr)
    expected = sightline.track(prev_copy, curr_copy, points, backend="scalar")
    templates = np.rint(points).astype(np.int64)
    expected_surfaces = sightline.correlation_surfaces(
        prev_copy, curr_copy, templates, templates, backend="scalar"
    )
    for backend in sightline.backends():
        tracemalloc.start()
        try:
            result = sightline.track(prev, curr, points, backend=backend)
            surfaces = sightline.correlation_surfaces(prev, curr, templates, templates, backend=backend)
            _, peak = tracemalloc.get_traced_memory()
        finally:
            tracemalloc.stop()
        assert peak < prev.nbytes // 4, f"{backend}: {peak} bytes allocated for {prev.nbytes}-byte views"
        assert np.array_equal(result.points, expected.points), backend
        assert_same_bits(surfaces.reshape(-1, 17), expected_surfaces.reshape(-1, 17), f"{backend} views")


GUARD_PAGE_SCRIPT = r"""
import ctypes, mmap, sys
import numpy as np
import sightline

libc = ctypes.CDLL(None, use_errno=True)
libc.mprotect.argtypes = [ctypes.c_void_p, ctypes.c_size_t, ctypes.c_int]
PROT_NONE, PROT_READ = 0, 1
page = mmap.PAGESIZE


def guarded_frame(seed):
    # Four read-only pages of pixels followed by an inaccessible page.
    memory = mmap.mmap(-1, 5 * page)
    address = ctypes.addressof(ctypes.c_char.from_buffer(memory))
    frame = np.frombuffer(memory, np.uint8, count=4 * page).reshape(-1, 128)
    frame[:] = np.random.default_rng(seed).integers(0, 256, frame.shape, dtype=np.uint8)
    assert libc.mprotect(address + 4 * page, page, PROT_NONE) == 0
    assert libc.mprotect(address, 4 * page, PROT_READ) == 0
    return memory, frame


seed = int(sys.argv[1])
m1, prev = guarded_frame(seed)
m2, curr = guarded_frame(seed + 1)
views = [(prev, curr), (prev[60:, 20:], curr[60:, 20:]), (prev[::2, 40:97], curr[1::2, 41:98])]
for a, b in views:
    h, w = a.shape
    points = [(w - 14.0, h - 14.0), (13.0, 13.0), (w / 2, h / 2)]
    reference = sightline.track(np.ascontiguousarray(a), np.ascontiguousarray(b), points, backend="scalar")
    for backend in sightline.backends():
        result = sightline.track(a, b, points, backend=backend)
        assert np.array_equal(result.status, reference.status), (backend, a.shape)
        surface = sightline.correlation_surface(a, b, w - 14, h - 14, backend=backend)
        assert surface.shape == (17, 17)
    tracker = sightline.Tracker(target_count=20)
    tracker.update(a)
    tracker.update(b)
print("ok")
"""


def test_frames_are_read_within_their_bytes_only(rng):
    # Frames whose buffer ends right after their last pixel, followed by an inaccessible page, and
    # read-only: any backend that reads past a view (rows * stride) or writes it crashes the child.
    seed = str(int(rng.integers(0, 2**31)))
    command = [sys.executable, "-c", GUARD_PAGE_SCRIPT, seed]
    done = subprocess.run(command, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and done.stdout.strip() == "ok", (
        f"exit {done.returncode}; stdout {done.stdout!r}; stderr {done.stderr[-2000:]!r}"
    )


def test_concurrent_track_calls_from_python_threads(rng):
    pairs = [smooth_pair(rng, 160, 200, *rng.uniform(-2, 2, 2)) for _ in range(8)]
    backends = sightline.backends()
    jobs = [(a, b, features_of(a)[:, :2], backends[i % len(backends)]) for i, (a, b) in enumerate(pairs)]
    expected = [sightline.track(job[0], job[1], job[2], backend="scalar").points for job in jobs]

    def run(job):
        prev, curr, points, backend = job
        return sightline.track(prev, curr, points, backend=backend).points

    with concurrent.futures.ThreadPoolExecutor(max_workers=4) as pool:
        results = list(pool.map(run, jobs))
    for (_, _, _, backend), result, reference in zip(jobs, results, expected):
        assert np.array_equal(result, reference), backend


# ---- Tracker -----------------------------------------------------------------------------------------


def panned_frames(rng, steps, size=(160, 200), start=(40, 30)):
    """Crops of one large smooth texture, each moved by steps[i] (dx, dy) from the last: the scene
    moves by -(dx, dy) in the image. Views into the texture, not copies."""
    texture, _ = smooth_pair(rng, 400, 520)
    x, y = start
    frames = [texture[y : y + size[0], x : x + size[1]]]
    for dx, dy in steps:
        x, y = x + dx, y + dy
        frames.append(texture[y : y + size[0], x : x + size[1]])
    return frames


def test_tracker_follows_a_pan_with_unique_ids_and_reports_lost_tracks(rng):
    frames = panned_frames(rng, [(3, 1)] * 6)
    tracker = sightline.Tracker(target_count=60)
    assert tracker.tracks == [] and tracker.lost == [] and len(tracker) == 0
    first = tracker.update(frames[0])
    assert 30 <= len(first) <= 60
    assert [t.id for t in first] == list(range(len(first)))
    assert all(t.age == 0 and t.score == 0 and t.history.shape == (1, 2) for t in first)
    seen = {t.id for t in first}
    lost_total = 0
    previous = {t.id: t for t in first}
    for frame in frames[1:]:
        live = tracker.update(frame)
        assert [t.id for t in live] == [t.id for t in tracker.tracks]
        assert len(tracker) == len(live) <= 60
        ids = [t.id for t in live]
        assert len(set(ids)) == len(ids), "ids are unique"
        lost = tracker.lost
        lost_ids = {l.track.id for l in lost}
        assert not lost_ids & set(ids)
        # Every track of the last frame continues or is lost; new ones get new, larger ids.
        continued = set(ids) & set(previous)
        assert continued | lost_ids == set(previous)
        new = set(ids) - set(previous)
        assert not new & seen and (not new or min(new) > max(seen))
        seen |= new
        for l in lost:
            assert isinstance(l.status, sightline.TrackStatus) and l.status != sightline.TrackStatus.tracked
            assert l.status_name == l.status.name
            assert (l.track.position == previous[l.track.id].position).all()
        lost_total += len(lost)
        steps = []
        for t in live:
            if t.id in continued:
                assert t.age == previous[t.id].age + 1 and 0.8 <= t.score <= 1
                assert np.array_equal(t.history[:-1], previous[t.id].history)
                steps.append(t.history[-1] - t.history[-2])
            else:
                assert t.age == 0 and len(t.history) == 1
            assert (t.position == t.history[-1]).all()
            cx, cy = int(np.rint(t.position[0])), int(np.rint(t.position[1]))
            assert t.window.dtype == np.uint8 and t.window.shape == (11, 11)
            assert np.array_equal(t.window, frame[cy - 5 : cy + 6, cx - 5 : cx + 6])
        assert len(steps) > 20
        assert np.median(np.hypot(*(np.array(steps) - (-3, -1)).T)) < 0.1, "tracks move with the pan"
        previous = {t.id: t for t in live}
    assert lost_total > 0, "features that leave the frame are lost"
    assert repr(tracker).startswith(f"Tracker({len(tracker)} tracks")


def test_tracker_prediction_by_homography_or_per_track(rng):
    frames = panned_frames(rng, [(12, 6), (12, 6)])
    translation = [[1, 0, -12], [0, 1, -6], [0, 0, 1]]

    def steps(tracks, age):
        return np.array([t.history[-1] - t.history[-2] for t in tracks if t.age == age]).reshape(-1, 2)

    blind = sightline.Tracker(target_count=40)
    before = len(blind.update(frames[0]))
    assert before == 40
    # A 12 px jump is beyond the search radius of 8: whatever survives moved less, and wrongly.
    missed = steps(blind.update(frames[1]), 1)
    assert len(blind.lost) >= before // 2
    assert np.all(np.hypot(*(missed - (-12, -6)).T) > 1)
    guided = sightline.Tracker(target_count=40)
    guided.update(frames[0])
    second = steps(guided.update(frames[1], homography=np.array(translation, np.float64)), 1)
    assert len(second) >= 0.6 * before
    np.testing.assert_allclose(second, np.tile((-12, -6), (len(second), 1)), atol=0.2)
    predicted = [(t.position[0] - 12, t.position[1] - 6) for t in guided.tracks]
    third = guided.update(frames[2], predicted=predicted)
    assert sum(t.age == 2 for t in third) >= 0.4 * before
    for t in third:
        if t.age >= 1:
            np.testing.assert_allclose(np.diff(t.history, axis=0), np.tile((-12, -6), (t.age, 1)), atol=0.2)
    # A homography as nested lists works too.
    again = sightline.Tracker(target_count=40)
    again.update(frames[0])
    assert np.array_equal(steps(again.update(frames[1], homography=translation), 1), second)


def test_tracker_history_is_bounded_and_reset_starts_afresh(rng):
    frames = panned_frames(rng, [(1, 1)] * 5)
    tracker = sightline.Tracker(target_count=30, max_history=3, template_size=9, search_radius=4)
    assert len(tracker.update(frames[0])) == 30
    many = sightline.Tracker(target_count=150, template_size=9, search_radius=4).update(frames[0])
    assert len(many) > 100
    xs, ys = np.array([t.position for t in many]).T
    assert xs.min() >= 8 and ys.min() >= 8 and xs.max() < 200 - 8 and ys.max() < 160 - 8, "margin w // 2 + s"
    near_edge = (xs < 13) | (ys < 13) | (xs >= 200 - 13) | (ys >= 160 - 13)
    assert near_edge.any(), "not the default margin of 13"
    for frame in frames[1:]:
        tracker.update(frame)
    assert tracker.tracks and all(len(t.history) == min(t.age + 1, 3) for t in tracker.tracks)
    assert any(t.age >= 4 for t in tracker.tracks)
    assert all(t.window.shape == (9, 9) for t in tracker.tracks)
    last_id = max(t.id for t in tracker.tracks)
    tracker.reset()
    assert tracker.tracks == [] and tracker.lost == []
    other = random_image(rng, 90, 120)  # any shape after a reset
    tracker.update(smooth_pair(rng, 90, 120)[0])
    assert tracker.tracks and min(t.id for t in tracker.tracks) > last_id, "ids keep increasing"
    with pytest.raises(ValueError, match="frame"):
        tracker.update(other[:80])


def test_tracker_options_reach_the_library(rng):
    frames = panned_frames(rng, [(1, 0)])
    roi = (50, 40, 100, 80)
    tracker = sightline.Tracker(target_count=500, min_distance=3, roi=roi, margin=0, block_size=5, k=0.05)
    live = tracker.update(frames[0])
    expected = sightline.select_features(
        sightline.harris(frames[0], 5, 0.05), max_features=500, min_distance=3, roi=roi, margin=0
    )
    assert [tuple(t.position) for t in live] == [(float(x), float(y)) for x, y, _ in expected]
    few = sightline.Tracker(target_count=5).update(frames[0])
    assert len(few) == 5
    assert sightline.Tracker(target_count=0).update(frames[0]) == []


def test_separate_trackers_in_python_threads_equal_serial_runs(rng):
    sequences = [panned_frames(rng, [(2, 1)] * 3) for _ in range(4)]

    def run(frames):
        tracker = sightline.Tracker(target_count=40)
        for frame in frames:
            tracker.update(frame)
        return [(t.id, tuple(t.position), t.age) for t in tracker.tracks]

    expected = [run(frames) for frames in sequences]
    with concurrent.futures.ThreadPoolExecutor(max_workers=4) as pool:
        assert list(pool.map(run, sequences)) == expected


def test_classes_and_members_are_documented():
    members = {
        sightline.Tracker: ["update", "tracks", "lost", "reset"],
        sightline.Track: ["id", "history", "window", "age", "score", "position"],
        sightline.LostTrack: ["track", "status", "status_name"],
        sightline.TrackResults: ["points", "ok", "status", "score", "residual", "status_names"],
        sightline.TrackStatus: [],
    }
    for cls, names in members.items():
        assert (cls.__doc__ or "").strip(), cls.__name__
        for name in names:
            assert (getattr(cls, name).__doc__ or "").strip(), f"{cls.__name__}.{name} has no docstring"


# ---- Errors --------------------------------------------------------------------------------------------

A = np.zeros((40, 50), np.uint8)
A[10:30, 10:40] = 200
B = A.copy()
PTS = [(20.0, 20.0)]
R = np.ones((30, 30), np.float32)


def tracker_with_tracks():
    tracker = sightline.Tracker()
    tracker.update(np.random.default_rng(0).integers(0, 256, (60, 70), dtype=np.uint8))
    assert tracker.tracks
    return tracker


# (call, exception, words the message must contain)
ERRORS = {
    "track float32 prev": (
        lambda: sightline.track(A.astype(np.float32), B, PTS),
        TypeError,
        ["prev", "float32"],
    ),
    "track list curr": (lambda: sightline.track(A, [[1, 2]], PTS), TypeError, ["curr", "list"]),
    "track 3-D prev": (lambda: sightline.track(A[..., None], B, PTS), TypeError, ["prev", "(40, 50, 1)"]),
    "track sizes differ": (
        lambda: sightline.track(A, B[:, :49], PTS),
        ValueError,
        ["prev", "curr", "differ", "50x40", "49x40"],
    ),
    "track empty prev": (lambda: sightline.track(A[:0], B, PTS), ValueError, ["prev", "empty"]),
    "track even template": (
        lambda: sightline.track(A, B, PTS, template_size=10),
        ValueError,
        ["template_size", "10"],
    ),
    "track template 33": (
        lambda: sightline.track(A, B, PTS, template_size=33),
        ValueError,
        ["template_size", "33"],
    ),
    "track radius 0": (
        lambda: sightline.track(A, B, PTS, search_radius=0),
        ValueError,
        ["search_radius", "0"],
    ),
    "track radius 33": (
        lambda: sightline.track(A, B, PTS, search_radius=33),
        ValueError,
        ["search_radius", "33"],
    ),
    "track subpixel": (
        lambda: sightline.track(A, B, PTS, subpixel="quadratic"),
        ValueError,
        ["subpixel", "quadratic"],
    ),
    "track backend": (lambda: sightline.track(A, B, PTS, backend="gpu"), ValueError, ["backend", "gpu"]),
    "track min_score": (lambda: sightline.track(A, B, PTS, min_score=math.nan), ValueError, ["min_score"]),
    "track max_ambiguity": (
        lambda: sightline.track(A, B, PTS, max_ambiguity=-0.5),
        ValueError,
        ["max_ambiguity", "-0.5"],
    ),
    "track max_forward_backward": (
        lambda: sightline.track(A, B, PTS, max_forward_backward=math.nan),
        ValueError,
        ["max_forward_backward"],
    ),
    "track max_residual": (
        lambda: sightline.track(A, B, PTS, max_residual=-1.0),
        ValueError,
        ["max_residual"],
    ),
    "track points 1-D": (lambda: sightline.track(A, B, [1.0, 2.0]), ValueError, ["points", "(N, 2)", "(2,)"]),
    # (N, 3) is select_features' x, y, strength since the conventions (README); 4 columns are not.
    "track points 4 columns": (
        lambda: sightline.track(A, B, np.zeros((2, 4))),
        ValueError,
        ["points", "(2, 4)"],
    ),
    "track points strings": (lambda: sightline.track(A, B, [("a", "b")]), TypeError, ["points"]),
    "track points None": (lambda: sightline.track(A, B, None), TypeError, ["points", "NoneType"]),
    "track points ragged": (lambda: sightline.track(A, B, [[1.0, 2.0], [3.0]]), TypeError, ["points"]),
    "track points complex": (
        lambda: sightline.track(A, B, np.zeros((1, 2), complex)),
        TypeError,
        ["points", "complex"],
    ),
    "track predicted length": (
        lambda: sightline.track(A, B, PTS * 2, predicted=PTS),
        ValueError,
        ["predicted", "points"],
    ),
    "track predicted empty": (lambda: sightline.track(A, B, PTS, predicted=[]), ValueError, ["predicted"]),
    "surface template outside": (
        lambda: sightline.correlation_surface(A, B, 2, 2),
        ValueError,
        ["template", "(2, 2)", "prev"],
    ),
    "surface search outside": (
        lambda: sightline.correlation_surface(A, B, 20, 20, predicted=(40, 20)),
        ValueError,
        ["search area", "(40, 20)", "curr"],
    ),
    # Integral floats are pixels since the conventions (README); fractions are bad values.
    "surface predicted fraction": (
        lambda: sightline.correlation_surface(A, B, 20, 20, predicted=(20.5, 20)),
        ValueError,
        ["predicted", "20.5"],
    ),
    "surface x fraction": (lambda: sightline.correlation_surface(A, B, 20.5, 20), ValueError, ["x"]),
    "surface even template": (
        lambda: sightline.correlation_surface(A, B, 20, 20, 4),
        ValueError,
        ["template_size", "4"],
    ),
    "surface radius": (
        lambda: sightline.correlation_surface(A, B, 20, 20, 5, 0),
        ValueError,
        ["search_radius", "0"],
    ),
    "surface sizes differ": (
        lambda: sightline.correlation_surface(A, B[1:], 20, 20),
        ValueError,
        ["prev", "curr", "differ"],
    ),
    "surface bool curr": (
        lambda: sightline.correlation_surface(A, B > 0, 20, 20),
        TypeError,
        ["curr", "bool"],
    ),
    "surfaces fractional templates": (
        lambda: sightline.correlation_surfaces(A, B, [(20.5, 20.0)], [(20, 20)]),
        ValueError,
        ["templates", "20.5"],
    ),
    "surfaces lengths": (
        lambda: sightline.correlation_surfaces(A, B, [(20, 20)], [(20, 20), (21, 20)]),
        ValueError,
        ["templates", "searches", "differ"],
    ),
    "surfaces feature": (
        lambda: sightline.correlation_surfaces(A, B, [(20, 20), (1, 20)], [(20, 20), (20, 20)]),
        ValueError,
        ["feature 1", "prev"],
    ),
    "surfaces shape": (
        lambda: sightline.correlation_surfaces(A, B, [20, 20], [20, 20]),
        ValueError,
        ["templates", "(N, 2)"],
    ),
    "surfaces overflow": (
        lambda: sightline.correlation_surfaces(A, B, [(2**40, 20)], [(20, 20)]),
        ValueError,
        ["templates", "fit in an int"],
    ),
    "features float64": (
        lambda: sightline.select_features(R.astype(np.float64)),
        TypeError,
        ["response", "float64"],
    ),
    "features list": (lambda: sightline.select_features([[1.0]]), TypeError, ["response", "list"]),
    "features 1-D": (lambda: sightline.select_features(R[0]), TypeError, ["response", "(30,)"]),
    "features empty": (lambda: sightline.select_features(R[:0]), ValueError, ["response", "empty"]),
    "features nan": (
        lambda: sightline.select_features(np.where(R > 0, np.nan, R).astype(np.float32)),
        ValueError,
        ["response", "NaN"],
    ),
    "features min_distance": (
        lambda: sightline.select_features(R, min_distance=0),
        ValueError,
        ["min_distance", "0"],
    ),
    "features max_features": (
        lambda: sightline.select_features(R, max_features=-1),
        ValueError,
        ["max_features", "-1"],
    ),
    "features relative": (
        lambda: sightline.select_features(R, min_relative_strength=2),
        ValueError,
        ["min_relative_strength"],
    ),
    "features min_strength": (
        lambda: sightline.select_features(R, min_strength=math.inf),
        ValueError,
        ["min_strength"],
    ),
    "features epipole_weight": (
        lambda: sightline.select_features(R, epipole_weight=1.5),
        ValueError,
        ["epipole_weight"],
    ),
    "features epipole string": (lambda: sightline.select_features(R, epipole="ab"), TypeError, ["epipole"]),
    "features epipole nan": (
        lambda: sightline.select_features(R, epipole=(math.nan, 1)),
        ValueError,
        ["epipole"],
    ),
    "features roi outside": (
        lambda: sightline.select_features(R, roi=(0, 0, 31, 30)),
        ValueError,
        ["roi", "30x30"],
    ),
    "features roi 3 values": (
        lambda: sightline.select_features(R, roi=(0, 0, 3)),
        TypeError,
        ["roi", "(0, 0, 3)"],
    ),
    "features margin": (lambda: sightline.select_features(R, margin=-1), ValueError, ["margin", "-1"]),
    "tracker even template": (
        lambda: sightline.Tracker(template_size=4),
        ValueError,
        ["Tracker", "template_size", "4"],
    ),
    "tracker radius": (
        lambda: sightline.Tracker(search_radius=0),
        ValueError,
        ["Tracker", "search_radius", "0"],
    ),
    "tracker subpixel": (lambda: sightline.Tracker(subpixel="cubic"), ValueError, ["subpixel", "cubic"]),
    "tracker backend": (lambda: sightline.Tracker(backend="gpu"), ValueError, ["backend", "gpu"]),
    "tracker max_history": (lambda: sightline.Tracker(max_history=0), ValueError, ["max_history", "0"]),
    "tracker target_count": (lambda: sightline.Tracker(target_count=-1), ValueError, ["target_count", "-1"]),
    "tracker min_score": (lambda: sightline.Tracker(min_score=math.inf), ValueError, ["min_score"]),
    "tracker max_ambiguity": (
        lambda: sightline.Tracker(max_ambiguity=-1.0),
        ValueError,
        ["Tracker", "max_ambiguity"],
    ),
    "tracker max_forward_backward": (
        lambda: sightline.Tracker(max_forward_backward=math.inf),
        ValueError,
        ["Tracker", "max_forward_backward"],
    ),
    "tracker min_distance": (lambda: sightline.Tracker(min_distance=0), ValueError, ["min_distance", "0"]),
    "tracker margin": (lambda: sightline.Tracker(margin=-2), ValueError, ["margin", "-2"]),
    "tracker block_size": (lambda: sightline.Tracker(block_size=4), ValueError, ["block_size", "4"]),
    "tracker k": (lambda: sightline.Tracker(k=math.nan), ValueError, ["k"]),
    "tracker border": (lambda: sightline.Tracker(border="wrap"), ValueError, ["border", "wrap"]),
    "tracker empty roi": (lambda: sightline.Tracker(roi=(0, 0, 0, 5)), ValueError, ["roi"]),
    "tracker positional": (lambda: sightline.Tracker(11), TypeError, ["Tracker"]),
    "update float frame": (
        lambda: sightline.Tracker().update(A.astype(float)),
        TypeError,
        ["frame", "float64"],
    ),
    "update homography shape": (
        lambda: sightline.Tracker().update(A, homography=np.eye(2)),
        ValueError,
        ["homography", "(3, 3)"],
    ),
    "update homography nan": (
        lambda: sightline.Tracker().update(A, homography=np.full((3, 3), np.nan)),
        ValueError,
        ["homography", "non-finite"],
    ),
    "update homography strings": (
        lambda: sightline.Tracker().update(A, homography="eye"),
        TypeError,
        ["homography"],
    ),
    "update both": (
        lambda: sightline.Tracker().update(A, homography=np.eye(3), predicted=[]),
        ValueError,
        ["homography", "predicted"],
    ),
    "update predicted length": (
        lambda: tracker_with_tracks().update(np.zeros((60, 70), np.uint8), predicted=[(1.0, 2.0)]),
        ValueError,
        ["predicted", "tracks"],
    ),
    "update frame size": (
        lambda: tracker_with_tracks().update(np.zeros((61, 70), np.uint8)),
        ValueError,
        ["frame", "70x61", "70x60"],
    ),
}


@pytest.mark.parametrize("case", list(ERRORS), ids=lambda c: c.replace(" ", "_"))
def test_bad_arguments_raise_with_the_argument_named(case):
    call, exception, words = ERRORS[case]
    with pytest.raises(exception) as info:
        call()
    message = str(info.value)
    if exception is ValueError:
        assert isinstance(info.value, sightline.Error), f"{case}: {type(info.value)} is not sightline.Error"
    else:
        assert not isinstance(info.value, ValueError), f"{case}: {type(info.value)}"
    for word in words:
        assert word in message, f"{case}: {word!r} not in {message!r}"


def test_unavailable_opencl_is_a_backend_error():
    if "opencl" in sightline.backends():
        pytest.skip("OpenCL is available here")
    for call in (
        lambda: sightline.track(A, B, PTS, backend="opencl"),
        lambda: sightline.correlation_surface(A, B, 20, 20, backend="opencl"),
        lambda: sightline.Tracker(backend="opencl"),
    ):
        with pytest.raises(sightline.BackendUnavailableError, match="opencl"):
            call()
