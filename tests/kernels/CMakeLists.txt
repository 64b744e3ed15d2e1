# Bit-exactness of the kernel layer alone (fallback/ + kernels/simd/) on every compiled SIMD target,
# on GoogleTest only: no OpenCV, no core. Built by the main build and by SIGHTLINE_KERNELS_ONLY (the
# cross build of scripts/test-arm64.sh, where CMAKE_CROSSCOMPILING_EMULATOR runs it under qemu).
add_executable(sightline_kernel_tests harris_kernel_test.cpp correlation_kernel_test.cpp selection_kernel_test.cpp peak_kernel_test.cpp
  targets_test.cpp)
target_link_libraries(sightline_kernel_tests PRIVATE sightline_fallback sightline_simd GTest::gtest GTest::gtest_main)
# The test's own float arithmetic (k, thresholds) stays literal too.
target_compile_options(sightline_kernel_tests PRIVATE ${SIGHTLINE_EXACT_FLAGS})
if(NOT CMAKE_CROSSCOMPILING)
  include(GoogleTest)
  gtest_discover_tests(sightline_kernel_tests DISCOVERY_TIMEOUT 60)
endif()
