// The synthetic camera: each frame rendered by Embree from the same Camera, Gimbal and Pose the
// pipeline uses, terrain and obstacles in one scene, a solid procedural texture band-limited to
// each pixel's footprint (detail at every range, no aliasing), Lambertian light from the sun, the
// scenario's image noise, rounded to 8 bits. It also knows, for every pixel, the true 3D point and
// the object it shows: the truth the localised features are scored against (never shown to the
// pipeline).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "sightline/geometry.hpp"
#include "sightline/sim/scenario.hpp"

namespace sightline::sim {

// Object ids in RenderedFrame::object and Hit::object.
inline constexpr int kSky = -1;
inline constexpr int kTerrain = 0;
// obstacle i of the scenario is object i + 1.

struct RenderedFrame {
  cv::Mat image;   // CV_8UC1, the camera's resolution: what the pipeline sees
  cv::Mat points;  // CV_32FC3: the true NED point seen through each pixel centre (NaN for sky)
  cv::Mat object;  // CV_32SC1: kSky, kTerrain or obstacle index + 1
};

struct Hit {
  int object = kSky;
  Eigen::Vector3d point = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  double distance = std::numeric_limits<double>::infinity();  // along the ray, metres
};

class Renderer {
 public:
  // Builds the Embree scene of the scenario's terrain (the same mesh as make_terrain) and
  // obstacles.
  explicit Renderer(const Scenario& scenario);
  ~Renderer();
  Renderer(Renderer&&) noexcept;
  Renderer& operator=(Renderer&&) noexcept;

  // Renders the frame seen from `pose` (the vehicle's true pose). The image noise is drawn from a
  // counter-based generator keyed by (scenario seed, frame_index, pixel): the same call gives the
  // same bits at every thread count. Rows are split over the library's threads (set_num_threads).
  void render(const Pose& pose, std::uint64_t frame_index, RenderedFrame& out) const;
  RenderedFrame render(const Pose& pose, std::uint64_t frame_index) const;

  // The first surface along the ray through pixel (u, v) (sub-pixel, distortion applied as
  // pixel_to_ray does) seen from pose: the truth behind a feature.
  Hit trace(const Pose& pose, cv::Point2d pixel) const;
  // The first surface along any ray (origin and unit direction, NED).
  Hit trace(const Ray& ray) const;

  const Camera& camera() const noexcept;
  const Gimbal& gimbal() const noexcept;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace sightline::sim
