# libFuzzer harnesses (SIGHTLINE_FUZZ=ON, clang only): scripts/fuzz.sh builds and runs them, with
# the seed corpus in corpus/<harness>/ and every crash found kept in regressions/<harness>/.
set(_fuzz_harnesses mesh_fuzz heightmap_fuzz kernels_fuzz)
foreach(h IN LISTS _fuzz_harnesses)
  add_executable(${h} ${h}.cpp)
  target_link_libraries(${h} PRIVATE sightline)
endforeach()
add_executable(scenario_fuzz scenario_fuzz.cpp)
target_link_libraries(scenario_fuzz PRIVATE sightline_sim)
foreach(h IN LISTS _fuzz_harnesses ITEMS scenario_fuzz)
  target_include_directories(${h} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_options(${h} PRIVATE -fsanitize=fuzzer)
endforeach()
