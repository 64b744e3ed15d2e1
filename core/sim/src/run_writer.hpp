// What every run writes the same way, a simulated flight and a replayed one alike: cylinders.csv
// and decisions.csv row by row, the overlay video, the progress line with its avoidance events;
// then the run's own tables and summary.json (last: its presence marks a complete run). Private to
// the simulator.
#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "run_files.hpp"
#include "sightline/pipeline.hpp"
#include "sightline/sim/flight.hpp"
#include "video_file.hpp"

namespace sightline::sim::detail {

struct RunWriterOptions {
  std::filesystem::path out_dir;  // empty: write nothing (rows are still kept)
  bool video = true;
  cv::Size frame_size;  // of the overlay video
  double frame_rate = 30;
  std::function<void(const FlightProgress&)> progress;  // called every frame
  // The progress message when an avoidance ends: a live flight resumes following, a replay only
  // says that it would.
  std::string resumed_message = "path clear: resumed waypoint following";
};

// This frame's avoidance mode, and whether it changed.
struct RunEvent {
  bool avoiding = false;
  bool changed = false;
};

class RunWriter {
 public:
  explicit RunWriter(RunWriterOptions options);

  // After each FramePipeline::process: its rows, its overlay frame and its progress line.
  RunEvent frame(const FramePipeline& pipeline, const cv::Mat& image);

  // "off", "overlay.mp4", or why the video could not be written (for summary.json).
  std::string video_state() const;
  // Writes `files` (name, text) and this writer's tables into the output folder, finishes the video
  // and writes summary.json last. Without an output folder it writes nothing.
  void finish(const std::vector<std::pair<std::string, std::string>>& files,
              const std::string& summary_json);

  static std::vector<std::string> cylinder_columns();
  static std::vector<std::string> decision_columns();

 private:
  void cylinder_rows(const FrameResult& r);
  void decision_row(const FramePipeline& pipeline);
  cv::Mat overlay(const FramePipeline& pipeline, const cv::Mat& image) const;

  RunWriterOptions options_;
  CsvTable cylinders_, decisions_;
  bool guided_ = false;
  bool was_avoiding_ = false;
  int episode_ = 0;  // the avoidance episode of the last frame (AvoidanceStatus::episode)
  std::unique_ptr<OverlayVideo> video_;
};

}  // namespace sightline::sim::detail
