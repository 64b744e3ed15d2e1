// The run's files: a small JSON builder, CSV tables, the overlay video. Private to the simulator.
#pragma once

#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

namespace cv {
class VideoWriter;
}

#include "sightline/geometry.hpp"
#include "sightline/mapping.hpp"
#include "sightline/tracking.hpp"

namespace sightline::sim::detail {

// Numbers as JSON/CSV text: shortest round-trip form ("%.17g" trimmed), "null" / "" for non-finite.
std::string number(double value);
std::string json_string(std::string_view text);  // a JSON string literal

// A JSON object built in insertion order; values are raw JSON text (number(), json_string(),
// another object's str(), an array()).
class JsonObject {
 public:
  JsonObject& add(std::string_view key, std::string_view raw_json);
  JsonObject& add(std::string_view key, double value) {
    return add(key, std::string_view(number(value)));
  }
  JsonObject& add(std::string_view key, int value) {
    return add(key, std::string_view(std::to_string(value)));
  }
  JsonObject& add(std::string_view key, bool value) {
    return add(key, std::string_view(value ? "true" : "false"));
  }
  JsonObject& add_string(std::string_view key, std::string_view text) {
    return add(key, std::string_view(json_string(text)));
  }
  std::string str(int indent = 0) const;

 private:
  std::vector<std::pair<std::string, std::string>> members_;
};
std::string array(const std::vector<std::string>& raw_items, bool one_per_line = false,
                  int indent = 0);

// Makes the folder and checks it can be written, before a run starts (an Error naming it otherwise;
// nothing is left behind).
void check_output_folder(const std::filesystem::path& dir);

// A CSV table: a header, then rows of already formatted cells.
class CsvTable {
 public:
  explicit CsvTable(std::vector<std::string> columns);
  void row(const std::vector<std::string>& cells);  // must have one cell per column
  const std::string& text() const noexcept { return text_; }

 private:
  std::size_t columns_;
  std::string text_;
};

// The overlay video (MPEG-4, colour) or a recorded flight's camera (FFV1, gray, lossless): written
// to a hidden temporary file in the output folder and renamed into place by finish(), so a failed
// run leaves no partial video. Without a usable codec it stays closed and says why (available()
// false, reason()).
struct VideoFormat {
  int fourcc;
  bool color;
  const char* name;  // for the reason it cannot be written
};
VideoFormat mpeg4_colour();
VideoFormat ffv1_gray();

class OverlayVideo {
 public:
  OverlayVideo(const std::filesystem::path& path, cv::Size size, double fps,
               VideoFormat format = mpeg4_colour());
  ~OverlayVideo();  // removes the temporary file unless finish() ran
  bool available() const noexcept { return writer_ != nullptr; }
  const std::string& reason() const noexcept { return reason_; }
  void write(const cv::Mat& bgr);
  void finish();

 private:
  std::filesystem::path path_, temporary_;
  std::unique_ptr<cv::VideoWriter> writer_;
  std::string reason_;
  bool finished_ = false;
};

// What the overlay shows on one frame.
struct OverlayContent {
  const std::vector<Track>* tracks = nullptr;
  const std::vector<int>* located_ids = nullptr;  // sorted; drawn in another colour
  std::optional<Cylinder> cylinder;               // the avoided one, projected into the image
  std::string caption;
};
cv::Mat draw_overlay(const cv::Mat& gray, const OverlayContent& content, const Camera& camera,
                     const Pose& pose, const Gimbal& gimbal);

}  // namespace sightline::sim::detail
