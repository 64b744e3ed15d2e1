"""pytest configuration: the seed and backends in the header, per-test rngs, global state restored."""

import os

import numpy as np
import pytest

import sightline
from sightline_testing import REQUIRE_OPENCL, SEED, seed_for


def pytest_report_header(config):
    try:
        device = sightline.opencl_device()
    except RuntimeError as e:
        device = f"none ({e})"
    return [
        f"sightline {sightline.__version__}: seed {SEED} (SIGHTLINE_TEST_SEED), "
        f"backends {sightline.backends()}, SIMD targets {sightline.simd_targets()}",
        f"OpenCL device: {device}; required: {REQUIRE_OPENCL}",
    ]


@pytest.fixture
def rng(request):
    """A generator seeded from SEED and the test id, so that one test reruns alone identically."""
    return np.random.default_rng(seed_for(request.node.nodeid))


@pytest.fixture(autouse=True)
def restore_process_state():
    """Every test leaves the SIMD target and the thread count as it found them."""
    yield
    sightline.set_simd_target(os.environ.get("SIGHTLINE_SIMD_TARGET") or "auto")
    sightline.set_num_threads(0)
