// `sightline harris [image]`: the Harris response on every backend, checked bit for bit against the
// reference, timed beside cv::cornerHarris, and written as a heat map.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "sightline/harris.hpp"

namespace sightline::cli {

struct HarrisCommand {
  std::string image;                 // empty: the built-in scene
  int block_size = 3;
  double k = 0.04;
  std::string border = "reflect101";
  std::vector<int> roi;              // x y width height, or empty
  int repeat = 20;
  int threads = 0;                   // 0: all hardware threads
  std::string output = "harris.png"; // empty: no heat map
  std::string backends = "all";      // comma-separated backend names, or "all"
};

// Adds the subcommand to app; the returned options are filled in when it parses.
CLI::App* add_harris_command(CLI::App& app, HarrisCommand& options);

// Runs it; returns the process exit code (0 when every backend agrees with the reference).
int run_harris_command(const HarrisCommand& options);

}  // namespace sightline::cli
