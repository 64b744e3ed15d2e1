// A run's videos: the overlay (MPEG-4, colour) and a recorded flight's camera (FFV1, gray).
// Private to the simulator.
#pragma once

#include <filesystem>
#include <memory>
#include <string>

#include <opencv2/core.hpp>

namespace cv {
class VideoWriter;
}

namespace sightline::sim::detail {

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

}  // namespace sightline::sim::detail
