// `sightline fly [scenario.yaml]`: the main job, a closed-loop flight with the Embree-rendered
// camera, its outputs in a run folder, and the figures when matplotlib is there.
#pragma once

#include <string>
#include <vector>

#include "command.hpp"

namespace sightline::cli {

class FlyCommand final : public Command {
 public:
  std::string name() const override { return "fly"; }
  std::string description() const override {
    return "Fly a scenario in closed loop: rendered camera, tracking, mapping, avoidance; writes "
           "summary.json, CSV tables, an overlay video and figures";
  }
  void add_options(CLI::App& app) override;
  int run() override;  // 0 for a completed flight (collision or not)

 private:
  std::string scenario_;          // empty: the built-in default (the reference paper's experiment)
  std::string out_;               // empty: runs/<scenario>-<time>/
  std::vector<std::string> set_;  // key.path=value overrides
  std::string record_;            // non-empty: write the flight as a recording there
  std::string backend_ = "auto";
  int threads_ = 0;
  bool no_video_ = false;
  bool no_figures_ = false;
  bool quiet_ = false;
};

}  // namespace sightline::cli
