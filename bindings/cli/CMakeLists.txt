# The `sightline` command-line program.
find_package(CLI11 CONFIG REQUIRED)
add_executable(sightline_cli main.cpp harris_command.cpp demo_image.cpp)
set_target_properties(sightline_cli PROPERTIES OUTPUT_NAME sightline)
target_link_libraries(sightline_cli PRIVATE sightline CLI11::CLI11)
target_compile_definitions(sightline_cli PRIVATE SIGHTLINE_VERSION="${PROJECT_VERSION}")
install(TARGETS sightline_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
