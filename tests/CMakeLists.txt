find_package(GTest REQUIRED)

# Every test runs against PoCL's CPU device when there is no GPU, with kernel caches kept in the
# build tree (nothing is written to $HOME).
set(SIGHTLINE_TEST_ENV
  "OPENCV_OPENCL_DEVICE=${SIGHTLINE_TEST_OPENCL_DEVICE}"
  "POCL_CACHE_DIR=${CMAKE_BINARY_DIR}/cache/pocl"
  "OPENCV_OPENCL_CACHE_DIR=${CMAKE_BINARY_DIR}/cache/opencv"
  "SIGHTLINE_REQUIRE_OPENCL=${SIGHTLINE_REQUIRE_OPENCL}")

# OpenCV and PoCL fall back to ~/.cache when a cache folder is missing: make them.
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/cache/pocl ${CMAKE_BINARY_DIR}/cache/opencv)

set(SIGHTLINE_TEST_ENV_NO_DEVICE ${SIGHTLINE_TEST_ENV})
list(FILTER SIGHTLINE_TEST_ENV_NO_DEVICE EXCLUDE REGEX "^OPENCV_OPENCL_DEVICE=")

add_executable(sightline_tests
  cpp/harris_test.cpp
  cpp/backend_test.cpp
  cpp/opencl_runtime_test.cpp
  cpp/correlation_test.cpp
  cpp/selection_test.cpp
  cpp/tracking_test.cpp
  cpp/geometry_test.cpp
  cpp/mapping_test.cpp
  cpp/guidance_test.cpp
  cpp/terrain_guard_test.cpp
  cpp/localization_test.cpp)
# The edges of every public entry point's input domain (issue 10).
target_sources(sightline_tests PRIVATE cpp/hardening_test.cpp)
target_include_directories(sightline_tests PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/core/src ${CMAKE_CURRENT_SOURCE_DIR}/cpp)
target_link_libraries(sightline_tests PRIVATE sightline GTest::gtest GTest::gtest_main)
# The selection test also runs the OpenCL pass on its own (core/src/opencl).
if(SIGHTLINE_OPENCL)
  target_compile_definitions(sightline_tests PRIVATE SIGHTLINE_HAVE_OPENCL CL_TARGET_OPENCL_VERSION=120)
endif()
# The test computes float64 oracles; keep its arithmetic literal too.
target_compile_options(sightline_tests PRIVATE ${SIGHTLINE_EXACT_FLAGS})

include(GoogleTest)
gtest_discover_tests(sightline_tests PROPERTIES ENVIRONMENT "${SIGHTLINE_TEST_ENV}" DISCOVERY_TIMEOUT 60)
# The same OpenCL runtime tests with OPENCV_OPENCL_DEVICE unset: OpenCV then looks for GPUs only, and
# the backend must find the CPU device (PoCL) by itself.
gtest_discover_tests(sightline_tests TEST_FILTER "OpenCLRuntime.*" TEST_SUFFIX ".no_device_env"
  PROPERTIES ENVIRONMENT "${SIGHTLINE_TEST_ENV_NO_DEVICE}" ENVIRONMENT_MODIFICATION "OPENCV_OPENCL_DEVICE=unset:"
  DISCOVERY_TIMEOUT 60)

if(SIGHTLINE_PYTHON)
  # The Dask campaigns run as their own test, beside the rest of pytest (ctest -j).
  add_test(NAME python
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python
            --ignore=${CMAKE_CURRENT_SOURCE_DIR}/python/test_campaign.py)
  add_test(NAME python_campaign
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python/test_campaign.py)
  set_tests_properties(python python_campaign PROPERTIES ENVIRONMENT
    "${SIGHTLINE_TEST_ENV};PYTHONPATH=${CMAKE_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1")
endif()

# The installed package works for a downstream project (find_package), the CLI and Python.
if(SIGHTLINE_PYTHON)
  set(SIGHTLINE_INSTALL_CHECK_PYTHON ${Python3_EXECUTABLE})
else()
  set(SIGHTLINE_INSTALL_CHECK_PYTHON "")
endif()
add_test(NAME install
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/check.sh ${CMAKE_BINARY_DIR} ${CMAKE_BINARY_DIR}/install-check
          "${SIGHTLINE_INSTALL_CHECK_PYTHON}")
set_tests_properties(install PROPERTIES ENVIRONMENT "${SIGHTLINE_TEST_ENV}" RUN_SERIAL TRUE)

# The main job end to end, and its error handling.
add_test(NAME cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/check.sh $<TARGET_FILE:sightline_cli> ${CMAKE_BINARY_DIR}/cli-check)
set_tests_properties(cli PROPERTIES ENVIRONMENT "${SIGHTLINE_TEST_ENV}")
# The closed loop end to end on the short scenario: accuracy targets, identical flights on every
# backend and on a rerun, bad scenarios rejected with nothing written.
add_test(NAME fly COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/fly_check.sh $<TARGET_FILE:sightline_cli> ${PROJECT_SOURCE_DIR}
         ${CMAKE_BINARY_DIR}/fly-check ${Python3_EXECUTABLE})
set_tests_properties(fly PROPERTIES ENVIRONMENT "${SIGHTLINE_TEST_ENV}")

# The kernel layer alone (no OpenCV, no core) on every SIMD target: the tests the ARM cross build runs.
add_subdirectory(kernels)

# The simulator's synthetic camera (Embree): geometry against the camera model, texture, determinism.
# The frame call's steady state allocates nothing: counted by interposing malloc in this executable,
# which a sanitizer (interposing it itself) rules out.
if(NOT SIGHTLINE_SANITIZE)
  add_executable(sightline_allocation_tests cpp/allocation_test.cpp ${PROJECT_SOURCE_DIR}/bench/allocation_counter.cpp)
  target_include_directories(sightline_allocation_tests PRIVATE ${PROJECT_SOURCE_DIR}/bench ${CMAKE_CURRENT_SOURCE_DIR}/cpp)
  target_link_libraries(sightline_allocation_tests PRIVATE sightline GTest::gtest GTest::gtest_main)
  gtest_discover_tests(sightline_allocation_tests PROPERTIES ENVIRONMENT "${SIGHTLINE_TEST_ENV}" DISCOVERY_TIMEOUT 60)
endif()

add_executable(sightline_sim_renderer_tests cpp/sim/renderer_test.cpp)
target_link_libraries(sightline_sim_renderer_tests PRIVATE sightline_sim_world sightline_sim_renderer embree TBB::tbb
  GTest::gtest GTest::gtest_main)
gtest_discover_tests(sightline_sim_renderer_tests PROPERTIES ENVIRONMENT "${SIGHTLINE_TEST_ENV}" DISCOVERY_TIMEOUT 60)

# The per-frame pipeline (sightline/pipeline.hpp) on rendered frames: its stages run by hand give the
# same bits, and a refused frame changes nothing.
add_executable(sightline_pipeline_tests cpp/sim/pipeline_test.cpp)
target_link_libraries(sightline_pipeline_tests PRIVATE sightline_sim GTest::gtest GTest::gtest_main)
gtest_discover_tests(sightline_pipeline_tests PROPERTIES ENVIRONMENT "${SIGHTLINE_TEST_ENV}" DISCOVERY_TIMEOUT 60)

# The simulator's scenario loader (YAML, errors, overrides, JSON round trip).
add_executable(sightline_sim_scenario_tests cpp/sim/scenario_test.cpp)
target_link_libraries(sightline_sim_scenario_tests PRIVATE sightline_sim_world sightline_sim_scenario yaml-cpp
  GTest::gtest GTest::gtest_main)
target_compile_definitions(sightline_sim_scenario_tests PRIVATE SIGHTLINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(sightline_sim_scenario_tests PROPERTIES ENVIRONMENT "${SIGHTLINE_TEST_ENV}")

# Recorded flights (issue 12): the inputs' readers in C++; the round trip fly --record -> replay end
# to end through the CLI (tests/cli/replay_check.sh) and Python (tests/python/test_replay.py).
add_executable(sightline_replay_tests cpp/replay/replay_test.cpp)
target_include_directories(sightline_replay_tests PRIVATE ${PROJECT_SOURCE_DIR}/core/sim/src)
target_link_libraries(sightline_replay_tests PRIVATE sightline_sim GTest::gtest GTest::gtest_main)
gtest_discover_tests(sightline_replay_tests PROPERTIES ENVIRONMENT "${SIGHTLINE_TEST_ENV}" DISCOVERY_TIMEOUT 60)
add_test(NAME replay COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/replay_check.sh $<TARGET_FILE:sightline_cli> ${PROJECT_SOURCE_DIR}
         ${CMAKE_BINARY_DIR}/replay-check ${Python3_EXECUTABLE})
set_tests_properties(replay PROPERTIES ENVIRONMENT "${SIGHTLINE_TEST_ENV}")
