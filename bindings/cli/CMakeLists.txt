# The `sightline` command-line program. Its commands are a library of their own, so that
# `python3 -m sightline` runs the same code inside its interpreter (bindings/python/src/bind_cli.cpp).
find_package(CLI11 CONFIG REQUIRED)
add_library(sightline_cli_commands STATIC run.cpp command.cpp common.cpp campaign_command.cpp fly_command.cpp
  harris_command.cpp demo_image.cpp progress.cpp replay_command.cpp)
set_target_properties(sightline_cli_commands PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(sightline_cli_commands PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sightline_cli_commands PUBLIC sightline sightline_sim CLI11::CLI11)
target_compile_definitions(sightline_cli_commands PRIVATE SIGHTLINE_VERSION="${PROJECT_VERSION}"
  # Where `fly` looks for the Python package that draws the figures: the build tree, then the
  # installed package relative to the installed program.
  SIGHTLINE_BUILD_PYTHON_DIR="${CMAKE_BINARY_DIR}/python"
  SIGHTLINE_INSTALLED_PYTHON_DIR="../${SIGHTLINE_PYTHON_INSTALL_DIR}"
  SIGHTLINE_PYTHON_EXECUTABLE="${Python3_EXECUTABLE}")

add_executable(sightline_cli main.cpp)
set_target_properties(sightline_cli PROPERTIES OUTPUT_NAME sightline)
target_link_libraries(sightline_cli PRIVATE sightline_cli_commands)
install(TARGETS sightline_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
