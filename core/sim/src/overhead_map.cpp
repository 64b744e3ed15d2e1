#include "overhead_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sightline/types.hpp"

namespace sightline::sim::detail {

std::string overhead_map_png(const ReplayResult& r, const std::vector<Waypoint>& waypoints) {
  // The extent of everything drawn (north, east), with a margin.
  double n0 = std::numeric_limits<double>::infinity(), n1 = -n0, e0 = n0, e1 = -n0;
  const auto extend = [&](double n, double e, double radius = 0) {
    n0 = std::min(n0, n - radius), n1 = std::max(n1, n + radius), e0 = std::min(e0, e - radius),
    e1 = std::max(e1, e + radius);
  };
  for (const auto& f : r.trajectory) extend(f.pose.position.x(), f.pose.position.y());
  for (const Waypoint& w : waypoints) extend(w.north, w.east);
  for (const auto& f : r.features) extend(f.point.x(), f.point.y());
  for (const auto& c : r.cylinders)
    extend(c.cylinder.centre.x(), c.cylinder.centre.y(), c.cylinder.radius);
  if (!std::isfinite(n0)) n0 = e0 = -50, n1 = e1 = 50;
  const double span = std::max({n1 - n0, e1 - e0, 20.0}) * 1.1;
  const double cn = (n0 + n1) / 2, ce = (e0 + e1) / 2;
  constexpr int kSize = 900;
  const double scale = kSize / span;
  const auto pixel = [&](double n, double e) {
    return cv::Point(cvRound((e - ce) * scale + kSize / 2.0),
                     cvRound((cn - n) * scale + kSize / 2.0));
  };

  cv::Mat image(kSize, kSize, CV_8UC3, cv::Scalar(255, 255, 255));
  // A grid every power-of-ten-ish metres.
  const double step = std::pow(10.0, std::floor(std::log10(span / 2)));
  for (double g = std::floor((ce - span / 2) / step) * step; g <= ce + span / 2; g += step)
    cv::line(image, pixel(cn + span, g), pixel(cn - span, g), {235, 235, 235}, 1);
  for (double g = std::floor((cn - span / 2) / step) * step; g <= cn + span / 2; g += step)
    cv::line(image, pixel(g, ce - span), pixel(g, ce + span), {235, 235, 235}, 1);
  for (const auto& f : r.features)
    cv::circle(image, pixel(f.point.x(), f.point.y()), 1, {120, 120, 120}, cv::FILLED);
  int last_frame = r.cylinders.empty() ? -1 : r.cylinders.back().frame;
  for (const auto& c : r.cylinders) {
    const int radius = std::max(1, cvRound(c.cylinder.radius * scale));
    const cv::Point centre = pixel(c.cylinder.centre.x(), c.cylinder.centre.y());
    if (c.avoided) cv::circle(image, centre, radius, {180, 180, 255}, 1, cv::LINE_AA);
    if (c.frame == last_frame) cv::circle(image, centre, radius, {0, 140, 255}, 2, cv::LINE_AA);
  }
  for (std::size_t i = 1; i < waypoints.size(); ++i)
    cv::line(image, pixel(waypoints[i - 1].north, waypoints[i - 1].east),
             pixel(waypoints[i].north, waypoints[i].east), {160, 160, 160}, 1, cv::LINE_AA);
  for (const Waypoint& w : waypoints)
    cv::drawMarker(image, pixel(w.north, w.east), {0, 120, 0}, cv::MARKER_SQUARE, 12, 2);
  for (std::size_t i = 1; i < r.trajectory.size(); ++i) {
    const Eigen::Vector3d& a = r.trajectory[i - 1].pose.position;
    const Eigen::Vector3d& b = r.trajectory[i].pose.position;
    const bool avoiding = i < r.decisions.size() && r.decisions[i].avoiding;
    cv::line(image, pixel(a.x(), a.y()), pixel(b.x(), b.y()),
             avoiding ? cv::Scalar(0, 0, 220) : cv::Scalar(200, 80, 0), 2, cv::LINE_AA);
  }
  char caption[128];
  std::snprintf(caption, sizeof caption, "north up, grid %g m; %zu features, %d frames", step,
                r.features.size(), r.frames);
  cv::putText(image, caption, {10, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.6, {0, 0, 0}, 1, cv::LINE_AA);
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", image, png)) throw Error("overhead map: PNG encoding failed");
  return std::string(png.begin(), png.end());
}

}  // namespace sightline::sim::detail
