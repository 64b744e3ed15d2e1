#include "run_writer.hpp"

#include <cctype>
#include <cstdio>
#include <numbers>

#include "json_text.hpp"
#include "overlay.hpp"
#include "sightline/io.hpp"

namespace sightline::sim::detail {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

}  // namespace

RunWriter::RunWriter(RunWriterOptions options)
    : options_(std::move(options)), cylinders_(cylinder_columns()), decisions_(decision_columns()) {
  if (!options_.out_dir.empty() && options_.video)
    video_ = std::make_unique<OverlayVideo>(options_.out_dir / "overlay.mp4", options_.frame_size,
                                            options_.frame_rate);
}

std::vector<std::string> RunWriter::cylinder_columns() {
  return {"frame",    "time",   "label", "count",  "center_n",
          "center_e", "radius", "top",   "bottom", "avoided"};
}

std::vector<std::string> RunWriter::decision_columns() {
  return {"frame",
          "time",
          "mode",
          "command_course",
          "command_altitude",
          "command_airspeed",
          "target_waypoint",
          "obstacle_label",
          "obstacle_n",
          "obstacle_e",
          "obstacle_radius",
          "direction",
          "orbit_radius",
          "cannot_avoid"};
}

RunEvent RunWriter::frame(const FramePipeline& pipeline, const cv::Mat& image) {
  const FrameResult& r = pipeline.last();
  cylinder_rows(r);
  RunEvent event;
  if (pipeline.guided()) {
    guided_ = true;
    decision_row(pipeline);
    event.avoiding = r.avoidance->avoiding;
    // A change of mode, or a new avoidance handed over from the one before (another obstacle).
    event.changed =
        event.avoiding != was_avoiding_ || (event.avoiding && r.avoidance->episode != episode_);
    was_avoiding_ = event.avoiding;
    episode_ = r.avoidance->episode;
  }
  if (video_ && video_->available()) video_->write(overlay(pipeline, image));
  if (options_.progress) {
    FlightProgress p;
    p.frame = r.frame;
    p.time = r.time;
    p.avoiding = event.avoiding;
    p.event = event.changed;
    p.message = !pipeline.guided()              ? "no waypoints: mapping only"
                : !r.avoidance->terrain.empty() ? r.avoidance->terrain
                : event.avoiding                ? r.avoidance->message
                : r.frame > 0 && event.changed  ? options_.resumed_message
                                                : "following the waypoint path";
    options_.progress(p);
  }
  return event;
}

void RunWriter::cylinder_rows(const FrameResult& r) {
  const std::string frame = std::to_string(r.frame), time = number(r.time);
  for (const Cylinder& c : r.map.cylinders) {
    const bool avoided = r.avoided_label && c.label == *r.avoided_label;
    cylinders_.row({frame, time, std::to_string(c.label), std::to_string(c.count),
                    number(c.centre.x()), number(c.centre.y()), number(c.radius), number(-c.top),
                    c.floor ? number(-*c.floor) : "", avoided ? "1" : "0"});
  }
}

// Angles in degrees; the obstacle columns are empty while following the path.
void RunWriter::decision_row(const FramePipeline& pipeline) {
  const FrameResult& r = pipeline.last();
  if (!r.command) return;
  const AvoidanceStatus& s = *r.avoidance;
  const VehicleCommand& c = *r.command;
  const bool obstacle = s.avoiding && s.obstacle;
  decisions_.row({std::to_string(r.frame), number(r.time), s.mode(), number(c.course * kDeg),
                  number(c.altitude), number(c.airspeed),
                  std::to_string(pipeline.manager().follower().target_index()),
                  obstacle ? std::to_string(s.obstacle->label) : "",
                  obstacle ? number(s.obstacle->centre.x()) : "",
                  obstacle ? number(s.obstacle->centre.y()) : "",
                  obstacle ? number(s.obstacle->radius) : "",
                  s.avoiding ? std::to_string(s.direction) : "",
                  s.avoiding ? number(s.orbit_radius) : "", s.cannot_avoid ? "1" : "0"});
}

cv::Mat RunWriter::overlay(const FramePipeline& pipeline, const cv::Mat& image) const {
  const FrameResult& r = pipeline.last();
  std::vector<int> located_ids;
  located_ids.reserve(r.map.points.size());
  for (const MapPoint& p : r.map.points) located_ids.push_back(p.id);
  const bool avoiding = r.avoidance && r.avoidance->avoiding;
  OverlayContent content;
  content.tracks = &pipeline.tracker().tracks();
  content.located_ids = &located_ids;
  if (avoiding) content.cylinder = r.avoidance->obstacle;
  // The mode in capitals when the command is not plain following ("AVOIDING", "CLIMBING",
  // "TURNING" away from the terrain), so a frame says what the vehicle is doing.
  std::string mode = r.avoidance ? r.avoidance->mode() : "following";
  if (mode != "following")
    for (char& c : mode) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  char caption[160];
  std::snprintf(caption, sizeof caption, "t %.2f s  %s  tracks %zu  map %zu", r.time, mode.c_str(),
                r.tracks.size(), r.map.points.size());
  content.caption = caption;
  const PipelineConfig& config = pipeline.config();
  return draw_overlay(image, content, config.camera, pipeline.reported(), config.gimbal);
}

std::string RunWriter::video_state() const {
  return !video_ ? "off" : video_->available() ? "overlay.mp4" : video_->reason();
}

void RunWriter::finish(const std::vector<std::pair<std::string, std::string>>& files,
                       const std::string& summary_json) {
  const std::filesystem::path& dir = options_.out_dir;
  if (dir.empty()) return;
  for (const auto& [name, text] : files) write_file_atomically(dir / name, text);
  write_file_atomically(dir / "cylinders.csv", cylinders_.text());
  if (guided_) write_file_atomically(dir / "decisions.csv", decisions_.text());
  if (video_) video_->finish();
  write_file_atomically(dir / "summary.json",
                        summary_json);  // last: its presence marks a complete run
}

}  // namespace sightline::sim::detail
