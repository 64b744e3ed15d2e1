// select_features as it was before its candidate pass became a kernel (issue 9), kept verbatim as
// the oracle of the tests (tests/cpp/selection_test.cpp) and the baseline of the benchmarks
// (bench/tracking_bench.cpp): the new one must return the same features, in the same order, with
// the same strength bits, and the same errors.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sightline/features.hpp"

namespace sightline::test {

inline void former_check(const cv::Mat& r, const FeatureOptions& o) {
  const std::string who = "select_features: ";
  if (r.empty()) throw Error(who + "response is empty");
  if (r.type() != CV_32FC1)
    throw Error(who + "response must be CV_32FC1, got " + cv::typeToString(r.type()));
  if (o.max_features < 0)
    throw Error(who + "max_features must be >= 0, got " + std::to_string(o.max_features));
  if (o.min_distance < 1)
    throw Error(who + "min_distance must be >= 1, got " + std::to_string(o.min_distance));
  if (o.margin < 0) throw Error(who + "margin must be >= 0, got " + std::to_string(o.margin));
  if (!std::isfinite(o.min_strength)) throw Error(who + "min_strength must be finite");
  if (!(o.min_relative_strength >= 0 && o.min_relative_strength <= 1))
    throw Error(who + "min_relative_strength must be in [0, 1], got " +
                std::to_string(o.min_relative_strength));
  if (!(o.epipole_weight >= 0 && o.epipole_weight <= 1))
    throw Error(who + "epipole_weight must be in [0, 1], got " + std::to_string(o.epipole_weight));
  if (o.epipole && !(std::isfinite(o.epipole->x) && std::isfinite(o.epipole->y)))
    throw Error(who + "epipole must be finite");
  if (o.roi && (o.roi->empty() || o.roi->x < 0 || o.roi->y < 0 ||
                o.roi->x + o.roi->width > r.cols || o.roi->y + o.roi->height > r.rows)) {
    throw Error(who + "roi is empty or not inside the " + std::to_string(r.cols) + "x" +
                std::to_string(r.rows) + " response");
  }
  if (!cv::checkRange(r)) throw Error(who + "response contains NaN or infinite values");
}

inline std::vector<Feature> former_select_features(const cv::Mat& response,
                                                   const FeatureOptions& o) {
  former_check(response, o);
  if (o.max_features == 0) return {};
  const Rect area = o.roi.value_or(Rect{0, 0, response.cols, response.rows});
  const int x0 = std::max(area.x, o.margin), y0 = std::max(area.y, o.margin);
  const int x1 = std::min(area.x + area.width, response.cols - o.margin);
  const int y1 = std::min(area.y + area.height, response.rows - o.margin);
  if (x0 >= x1 || y0 >= y1) return {};

  double peak = 0;
  cv::minMaxLoc(response(cv::Rect(x0, y0, x1 - x0, y1 - y0)), nullptr, &peak);
  const double d_max = [&] {
    if (!o.epipole) return 1.0;
    double m = 0;
    for (double cx : {0.0, response.cols - 1.0})
      for (double cy : {0.0, response.rows - 1.0})
        m = std::max(m, std::hypot(cx - o.epipole->x, cy - o.epipole->y));
    return std::max(m, 1.0);
  }();
  const auto weight = [&](int x, int y) {
    if (!o.epipole || o.epipole_weight == 0) return 1.0;
    const double d = std::hypot(x - o.epipole->x, y - o.epipole->y);
    return (1.0 - o.epipole_weight) + o.epipole_weight * d / d_max;
  };
  const double threshold = std::max({o.min_strength, o.min_relative_strength * peak, 0.0});

  std::vector<Feature> candidates;
  for (int y = y0; y < y1; ++y) {
    const float* row = response.ptr<float>(y);
    const float* above = y > 0 ? response.ptr<float>(y - 1) : nullptr;
    const float* below = y + 1 < response.rows ? response.ptr<float>(y + 1) : nullptr;
    for (int x = x0; x < x1; ++x) {
      const float v = row[x];
      if (!(v > 0) || v < threshold) continue;
      const bool left = x > 0, right = x + 1 < response.cols;
      if (above && ((left && above[x - 1] >= v) || above[x] >= v || (right && above[x + 1] >= v)))
        continue;
      if (left && row[x - 1] >= v) continue;
      if (right && row[x + 1] > v) continue;
      if (below && ((left && below[x - 1] > v) || below[x] > v || (right && below[x + 1] > v)))
        continue;
      const double weighted = v * weight(x, y);
      if (weighted < threshold || !(weighted > 0)) continue;
      candidates.push_back({x, y, static_cast<float>(weighted)});
    }
  }
  std::sort(candidates.begin(), candidates.end(), [](const Feature& a, const Feature& b) {
    if (a.strength != b.strength) return a.strength > b.strength;
    return a.y != b.y ? a.y < b.y : a.x < b.x;
  });

  const int cell = o.min_distance;
  const int grid_w = (response.cols + cell - 1) / cell, grid_h = (response.rows + cell - 1) / cell;
  std::vector<std::vector<int>> grid(static_cast<std::size_t>(grid_w) * grid_h);
  std::vector<Feature> picked;
  for (const Feature& c : candidates) {
    const int gx = c.x / cell, gy = c.y / cell;
    bool free = true;
    for (int ny = std::max(0, gy - 1); free && ny <= std::min(grid_h - 1, gy + 1); ++ny)
      for (int nx = std::max(0, gx - 1); free && nx <= std::min(grid_w - 1, gx + 1); ++nx)
        for (int i : grid[static_cast<std::size_t>(ny) * grid_w + nx]) {
          const Feature& p = picked[static_cast<std::size_t>(i)];
          if (std::max(std::abs(p.x - c.x), std::abs(p.y - c.y)) <= o.min_distance) {
            free = false;
            break;
          }
        }
    if (!free) continue;
    grid[static_cast<std::size_t>(gy) * grid_w + gx].push_back(static_cast<int>(picked.size()));
    picked.push_back(c);
    if (static_cast<int>(picked.size()) == o.max_features) break;
  }
  return picked;
}

}  // namespace sightline::test
