#include "video_file.hpp"

#include <system_error>

#include <opencv2/videoio.hpp>

#include "sightline/types.hpp"

namespace sightline::sim::detail {

namespace {

// ".<stem>.partial<ext>" beside the target: hidden, and with the extension the writer needs.
std::filesystem::path partial_path(const std::filesystem::path& path) {
  std::string name(".");
  name.append(path.stem().string()).append(".partial").append(path.extension().string());
  return path.parent_path() / name;
}

}  // namespace

VideoFormat mpeg4_colour() {
  return {cv::VideoWriter::fourcc('m', 'p', '4', 'v'), true, "an MPEG-4"};
}
VideoFormat ffv1_gray() { return {cv::VideoWriter::fourcc('F', 'F', 'V', '1'), false, "an FFV1"}; }

OverlayVideo::OverlayVideo(const std::filesystem::path& path, cv::Size size, double fps,
                           VideoFormat format)
    : path_(path), temporary_(partial_path(path)) {
  auto writer = std::make_unique<cv::VideoWriter>();
  const bool opened =
      writer->open(temporary_.string(), cv::CAP_FFMPEG, format.fourcc, fps, size, format.color);
  if (opened && writer->isOpened()) {
    writer_ = std::move(writer);
  } else {
    reason_ = std::string("OpenCV cannot write ") + format.name +
              " video here (no FFmpeg backend or codec)";
    std::error_code ignored;
    std::filesystem::remove(temporary_, ignored);
  }
}

OverlayVideo::~OverlayVideo() {
  if (finished_) return;
  writer_.reset();
  std::error_code ignored;
  std::filesystem::remove(temporary_, ignored);
}

void OverlayVideo::write(const cv::Mat& bgr) {
  if (writer_) writer_->write(bgr);
}

void OverlayVideo::finish() {
  if (!writer_) return;
  writer_->release();
  writer_.reset();
  std::error_code error;
  std::filesystem::rename(temporary_, path_, error);
  if (error)
    throw Error("overlay video: cannot rename " + temporary_.string() + " to " + path_.string() +
                ": " + error.message());
  finished_ = true;
}

}  // namespace sightline::sim::detail
