// Pieces the subcommands share: image loading, the environment report, wall-clock timing.
#pragma once

#include <chrono>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sightline/backend.hpp"

namespace sightline::cli {

using Clock = std::chrono::steady_clock;

inline double ms_between(Clock::time_point start, Clock::time_point end) {
  return std::chrono::duration<double, std::milli>(end - start).count();
}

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

// The folder holding the `sightline` Python package (the build tree's, else the one installed
// beside this program), or empty when there is none.
std::filesystem::path python_package_folder();

std::string join(const std::vector<std::string>& items, const std::string& separator = " ");

}  // namespace sightline::cli
