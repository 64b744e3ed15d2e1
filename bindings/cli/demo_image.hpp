// The built-in scene the CLI runs on when no image is given: deterministic, corner-rich, with
// smooth shading, texture, straight edges and curves, so every part of the Harris response is
// exercised.
#pragma once

#include <cstdint>

#include <opencv2/core.hpp>

namespace sightline::cli {

cv::Mat demo_image(int width = 640, int height = 480, std::uint64_t seed = 1);

}  // namespace sightline::cli
