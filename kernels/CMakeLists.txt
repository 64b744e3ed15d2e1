# Accelerated kernels: SIMD (Highway, every target compiled, dispatched at run time) and OpenCL C.
add_library(sightline_simd OBJECT simd/harris_simd.cpp simd/correlation_simd.cpp simd/selection_simd.cpp simd/peak_simd.cpp
  simd/targets.cpp)
target_include_directories(sightline_simd PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
# Every attainable target (so each can be forced and tested), AVX3_DL included; never -march=native.
# On AArch64 that is NEON, SVE, SVE2, SVE_256, SVE2_128 and EMU128 (Highway 1.0.3).
target_compile_definitions(sightline_simd PUBLIC HWY_COMPILE_ALL_ATTAINABLE HWY_WANT_AVX3_DL)
target_compile_options(sightline_simd PRIVATE ${SIGHTLINE_EXACT_FLAGS})
target_link_libraries(sightline_simd PUBLIC hwy::hwy)
if(SIGHTLINE_KERNELS_ONLY)
  return()  # the OpenCL C sources belong to the core's OpenCL backend
endif()

# OpenCL C sources, embedded as strings into generated C++ (like OpenCV's cl2cpp).
set(SIGHTLINE_CL_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/opencl/harris.cl
                         ${CMAKE_CURRENT_SOURCE_DIR}/opencl/correlation.cl
                         ${CMAKE_CURRENT_SOURCE_DIR}/opencl/selection.cl)
# A list cannot pass through a command line intact: '|' separates the files for the script.
string(REPLACE ";" "|" SIGHTLINE_CL_SOURCES_ARG "${SIGHTLINE_CL_SOURCES}")
set(SIGHTLINE_CL_GENERATED ${CMAKE_CURRENT_BINARY_DIR}/opencl_sources.cpp)
add_custom_command(OUTPUT ${SIGHTLINE_CL_GENERATED}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${SIGHTLINE_CL_GENERATED} "-DSOURCES=${SIGHTLINE_CL_SOURCES_ARG}"
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_opencl.cmake
  DEPENDS ${SIGHTLINE_CL_SOURCES} ${PROJECT_SOURCE_DIR}/cmake/embed_opencl.cmake
  COMMENT "Embedding OpenCL kernels"
  VERBATIM)
add_library(sightline_opencl_sources OBJECT ${SIGHTLINE_CL_GENERATED})
target_include_directories(sightline_opencl_sources PRIVATE ${PROJECT_SOURCE_DIR})
