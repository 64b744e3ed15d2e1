# libsightline: the public API, the backend registry and the pipeline, with the kernels linked in.
set(SIGHTLINE_CORE_SOURCES src/backend.cpp src/parallel.cpp src/io.cpp src/parameters.cpp src/pipeline.cpp
    src/geometry/geometry.cpp src/geometry/localization.cpp src/guidance/vehicle_model.cpp src/guidance/waypoint_follower.cpp src/guidance/orbit_controller.cpp src/guidance/avoidance_manager.cpp src/guidance/terrain_guard.cpp src/mapping/clustering.cpp src/mapping/cylinders.cpp src/mapping/mesh_io.cpp src/mapping/terrain.cpp src/embree/embree_scene.cpp
    src/vision/harris.cpp src/vision/selection.cpp src/vision/correlation.cpp src/vision/subpixel.cpp src/vision/refine.cpp src/vision/track.cpp
    src/vision/tracker.cpp)
if(SIGHTLINE_OPENCL)
  list(APPEND SIGHTLINE_CORE_SOURCES src/opencl/runtime.cpp src/vision/harris_opencl.cpp src/vision/selection_opencl.cpp src/vision/correlation_opencl.cpp
       $<TARGET_OBJECTS:sightline_opencl_sources>)
endif()

add_library(sightline SHARED ${SIGHTLINE_CORE_SOURCES}
  $<TARGET_OBJECTS:sightline_fallback> $<TARGET_OBJECTS:sightline_simd>)
add_library(sightline::sightline ALIAS sightline)
# The refinement is shared by every backend with a documented order of float operations.
set_source_files_properties(src/vision/refine.cpp PROPERTIES COMPILE_OPTIONS "${SIGHTLINE_EXACT_FLAGS}"
  COMPILE_DEFINITIONS "HWY_COMPILE_ALL_ATTAINABLE;HWY_WANT_AVX3_DL")
# The public headers use C++20 (defaulted comparisons, std::span): consumers need it too.
target_compile_features(sightline PUBLIC cxx_std_20)
# sightline/types.hpp re-exports fallback/kernel_types.hpp: the project root finds it in the build
# tree, the copy installed beside types.hpp in an installed one (fallback/CMakeLists.txt).
target_include_directories(sightline
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/src)
# OpenCV's headers warn under C++20 (deprecated enum arithmetic); treat them as system headers.
target_include_directories(sightline SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(sightline PUBLIC ${OpenCV_LIBS} Eigen3::Eigen PRIVATE hwy::hwy TBB::tbb embree tinyobjloader::tinyobjloader Threads::Threads)
if(SIGHTLINE_OPENCL)
  target_compile_definitions(sightline PRIVATE SIGHTLINE_HAVE_OPENCL CL_TARGET_OPENCL_VERSION=120)
endif()
set_target_properties(sightline PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})

install(TARGETS sightline EXPORT sightline-targets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/sightline DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

add_subdirectory(sim)
