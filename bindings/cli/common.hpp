// Pieces the subcommands share: image loading, the environment report, wall-clock timing.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sightline/backend.hpp"

namespace sightline::cli {

// Median wall time of fn in milliseconds, after one untimed warm-up call (kernel builds, caches).
double median_ms(int repeat, const std::function<void()>& fn);

// An 8-bit gray image from any file OpenCV reads; an Error names a missing or unreadable file.
cv::Mat load_image(const std::string& path);

// "scalar,simd" or "all" -> backends (unknown or unavailable names: an Error listing the valid
// ones).
std::vector<Backend> chosen_backends(const std::string& list);

// The lines that say what this machine runs: threads, backends (and what auto picks), SIMD targets,
// the OpenCL device. Each line starts with two spaces.
std::string environment_report();

// The one hand-off from this program to the Python package, which draws the figures (`fly`) and
// runs campaigns on Dask (`campaign`): the folder holding the `sightline` package (the build
// tree's, else the one installed beside this program; empty when there is none) and the interpreter
// to run it with (the one found at build time). `python3 -m sightline`, which runs this program
// inside its own interpreter, sets both to itself.
struct PythonHandOff {
  std::filesystem::path package;
  std::string executable;
};
PythonHandOff python_hand_off();
void set_python_hand_off(PythonHandOff hand_off);
std::filesystem::path python_package_folder();  // python_hand_off().package

// The whole program: parses argv (argv[0] the program's name) and runs the subcommand. Returns
// the exit code: 0 success, 1 internal error, 2 bad input (nothing written).
int run(int argc, char** argv);

std::string join(const std::vector<std::string>& items, const std::string& separator = " ");

}  // namespace sightline::cli
