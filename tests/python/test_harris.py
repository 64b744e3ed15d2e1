"""sightline.harris: the same bits on every backend and SIMD target, ROIs, strided views, errors."""

import concurrent.futures
import math
import subprocess
import sys
import tracemalloc

import numpy as np
import pytest

import sightline
from sightline_testing import (
    BLOCK_SIZES,
    BORDERS,
    REQUIRE_OPENCL,
    assert_close_to_opencv,
    assert_same_bits,
    opencl_available,
    random_image,
)

# (height, width): single pixels, single rows and columns, sizes that are no multiple of any vector
# width or work-group, and a VGA frame.
SHAPES = [(1, 1), (1, 37), (29, 1), (2, 3), (17, 33), (31, 67), (480, 640)]

OPENCV_BORDER = {"reflect101": 4, "replicate": 1, "reflect": 2}  # cv2.BORDER_* values


def other_runs():
    """(label, backend, simd target) for every backend and every SIMD target besides the reference."""
    runs = [(backend, backend, None) for backend in sightline.backends() if backend not in ("scalar", "simd")]
    runs += [(f"simd/{target}", "simd", target) for target in sightline.simd_targets()]
    return runs


def run(img, backend, target, **kwargs):
    if target is not None:
        sightline.set_simd_target(target)
    return sightline.harris(img, backend=backend, **kwargs)


def test_opencl_is_exercised_when_required():
    if REQUIRE_OPENCL:
        assert opencl_available(), sightline.opencl_unavailable_reason()


@pytest.mark.parametrize("shape", SHAPES, ids=lambda s: f"{s[0]}x{s[1]}")
def test_every_backend_and_target_gives_the_reference_bits(shape, rng):
    img = random_image(rng, *shape)
    for block_size in BLOCK_SIZES:
        for border in BORDERS:
            reference = sightline.harris(img, block_size, 0.04, border, backend="scalar")
            assert reference.shape == shape and reference.dtype == np.float32
            assert reference.flags.c_contiguous
            for label, backend, target in other_runs():
                result = run(img, backend, target, block_size=block_size, border=border)
                assert_same_bits(result, reference, f"{label} {shape} block {block_size} {border}")
            sightline.set_simd_target("auto")
            assert_same_bits(sightline.harris(img, block_size, 0.04, border), reference, "auto")


def test_reference_matches_opencv_to_float_rounding(rng):
    import cv2

    for shape in SHAPES:
        img = random_image(rng, *shape)
        for block_size in BLOCK_SIZES:
            for border in BORDERS:
                expected = cv2.cornerHarris(img, block_size, 3, 0.04, borderType=OPENCV_BORDER[border])
                actual = sightline.harris(img, block_size, 0.04, border, backend="scalar")
                assert_close_to_opencv(actual, expected, f"{shape} block {block_size} {border}")


@pytest.mark.parametrize("k", [0.0, -0.05, 0.2, 1e6])
def test_any_finite_k_gives_the_same_bits(k, rng):
    img = random_image(rng, 23, 41)
    reference = sightline.harris(img, 5, k, backend="scalar")
    for label, backend, target in other_runs():
        assert_same_bits(run(img, backend, target, block_size=5, k=k), reference, f"{label} k={k}")


@pytest.mark.parametrize("pattern", ["zeros", "full", "checker", "stripes"])
def test_extreme_images_give_the_same_bits(pattern):
    y, x = np.mgrid[0:40, 0:70]
    img = {
        "zeros": np.zeros((40, 70)),
        "full": np.full((40, 70), 255),
        "checker": ((x + y) % 2) * 255,
        "stripes": (x % 2) * 255,
    }[pattern].astype(np.uint8)
    for block_size in BLOCK_SIZES:
        reference = sightline.harris(img, block_size, backend="scalar")
        if pattern in ("zeros", "full"):
            assert not reference.any()
        assert np.isfinite(reference).all()
        for label, backend, target in other_runs():
            result = run(img, backend, target, block_size=block_size)
            assert_same_bits(result, reference, f"{label} {pattern} {block_size}")


def test_roi_equals_the_full_response_cropped(rng):
    for _ in range(12):
        height, width = int(rng.integers(1, 120)), int(rng.integers(1, 160))
        img = random_image(rng, height, width)
        block_size = int(rng.choice(BLOCK_SIZES))
        border = str(rng.choice(BORDERS))
        w, h = int(rng.integers(1, width + 1)), int(rng.integers(1, height + 1))
        x, y = int(rng.integers(0, width - w + 1)), int(rng.integers(0, height - h + 1))
        full = sightline.harris(img, block_size, 0.04, border, backend="scalar")
        for backend in sightline.backends():
            part = sightline.harris(img, block_size, 0.04, border, roi=(x, y, w, h), backend=backend)
            what = f"{backend} {width}x{height} roi {(x, y, w, h)} block {block_size} {border}"
            assert_same_bits(part, full[y : y + h, x : x + w], what)


def test_roi_accepts_any_sequence_of_integers(rng):
    img = random_image(rng, 20, 30)
    expected = sightline.harris(img)[2:7, 3:13]
    for roi in ([3, 2, 10, 5], np.array([3, 2, 10, 5]), (np.int64(3), np.int32(2), 10, 5)):
        assert_same_bits(sightline.harris(img, roi=roi), expected, f"roi {roi!r}")


def test_strided_views_equal_their_copies(rng):
    big = random_image(rng, 300, 400)
    views = {
        "rows and columns": big[10:250, 5:333],
        "every other row": big[::2, 7:300],
        "single column": big[:, 13:14],
        "single column, stepped": big[:, 20:30:19],
        "single row, reversed rows": big[::-1][5:6],
        "transposed single row": big.T[3:4, :].T[:, :1],
    }
    for name, view in views.items():
        copy = np.ascontiguousarray(view)
        for backend in sightline.backends():
            for block_size in (3, 7):
                for border in BORDERS:
                    assert_same_bits(
                        sightline.harris(view, block_size, border=border, backend=backend),
                        sightline.harris(copy, block_size, border=border, backend=backend),
                        f"{name} {view.shape} strides {view.strides} {backend} {block_size} {border}",
                    )


def test_input_is_viewed_not_copied(rng):
    # A copy of the input would be a numpy allocation of the view's size, which tracemalloc sees
    # (numpy reports its buffers to it); the output is preallocated, so nothing else is allocated.
    big = random_image(rng, 1100, 1700)
    view = big[50:1050, 100:1600]  # 1.5 MB, not contiguous
    assert not view.flags.c_contiguous
    before = big.copy()
    expected = sightline.harris(np.ascontiguousarray(view), backend="scalar")
    for backend in sightline.backends():
        out = np.empty(view.shape, np.float32)
        tracemalloc.start()
        try:
            result = sightline.harris(view, backend=backend, out=out)
            _, peak = tracemalloc.get_traced_memory()
        finally:
            tracemalloc.stop()
        assert result is out
        assert peak < view.nbytes // 4, f"{backend}: {peak} bytes allocated for a {view.nbytes}-byte view"
        assert_same_bits(out, expected, f"{backend} view")
    assert np.array_equal(big, before), "harris modified its input"


@pytest.mark.parametrize(
    "layout",
    [
        "column step 2",
        "reversed rows",
        "reversed columns",
        "fortran order",
        "broadcast rows",
        "overlapping rows",
    ],
)
def test_layouts_without_a_row_view_are_copied_and_give_the_same_bits(layout, rng):
    base = random_image(rng, 40, 60)
    img = {
        "column step 2": lambda: base[:, ::2],
        "reversed rows": lambda: base[::-1],
        "reversed columns": lambda: base[:, ::-1],
        "fortran order": lambda: np.asfortranarray(base),
        "broadcast rows": lambda: np.broadcast_to(base[0], (40, 60)),
        "overlapping rows": lambda: np.lib.stride_tricks.as_strided(base, (30, 60), (10, 1)),
    }[layout]()
    # The conventions (README): an input frame no row view describes is copied once, not refused.
    for backend in sightline.backends():
        assert_same_bits(sightline.harris(img, backend=backend),
                         sightline.harris(np.ascontiguousarray(img), backend="scalar"), f"{layout} {backend}")


def test_out_is_written_in_place_even_when_strided(rng):
    img = random_image(rng, 30, 50)
    expected = sightline.harris(img, 5)
    for backend in sightline.backends():
        storage = np.full((40, 70), -1.0, np.float32)
        out = storage[3:33, 7:57]
        assert sightline.harris(img, 5, backend=backend, out=out) is out
        assert_same_bits(out, expected, f"{backend} out")
        assert (storage[:3] == -1).all() and (storage[:, :7] == -1).all() and (storage[:, 57:] == -1).all()
        roi_out = np.empty((4, 9), np.float32)
        assert sightline.harris(img, 5, roi=(2, 3, 9, 4), backend=backend, out=roi_out) is roi_out
        assert_same_bits(roi_out, expected[3:7, 2:11], f"{backend} roi out")


def test_threads_do_not_change_the_bits(rng):
    img = random_image(rng, 1000, 123)  # many row strips
    frame = random_image(rng, 480, 640)
    results = {}
    for n in (1, 2, 0):
        sightline.set_num_threads(n)
        for backend in ("scalar", "simd"):
            results[(n, backend, "tall")] = sightline.harris(img, 7, backend=backend)
            results[(n, backend, "frame")] = sightline.harris(frame, 15, border="reflect", backend=backend)
    for (n, backend, name), result in results.items():
        assert_same_bits(result, results[(1, "scalar", name)], f"{n} threads {backend} {name}")


def test_concurrent_calls_from_python_threads(rng):
    images = [random_image(rng, int(rng.integers(1, 200)), int(rng.integers(1, 200))) for _ in range(16)]
    backends = sightline.backends()
    jobs = [(img, backends[i % len(backends)]) for i, img in enumerate(images)]
    expected = [sightline.harris(img, 5, backend="scalar") for img, _ in jobs]
    with concurrent.futures.ThreadPoolExecutor(max_workers=4) as pool:
        results = list(pool.map(lambda job: sightline.harris(job[0], 5, backend=job[1]), jobs))
    for (img, backend), result, reference in zip(jobs, results, expected):
        assert_same_bits(result, reference, f"{backend} {img.shape} in a thread")


# (call, exception, words the message must contain)
IMG = np.zeros((8, 9), np.uint8)
ERRORS = {
    "float32 img": (
        lambda: sightline.harris(np.zeros((4, 4), np.float32)),
        TypeError,
        ["img", "float32", "(4, 4)"],
    ),
    "int16 img": (lambda: sightline.harris(np.zeros((4, 4), np.int16)), TypeError, ["img", "int16"]),
    "bool img": (lambda: sightline.harris(np.zeros((4, 4), bool)), TypeError, ["img", "bool"]),
    "3-D img": (lambda: sightline.harris(np.zeros((4, 4, 1), np.uint8)), TypeError, ["img", "(4, 4, 1)"]),
    "1-D img": (lambda: sightline.harris(np.zeros(16, np.uint8)), TypeError, ["img", "(16,)"]),
    "list img": (lambda: sightline.harris([[1, 2], [3, 4]]), TypeError, ["img", "list"]),
    "None img": (lambda: sightline.harris(None), TypeError, ["img", "NoneType"]),
    "empty rows": (lambda: sightline.harris(np.zeros((0, 5), np.uint8)), ValueError, ["img", "empty"]),
    "empty columns": (lambda: sightline.harris(np.zeros((5, 0), np.uint8)), ValueError, ["img", "empty"]),
    "block 2": (lambda: sightline.harris(IMG, 2), ValueError, ["block_size", "2"]),
    "block 4": (lambda: sightline.harris(IMG, 4), ValueError, ["block_size", "4"]),
    "block 1": (lambda: sightline.harris(IMG, 1), ValueError, ["block_size", "1"]),
    "block 17": (lambda: sightline.harris(IMG, 17), ValueError, ["block_size", "17"]),
    "block -3": (lambda: sightline.harris(IMG, -3), ValueError, ["block_size", "-3"]),
    "k nan": (lambda: sightline.harris(IMG, k=math.nan), ValueError, ["k", "nan"]),
    "k inf": (lambda: sightline.harris(IMG, k=math.inf), ValueError, ["k", "inf"]),
    "border": (lambda: sightline.harris(IMG, border="constant"), ValueError, ["border", "constant"]),
    "backend": (lambda: sightline.harris(IMG, backend="gpu"), ValueError, ["backend", "gpu"]),
    "roi too wide": (lambda: sightline.harris(IMG, roi=(0, 0, 10, 8)), ValueError, ["roi", "9x8"]),
    "roi negative": (lambda: sightline.harris(IMG, roi=(-1, 0, 2, 2)), ValueError, ["roi", "x=-1"]),
    "roi empty": (lambda: sightline.harris(IMG, roi=(0, 0, 0, 1)), ValueError, ["roi", "empty"]),
    "roi huge": (lambda: sightline.harris(IMG, roi=(0, 0, 2**31 - 1, 2**31 - 1)), ValueError, ["roi"]),
    "roi 3 values": (lambda: sightline.harris(IMG, roi=(0, 0, 1)), TypeError, ["roi", "(0, 0, 1)"]),
    # Integral floats are pixels since the conventions (README); a fraction is a bad value.
    "roi fraction": (lambda: sightline.harris(IMG, roi=(0, 0, 1.5, 1)), ValueError, ["roi", "1.5"]),
    "roi string": (lambda: sightline.harris(IMG, roi="abcd"), TypeError, ["roi"]),
    "roi overflow": (lambda: sightline.harris(IMG, roi=(0, 0, 2**40, 1)), ValueError, ["roi"]),
    "out dtype": (lambda: sightline.harris(IMG, out=np.zeros((8, 9))), TypeError, ["out", "float64"]),
    "out shape": (
        lambda: sightline.harris(IMG, out=np.zeros((9, 8), np.float32)),
        ValueError,
        ["out", "(8, 9)"],
    ),
    "out strides": (
        lambda: sightline.harris(IMG, out=np.zeros((8, 18), np.float32)[:, ::2]),
        ValueError,
        ["out", "stride"],
    ),
    "out list": (lambda: sightline.harris(IMG, out=[[0.0]]), TypeError, ["out", "list"]),
}


@pytest.mark.parametrize("case", list(ERRORS), ids=lambda c: c.replace(" ", "_"))
def test_bad_arguments_raise_with_the_argument_named(case):
    call, exception, words = ERRORS[case]
    with pytest.raises(exception) as info:
        call()
    message = str(info.value)
    assert type(info.value) is exception or isinstance(info.value, sightline.Error), type(info.value)
    if exception is ValueError:
        assert isinstance(info.value, sightline.Error), f"{case}: {type(info.value)} is not sightline.Error"
    for word in words:
        assert word in message, f"{case}: {word!r} not in {message!r}"


def test_bad_arguments_raise_on_every_backend():
    for backend in sightline.backends():
        with pytest.raises(ValueError, match="block_size"):
            sightline.harris(IMG, 4, backend=backend)
        with pytest.raises(ValueError, match="roi"):
            sightline.harris(IMG, roi=(5, 5, 5, 5), backend=backend)
        with pytest.raises(ValueError, match="img"):
            sightline.harris(np.zeros((0, 3), np.uint8), backend=backend)


def test_read_only_and_aliased_out_are_rejected():
    out = np.zeros((8, 9), np.float32)
    out.flags.writeable = False
    with pytest.raises(ValueError, match="out.*read-only"):
        sightline.harris(IMG, out=out)
    buffer = np.zeros(8 * 9 * 4, np.uint8)
    img = buffer[: 8 * 9].reshape(8, 9)
    aliased = buffer.view(np.float32).reshape(8, 9)
    with pytest.raises(ValueError, match="out must not share memory with img"):
        sightline.harris(img, out=aliased)


def test_read_only_input_is_fine(rng):
    img = random_image(rng, 12, 13)
    frozen = img.copy()
    frozen.flags.writeable = False
    assert_same_bits(sightline.harris(frozen), sightline.harris(img), "read-only img")


GUARD_PAGE_SCRIPT = r"""
import ctypes, mmap, sys
import numpy as np
import sightline

libc = ctypes.CDLL(None, use_errno=True)
libc.mprotect.argtypes = [ctypes.c_void_p, ctypes.c_size_t, ctypes.c_int]
PROT_NONE, PROT_READ = 0, 1
page = mmap.PAGESIZE


def guarded(pages):
    # `pages` usable pages followed by an inaccessible one.
    memory = mmap.mmap(-1, (pages + 1) * page)
    address = ctypes.addressof(ctypes.c_char.from_buffer(memory))
    assert libc.mprotect(address + pages * page, page, PROT_NONE) == 0
    return memory, address


memory, address = guarded(1)
image = np.frombuffer(memory, np.uint8, count=page).reshape(-1, 64)  # ends where the page ends
image[:] = np.random.default_rng(int(sys.argv[1])).integers(0, 256, image.shape, dtype=np.uint8)
views = [image, image[10:], image[:, 3:40], image[5:, 20:21], image[::3, 50:], image[-1:, 7:]]
expected = [sightline.harris(np.ascontiguousarray(v), 5, backend="scalar") for v in views]
assert libc.mprotect(address, page, PROT_READ) == 0  # writing into the input faults too
out_memory, _ = guarded(16)
out_storage = np.frombuffer(out_memory, np.float32, count=16 * page // 4).reshape(-1, 128)
for backend in sightline.backends():
    for view, reference in zip(views, expected):
        for out in (None, out_storage[-view.shape[0]:, -view.shape[1]:]):
            result = sightline.harris(view, 5, backend=backend, out=out)
            same = np.array_equal(result.view(np.uint32), reference.view(np.uint32))
            assert same, (backend, view.shape, view.strides, out is None)
print("ok")
"""


def test_views_are_read_within_their_bytes_only(rng):
    # Views whose buffer ends right after their last pixel, followed by an inaccessible page, and
    # read-only; outputs likewise at the end of their buffer: any backend that touches bytes
    # outside the views (rows * stride), or writes the input, crashes the child process.
    seed = str(int(rng.integers(0, 2**31)))
    command = [sys.executable, "-c", GUARD_PAGE_SCRIPT, seed]
    done = subprocess.run(command, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and done.stdout.strip() == "ok", (
        f"exit {done.returncode}; stdout {done.stdout!r}; stderr {done.stderr[-2000:]!r}"
    )
