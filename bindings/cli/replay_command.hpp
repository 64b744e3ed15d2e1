// `sightline replay VIDEO TELEMETRY --calibration CAL.yaml ...`: a recorded flight through the
// pipeline (sightline/sim/replay.hpp; formats in docs/telemetry.md).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "command.hpp"

namespace sightline::cli {

class ReplayCommand final : public Command {
 public:
  std::string name() const override { return "replay"; }
  std::string description() const override {
    return "Replay a recorded flight (video, telemetry CSV or PX4 ulog2csv folder, OpenCV "
           "calibration): "
           "features, cylinders and the avoidance decisions it would have made";
  }
  void add_options(CLI::App& app) override;
  int run() override;

 private:
  std::string video_, telemetry_, calibration_, mount_, terrain_, waypoints_, settings_, out_;
  std::vector<std::string> set_;
  std::optional<double> fps_;
  double time_offset_ = 0;
  std::vector<double> origin_;
  std::string backend_ = "auto";
  int threads_ = 0;
  bool no_video_ = false;
  bool quiet_ = false;
};

}  // namespace sightline::cli
