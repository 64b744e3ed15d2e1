#include "overlay.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <opencv2/imgproc.hpp>

namespace sightline::sim::detail {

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
