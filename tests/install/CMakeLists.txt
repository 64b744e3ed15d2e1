# A downstream project that finds an installed Sightline (the core and the simulator): run by
# tests/install/check.sh.
cmake_minimum_required(VERSION 3.25)
project(sightline_consumer LANGUAGES CXX)
find_package(sightline 0.1 REQUIRED)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE sightline::sightline sightline::sightline_sim)
