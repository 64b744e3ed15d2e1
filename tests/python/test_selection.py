"""select_features(backend=...): every backend and SIMD target picks the same features, bit for bit."""

import numpy as np
import pytest

import sightline
from sightline_testing import natural_image


def test_select_features_is_the_same_on_every_backend_target_and_thread_count(rng):
    response = sightline.harris(natural_image(rng, 240, 320))
    expected = sightline.select_features(response, backend="scalar", max_features=500, min_distance=4)
    assert len(expected) > 50
    for backend in sightline.backends():
        targets = sightline.simd_targets() if backend == "simd" else ["auto"]
        for target in targets:
            sightline.set_simd_target(target)
            for threads in (1, 2, 3):
                sightline.set_num_threads(threads)
                f = sightline.select_features(response, backend=backend, max_features=500, min_distance=4)
                assert np.array_equal(f, expected), (backend, target, threads)
    sightline.set_simd_target("auto")


def test_select_features_backend_names():
    response = np.zeros((20, 20), np.float32)
    with pytest.raises(ValueError, match="backend"):
        sightline.select_features(response, backend="gpu")
    if "opencl" not in sightline.backends():
        with pytest.raises(RuntimeError, match="select_features"):
            sightline.select_features(response, backend="opencl")
