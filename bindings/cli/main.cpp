// The `sightline` command line: the main job of the library on a built-in default or the user's data.
#include <cstdio>
#include <exception>

#include <CLI/CLI.hpp>

#include "harris_command.hpp"
#include "sightline/backend.hpp"
#include "sightline/types.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Sightline: vision-based obstacle avoidance for small UAVs"};
  app.require_subcommand(1);
  app.set_version_flag("--version", SIGHTLINE_VERSION);
  sightline::cli::HarrisCommand harris;
  CLI::App* harris_cmd = sightline::cli::add_harris_command(app, harris);
  CLI11_PARSE(app, argc, argv);
  try {
    if (harris_cmd->parsed()) return sightline::cli::run_harris_command(harris);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sightline: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
