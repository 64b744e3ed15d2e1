// `sightline harris [image]`: the Harris response on every backend, checked bit for bit against the
// reference, timed beside cv::cornerHarris, and written as a heat map.
#pragma once

#include <string>
#include <vector>

#include "command.hpp"

namespace sightline::cli {

class HarrisCommand final : public Command {
 public:
  std::string name() const override { return "harris"; }
  std::string description() const override {
    return "Harris corner response on every backend: bit-agreement check, timings beside "
           "cv::cornerHarris, and a PNG heat map";
  }
  void add_options(CLI::App& app) override;
  int run() override;  // 0 when every backend agrees with the reference, else 1

 private:
  std::string image_;  // empty: the built-in scene
  int block_size_ = 3;
  double k_ = 0.04;
  std::string border_ = "reflect101";
  std::vector<int> roi_;  // x y width height, or empty
  int repeat_ = 20;
  int threads_ = 0;                    // 0: all hardware threads
  std::string output_ = "harris.png";  // empty: no heat map
  std::string backends_ = "all";       // comma-separated backend names, or "all"
};

}  // namespace sightline::cli
