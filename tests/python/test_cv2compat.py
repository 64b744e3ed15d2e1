"""sightline.cv2compat.cornerHarris: a drop-in for cv2.cornerHarris, accelerated or delegated."""

import inspect

import cv2
import numpy as np
import pytest

import sightline
from sightline.cv2compat import cornerHarris
from sightline_testing import (
    BLOCK_SIZES,
    assert_close_to_opencv,
    assert_same_bits,
    natural_image,
    random_image,
)

ACCELERATED_BORDERS = {
    cv2.BORDER_REFLECT_101: "reflect101",
    cv2.BORDER_REPLICATE: "replicate",
    cv2.BORDER_REFLECT: "reflect",
}


def test_signature_is_cv2s():
    parameters = inspect.signature(cornerHarris).parameters
    assert list(parameters) == ["src", "blockSize", "ksize", "k", "dst", "borderType"]
    assert parameters["dst"].default is None
    assert parameters["borderType"].default == cv2.BORDER_DEFAULT == cv2.BORDER_REFLECT_101
    assert "cv2.cornerHarris" in cornerHarris.__doc__ and "delegated" in cornerHarris.__doc__


@pytest.mark.parametrize("kind", ["noise", "natural"])
def test_accelerated_results_match_opencv_and_sightline(kind, rng):
    img = random_image(rng, 97, 131) if kind == "noise" else natural_image(rng, 240, 320)
    for block_size in BLOCK_SIZES:
        for border, name in ACCELERATED_BORDERS.items():
            for k in (0.04, 0.15):
                expected = cv2.cornerHarris(img, block_size, 3, k, borderType=border)
                actual = cornerHarris(img, block_size, 3, k, borderType=border)
                what = f"{kind} block {block_size} border {name} k {k}"
                assert_close_to_opencv(actual, expected, what)
                # The accelerated path ran: Sightline's SIMD bits exactly.
                assert_same_bits(actual, sightline.harris(img, block_size, k, name, backend="simd"), what)


def test_border_default_and_keywords(rng):
    img = natural_image(rng, 60, 80)
    expected = cv2.cornerHarris(img, 5, 3, 0.04)
    assert_close_to_opencv(cornerHarris(img, 5, 3, 0.04), expected, "positional")
    keywords = cornerHarris(src=img, blockSize=5, ksize=3, k=0.04, borderType=cv2.BORDER_DEFAULT)
    assert_close_to_opencv(keywords, expected, "keywords")
    numpy_scalars = cornerHarris(img, np.int64(5), np.int32(3), np.float32(0.04))
    expected_bits = sightline.harris(img, 5, float(np.float32(0.04)), backend="simd")
    assert_same_bits(numpy_scalars, expected_bits, "numpy scalars")


def test_strided_source_is_accelerated_in_place(rng):
    big = random_image(rng, 200, 300)
    view = big[20:180, 10:250]
    expected = cv2.cornerHarris(view, 7, 3, 0.04)
    actual = cornerHarris(view, 7, 3, 0.04)
    assert_close_to_opencv(actual, expected, "strided view")
    assert_same_bits(actual, sightline.harris(np.ascontiguousarray(view), 7, backend="simd"), "strided view")


def delegated_cases(rng):
    img = natural_image(rng, 50, 70)
    blurred = cv2.GaussianBlur(img, (5, 5), 0)
    return {
        "ksize 5": (img, 3, 5, 0.04, cv2.BORDER_DEFAULT),
        "ksize 1": (img, 3, 1, 0.04, cv2.BORDER_DEFAULT),
        "ksize -1 (Scharr)": (img, 3, -1, 0.04, cv2.BORDER_DEFAULT),
        "float32 input": (blurred.astype(np.float32) / 255, 3, 3, 0.04, cv2.BORDER_DEFAULT),
        "blockSize 2": (img, 2, 3, 0.04, cv2.BORDER_DEFAULT),
        "blockSize 4": (img, 4, 3, 0.04, cv2.BORDER_DEFAULT),
        "blockSize 17": (img, 17, 3, 0.04, cv2.BORDER_DEFAULT),
        "BORDER_CONSTANT": (img, 3, 3, 0.04, cv2.BORDER_CONSTANT),
        "BORDER_ISOLATED": (img, 3, 3, 0.04, cv2.BORDER_REFLECT_101 | cv2.BORDER_ISOLATED),
        "(H, W, 1) input": (img[:, :, None], 3, 3, 0.04, cv2.BORDER_DEFAULT),
        "column step 2": (img[:, ::2], 3, 3, 0.04, cv2.BORDER_DEFAULT),
        "reversed rows": (img[::-1], 5, 3, 0.04, cv2.BORDER_REPLICATE),
    }


def test_delegated_cases_equal_opencv_exactly(rng):
    for name, (src, block_size, ksize, k, border) in delegated_cases(rng).items():
        expected = cv2.cornerHarris(src, block_size, ksize, k, borderType=border)
        actual = cornerHarris(src, block_size, ksize, k, borderType=border)
        assert_same_bits(actual, expected, name)


def test_umat_input_is_delegated_to_opencv(rng):
    img = natural_image(rng, 40, 60)
    result = cornerHarris(cv2.UMat(img), 3, 3, 0.04)
    assert isinstance(result, cv2.UMat)
    expected = cv2.cornerHarris(cv2.UMat(img), 3, 3, 0.04)
    assert_same_bits(result.get(), expected.get(), "UMat")


def test_delegated_errors_are_opencvs():
    with pytest.raises(cv2.error):
        cornerHarris(np.zeros((0, 5), np.uint8), 3, 3, 0.04)
    with pytest.raises(cv2.error):
        cornerHarris(np.zeros((5, 5), np.uint8), 3.0, 3, 0.04)
    with pytest.raises(cv2.error):
        cornerHarris(np.zeros((5, 5), np.uint8), 3, 3, 0.04, None, cv2.BORDER_WRAP)


def test_dst_is_written_in_place_like_opencv(rng):
    img = natural_image(rng, 30, 40)
    expected = sightline.harris(img, 3, backend="simd")
    dst = np.full((30, 40), np.nan, np.float32)
    assert cornerHarris(img, 3, 3, 0.04, dst) is dst
    assert_same_bits(dst, expected, "dst")
    storage = np.full((35, 50), -7.0, np.float32)
    strided = storage[2:32, 5:45]
    assert cornerHarris(img, 3, 3, 0.04, dst=strided) is strided
    assert_same_bits(strided, expected, "strided dst")
    assert (storage[:2] == -7).all() and (storage[32:] == -7).all()
    assert (storage[:, :5] == -7).all() and (storage[:, 45:] == -7).all()


@pytest.mark.parametrize(
    "make_dst",
    [
        lambda: np.zeros((10, 10), np.float32),  # wrong shape: a new array
        lambda: np.zeros((30, 40), np.float64),  # wrong dtype: a new array
        lambda: np.zeros((30, 80), np.float32)[:, ::2],  # layout cv2 rejects
    ],
    ids=["wrong shape", "wrong dtype", "column step 2"],
)
def test_other_dst_behave_as_in_opencv(make_dst, rng):
    img = natural_image(rng, 30, 40)
    cv2_dst, our_dst = make_dst(), make_dst()
    try:
        expected = cv2.cornerHarris(img, 3, 3, 0.04, cv2_dst)
    except cv2.error:
        with pytest.raises(cv2.error):
            cornerHarris(img, 3, 3, 0.04, our_dst)
        return
    actual = cornerHarris(img, 3, 3, 0.04, our_dst)
    assert (actual is our_dst) == (expected is cv2_dst)
    assert_close_to_opencv(actual, expected, "returned")
    assert np.array_equal(our_dst, cv2_dst), "dst was modified differently from cv2"
