# libsightline_sim: the closed-loop simulator above the core (scenarios, the Embree camera, the loop,
# run outputs). Nothing in core/, kernels/ or fallback/ includes it; yaml-cpp stays private to it.
# One object library per part, so each part's tests link only what they use.
find_package(yaml-cpp REQUIRED)
find_package(OpenCV 4.5 REQUIRED COMPONENTS videoio imgcodecs)

set(_sim_include $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
function(sightline_sim_part name)
  add_library(${name} OBJECT ${ARGN})
  # core/src/embree: the library's Embree owners (internal to the library and this simulator).
  target_include_directories(${name} PUBLIC ${_sim_include} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src
                             ${PROJECT_SOURCE_DIR}/core/src/embree)
  target_link_libraries(${name} PUBLIC sightline PRIVATE yaml-cpp embree TBB::tbb)
endfunction()

sightline_sim_part(sightline_sim_world src/world.cpp)
sightline_sim_part(sightline_sim_scenario src/scenario.cpp src/scenario_json.cpp src/yaml_fields.cpp src/json_text.cpp)
sightline_sim_part(sightline_sim_renderer src/renderer.cpp src/scene.cpp src/texture.cpp)
sightline_sim_part(sightline_sim_flight src/flight.cpp src/run_files.cpp src/video_file.cpp src/overlay.cpp src/scoring.cpp src/run_writer.cpp src/recording.cpp
  src/csv_reader.cpp)
# Recorded flights through the same pipeline (issue 12): telemetry, replay, the overhead map.
sightline_sim_part(sightline_sim_replay src/telemetry.cpp src/replay.cpp src/overhead_map.cpp)
# The texture is evaluated 16 lanes at a time; GCC vectorises that loop only without trapping math.
# The renderer is not a kernel held to the reference, so this does not touch bit-exactness; its
# output still depends on nothing but the scenario (no threads, no clock).
set_source_files_properties(src/texture.cpp PROPERTIES COMPILE_OPTIONS "-fno-trapping-math")

add_library(sightline_sim SHARED
  $<TARGET_OBJECTS:sightline_sim_world> $<TARGET_OBJECTS:sightline_sim_scenario>
  $<TARGET_OBJECTS:sightline_sim_renderer> $<TARGET_OBJECTS:sightline_sim_flight>
  $<TARGET_OBJECTS:sightline_sim_replay>)
add_library(sightline::sim ALIAS sightline_sim)
target_include_directories(sightline_sim PUBLIC ${_sim_include})
target_link_libraries(sightline_sim PUBLIC sightline PRIVATE yaml-cpp embree TBB::tbb opencv_videoio opencv_imgcodecs)
target_compile_definitions(sightline_sim PRIVATE SIGHTLINE_VERSION="${PROJECT_VERSION}")
target_compile_definitions(sightline_sim_flight PRIVATE SIGHTLINE_VERSION="${PROJECT_VERSION}")
target_compile_definitions(sightline_sim_replay PRIVATE SIGHTLINE_VERSION="${PROJECT_VERSION}")
set_target_properties(sightline_sim PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})

install(TARGETS sightline_sim EXPORT sightline-targets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/sightline/sim DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sightline)
