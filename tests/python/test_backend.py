"""The backend registry as Python sees it: names, SIMD targets, OpenCL device, threads, errors."""

import os
import subprocess
import sys

import numpy as np
import pytest

import sightline
from sightline_testing import REQUIRE_OPENCL, opencl_available


def test_backends_lists_concrete_backends_in_order():
    names = sightline.backends()
    assert names[:2] == ["scalar", "simd"]
    assert names in (["scalar", "simd"], ["scalar", "simd", "opencl"])


def test_opencl_is_there_when_required():
    if REQUIRE_OPENCL:
        assert opencl_available(), f"SIGHTLINE_REQUIRE_OPENCL=ON but: {sightline.opencl_unavailable_reason()}"
    elif not opencl_available():
        pytest.skip(f"OpenCL unavailable: {sightline.opencl_unavailable_reason()}")
    device = sightline.opencl_device()
    assert isinstance(device, str) and device.strip()
    assert sightline.opencl_unavailable_reason() == ""


def test_unavailable_opencl_raises_runtime_error_with_the_reason():
    if opencl_available():
        pytest.skip("OpenCL is available here")
    reason = sightline.opencl_unavailable_reason()
    assert reason
    with pytest.raises(RuntimeError, match="OpenCL") as info:
        sightline.opencl_device()
    assert isinstance(info.value, sightline.BackendUnavailableError)
    with pytest.raises(sightline.BackendUnavailableError, match="opencl"):
        sightline.harris(np.zeros((4, 4), np.uint8), backend="opencl")


def test_error_classes():
    assert issubclass(sightline.Error, ValueError)
    assert issubclass(sightline.BackendUnavailableError, sightline.Error)
    assert issubclass(sightline.BackendUnavailableError, RuntimeError)


def test_simd_targets_can_each_be_forced_and_auto_restores_the_best():
    targets = sightline.simd_targets()
    assert targets and len(set(targets)) == len(targets)
    for target in targets:
        sightline.set_simd_target(target)
        assert sightline.simd_target() == target
    sightline.set_simd_target("auto")
    if not os.environ.get("SIGHTLINE_SIMD_TARGET"):
        assert sightline.simd_target() == targets[0]
    sightline.set_simd_target(targets[-1])
    sightline.set_simd_target("")
    if not os.environ.get("SIGHTLINE_SIMD_TARGET"):
        assert sightline.simd_target() == targets[0]


def test_unknown_simd_target_is_a_value_error_listing_the_targets():
    before = sightline.simd_target()
    with pytest.raises(ValueError, match="no_such_target") as info:
        sightline.set_simd_target("no_such_target")
    assert isinstance(info.value, sightline.Error)
    assert sightline.simd_targets()[0] in str(info.value)
    assert sightline.simd_target() == before


def test_num_threads_round_trip():
    default = sightline.num_threads()
    assert default >= 1
    for n in (1, 2, 3):
        sightline.set_num_threads(n)
        assert sightline.num_threads() == n
    sightline.set_num_threads(0)
    assert sightline.num_threads() == default


def test_every_public_name_is_documented():
    for name in sightline.__all__:
        value = getattr(sightline, name)
        if name == "__version__":
            assert isinstance(value, str) and value
            continue
        assert (value.__doc__ or "").strip(), f"sightline.{name} has no docstring"
    assert sightline.cv2compat.cornerHarris.__doc__.strip()


def test_package_ships_stubs_and_py_typed():
    package = os.path.dirname(sightline.__file__)
    for name in ("__init__.pyi", "py.typed"):
        assert os.path.isfile(os.path.join(package, name)), name
    stub = open(os.path.join(package, "__init__.pyi"), encoding="utf-8").read()
    for name in sightline.__all__:
        if name not in ("__version__", "cv2compat"):
            assert name in stub, f"{name} missing from __init__.pyi"


def test_import_does_not_need_cv2_and_cv2compat_loads_lazily():
    code = (
        "import sys, sightline\n"
        "assert 'cv2' not in sys.modules, 'import sightline imported cv2'\n"
        "assert 'cv2compat' in dir(sightline)\n"
        "assert callable(sightline.cv2compat.cornerHarris)\n"
        "assert 'cv2' in sys.modules\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, env=dict(os.environ), timeout=120)
