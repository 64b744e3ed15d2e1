# Google Benchmark programs: every Sightline backend side by side with OpenCV in one binary.
# Run them with scripts/bench.sh (JSON to build/bench-results/ or --out DIR, a markdown table on
# stdout).
find_package(benchmark REQUIRED)

add_executable(sightline_bench harris_bench.cpp)
target_include_directories(sightline_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# Our own main(): the SIMD targets are only known at run time, so benchmarks are registered there.
target_link_libraries(sightline_bench PRIVATE sightline ${OpenCV_LIBS} benchmark::benchmark)

# Correlation search (per backend and SIMD target, against cv::matchTemplate), selection, track().
add_executable(sightline_bench_tracking tracking_bench.cpp)
# The project root too: the selection rows compare with the former algorithm, kept with the tests.
target_include_directories(sightline_bench_tracking PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR})
target_link_libraries(sightline_bench_tracking PRIVATE sightline ${OpenCV_LIBS} opencv_video benchmark::benchmark)

# Clustering, terrain ray casts, triangulation.
add_executable(sightline_bench_mapping mapping_bench.cpp)
target_link_libraries(sightline_bench_mapping PRIVATE sightline benchmark::benchmark)

# The simulator's synthetic camera (Embree, procedural texture): ms per 640x480 frame.
add_executable(sightline_render_bench render_bench.cpp)
target_link_libraries(sightline_render_bench PRIVATE sightline_sim_world sightline_sim_renderer embree TBB::tbb benchmark::benchmark)

# The closed loop's vision front end on rendered frames, beside one built from OpenCV calls.
find_package(OpenCV 4.5 REQUIRED COMPONENTS video)
# allocation_counter.cpp interposes malloc in the executable: the frame call's allocations per frame.
add_executable(sightline_bench_loop loop_bench.cpp allocation_counter.cpp)
target_include_directories(sightline_bench_loop PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sightline_bench_loop PRIVATE sightline_sim ${OpenCV_LIBS} opencv_video benchmark::benchmark)
# How cost grows with frame size (Harris, selection) and feature count (tracking), beside OpenCV.
add_executable(sightline_bench_scaling scaling_bench.cpp)
target_include_directories(sightline_bench_scaling PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sightline_bench_scaling PRIVATE sightline ${OpenCV_LIBS} opencv_video benchmark::benchmark)

# CTest runs two of its rows briefly: each must map the building, and the two must do comparable work.
if(SIGHTLINE_TESTS)
  add_test(NAME bench_loop COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/bench/loop_check.py
           $<TARGET_FILE:sightline_bench_loop> ${CMAKE_BINARY_DIR}/bench-loop-check)
endif()
