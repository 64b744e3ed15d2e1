// The overlay frame: the camera's image with the tracks, the located features and the avoided
// cylinder drawn in, and a caption. Private to the simulator.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sightline/geometry.hpp"
#include "sightline/mapping.hpp"
#include "sightline/tracking.hpp"

namespace sightline::sim::detail {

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
