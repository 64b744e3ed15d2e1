cmake_minimum_required(VERSION 3.25)
project(sightline VERSION 0.1.0 LANGUAGES CXX)

option(SIGHTLINE_OPENCL "Build the OpenCL backend (through OpenCV's cv::ocl)" ON)
option(SIGHTLINE_PYTHON "Build the Python module" ON)
option(SIGHTLINE_BENCH "Build the Google Benchmark programs" ON)
option(SIGHTLINE_TESTS "Build the tests" ON)
set(SIGHTLINE_TEST_OPENCL_DEVICE ":CPU:" CACHE STRING "OPENCV_OPENCL_DEVICE for the tests (empty: OpenCV's default)")
option(SIGHTLINE_REQUIRE_OPENCL "Tests fail (not skip) when the OpenCL backend is unavailable" ON)
option(SIGHTLINE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SIGHTLINE_FUZZ "Build the libFuzzer harnesses of tests/fuzz (clang)" OFF)
# Just the kernel layer (fallback/, kernels/simd/) and its bit-exactness tests, on Highway and
# GoogleTest alone: the cross build for ARM (scripts/test-arm64.sh) uses it.
option(SIGHTLINE_KERNELS_ONLY "Build only the kernels and their tests (no OpenCV, Embree, core)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Debian's interpreter has numpy and cv2; a pyenv shim on PATH does not.
set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter with numpy and cv2")

add_compile_options(-Wall -Wextra)
if(SIGHTLINE_SANITIZE)
  # Every report is fatal. clang's undefined group includes float-cast-overflow; GCC's has no such
  # check, so scripts/sanitize.sh builds with clang.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=all)
endif()
if(SIGHTLINE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SIGHTLINE_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Coverage instrumentation everywhere; only the harnesses link libFuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# Bit-exactness across backends (docs/architecture.md, "Bit-exactness across backends"): no
# floating-point contraction anywhere a kernel lives.
# GCC fuses by default on AArch64 as on x86 with FMA: the flag matters on every architecture.
set(SIGHTLINE_EXACT_FLAGS -ffp-contract=off -fno-fast-math)

if(SIGHTLINE_KERNELS_ONLY)
  find_package(HWY 1.0 REQUIRED)
  find_package(GTest REQUIRED)
  add_subdirectory(fallback)
  add_subdirectory(kernels)
  enable_testing()
  add_subdirectory(tests/kernels)
  return()
endif()

include(GNUInstallDirs)
# Installed programs and modules find libsightline beside them.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

find_package(OpenCV 4.5 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(HWY 1.0 REQUIRED)
find_package(TBB REQUIRED)
find_package(embree 3 REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(Threads REQUIRED)

add_subdirectory(fallback)
add_subdirectory(kernels)
add_subdirectory(core)
add_subdirectory(bindings)

if(SIGHTLINE_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SIGHTLINE_BENCH)
  add_subdirectory(bench)
endif()
if(SIGHTLINE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# Package config for find_package(sightline).
include(CMakePackageConfigHelpers)
install(EXPORT sightline-targets NAMESPACE sightline:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sightline)
configure_package_config_file(cmake/sightline-config.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/sightline-config.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sightline)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/sightline-config-version.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/sightline-config.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/sightline-config-version.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sightline)
