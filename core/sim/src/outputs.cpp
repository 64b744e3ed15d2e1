#include "outputs.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <system_error>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "sightline/io.hpp"
#include "sightline/types.hpp"

namespace sightline::sim::detail {

std::string number(double value) {
  if (!std::isfinite(value)) return "null";
  char buffer[32];
  // The shortest of %.15g / %.17g that reads back to the same double: compact and exact.
  std::snprintf(buffer, sizeof buffer, "%.15g", value);
  if (std::strtod(buffer, nullptr) != value) std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

std::string json_string(std::string_view text) {
  std::string out = "\"";
  for (char c : text) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char u[8];
          std::snprintf(u, sizeof u, "\\u%04x", c);
          out += u;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

JsonObject& JsonObject::add(std::string_view key, std::string_view raw_json) {
  members_.emplace_back(std::string(key), std::string(raw_json));
  return *this;
}

std::string JsonObject::str(int indent) const {
  if (members_.empty()) return "{}";
  const std::string pad(indent + 2, ' ');
  std::string out = "{\n";
  for (std::size_t i = 0; i < members_.size(); ++i) {
    out += pad + json_string(members_[i].first) + ": " + members_[i].second;
    out += i + 1 < members_.size() ? ",\n" : "\n";
  }
  return out + std::string(indent, ' ') + "}";
}

std::string array(const std::vector<std::string>& items, bool one_per_line, int indent) {
  if (items.empty()) return "[]";
  std::string out = "[";
  const std::string pad(indent + 2, ' ');
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (one_per_line) out.append("\n").append(pad);
    out += items[i];
    if (i + 1 < items.size()) out += one_per_line ? "," : ", ";
  }
  if (one_per_line) out.append("\n").append(static_cast<std::size_t>(indent), ' ');
  return out + "]";
}

void check_output_folder(const std::filesystem::path& dir) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error)
    throw Error("output folder " + dir.string() + " cannot be created: " + error.message());
  const std::filesystem::path probe = dir / ".sightline-write-check";
  try {
    write_file_atomically(probe, std::string_view("ok"));
  } catch (const Error&) {
    throw Error("output folder " + dir.string() + " is not writable");
  }
  std::filesystem::remove(probe, error);
}

CsvTable::CsvTable(std::vector<std::string> columns) : columns_(columns.size()) { row(columns); }

void CsvTable::row(const std::vector<std::string>& cells) {
  if (cells.size() != columns_)
    throw Error("CsvTable: a row has " + std::to_string(cells.size()) + " cells for " +
                std::to_string(columns_) + " columns");
  for (std::size_t i = 0; i < cells.size(); ++i) {
    text_ += cells[i];
    text_ += i + 1 < cells.size() ? ',' : '\n';
  }
}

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

namespace {

// The cylinder's outline: its top and bottom circles and the vertical edges at the sides, each
// drawn where it lies in front of the camera.
void draw_cylinder(cv::Mat& image, const Cylinder& c, const Camera& camera, const Pose& pose,
                   const Gimbal& gimbal) {
  const double top = c.top;
  const double bottom =
      c.floor.value_or(pose.position.z() + 30.0);  // an open cylinder: to below the camera
  constexpr int kSegments = 48;
  const cv::Scalar colour(0, 0, 255);
  std::vector<std::optional<cv::Point2d>> upper, lower;
  for (int i = 0; i <= kSegments; ++i) {
    const double a = 2 * std::numbers::pi * i / kSegments;
    const Eigen::Vector2d p = c.centre + c.radius * Eigen::Vector2d(std::cos(a), std::sin(a));
    upper.push_back(project(camera, pose, gimbal, Eigen::Vector3d(p.x(), p.y(), top)));
    lower.push_back(project(camera, pose, gimbal, Eigen::Vector3d(p.x(), p.y(), bottom)));
  }
  const auto segment = [&](const std::optional<cv::Point2d>& a,
                           const std::optional<cv::Point2d>& b) {
    if (!a || !b) return;
    // Very long segments come from points just in front of the camera: skip them.
    if (std::hypot(a->x - b->x, a->y - b->y) > 4.0 * (image.cols + image.rows)) return;
    cv::line(image, cv::Point(cvRound(a->x), cvRound(a->y)),
             cv::Point(cvRound(b->x), cvRound(b->y)), colour, 1, cv::LINE_AA);
  };
  for (int i = 0; i < kSegments; ++i) {
    segment(upper[i], upper[i + 1]);
    segment(lower[i], lower[i + 1]);
    if (i % 6 == 0) segment(upper[i], lower[i]);
  }
}

}  // namespace

cv::Mat draw_overlay(const cv::Mat& gray, const OverlayContent& content, const Camera& camera,
                     const Pose& pose, const Gimbal& gimbal) {
  cv::Mat bgr;
  cv::cvtColor(gray, bgr, cv::COLOR_GRAY2BGR);
  const int arm = std::max(2, gray.cols / 160);
  if (content.tracks) {
    for (const Track& t : *content.tracks) {
      const bool located =
          content.located_ids &&
          std::binary_search(content.located_ids->begin(), content.located_ids->end(), t.id);
      const cv::Scalar colour = located ? cv::Scalar(0, 165, 255) : cv::Scalar(0, 220, 0);
      const cv::Point p(cvRound(t.position().x), cvRound(t.position().y));
      cv::line(bgr, p - cv::Point(arm, 0), p + cv::Point(arm, 0), colour, 1);
      cv::line(bgr, p - cv::Point(0, arm), p + cv::Point(0, arm), colour, 1);
    }
  }
  if (content.cylinder) draw_cylinder(bgr, *content.cylinder, camera, pose, gimbal);
  if (!content.caption.empty()) {
    const double scale = std::max(0.35, gray.cols / 1400.0);
    cv::putText(bgr, content.caption, {6, 6 + cvRound(22 * scale)}, cv::FONT_HERSHEY_SIMPLEX, scale,
                {0, 0, 0}, 3, cv::LINE_AA);
    cv::putText(bgr, content.caption, {6, 6 + cvRound(22 * scale)}, cv::FONT_HERSHEY_SIMPLEX, scale,
                {255, 255, 255}, 1, cv::LINE_AA);
  }
  return bgr;
}

}  // namespace sightline::sim::detail
