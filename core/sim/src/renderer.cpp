// The synthetic camera: primary rays exactly as pixel_to_ray gives them (a per-pixel table of
// undistorted camera-frame directions, rotated per frame), traced as 16-ray packets over 4x4 tiles,
// shaded with the footprint-limited procedural texture (texture.hpp) and Lambertian light, plus
// counter-based image noise, rounded to 8 bits. Every pixel depends only on (scenario, pose, frame
// index, pixel): the image has the same bits at every thread count.
#include "sightline/sim/renderer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <opencv2/calib3d.hpp>

#include "embree_scene.hpp"
#include "scene.hpp"
#include "sightline/parallel.hpp"
#include "texture.hpp"

#if defined(__x86_64__) || defined(__SSE__)
#include <xmmintrin.h>
#define SIGHTLINE_HAS_MXCSR 1
#endif

namespace sightline::sim {
namespace {

constexpr int kTile = 4;               // 4x4 pixels: one rtcIntersect16 packet
constexpr double kMinCosine = 0.2;     // the footprint grows at most 5x at grazing incidence
constexpr float kFacadeNoise = 0.03f;  // a facade is nearly uniform between its windows
constexpr float kKnee = 0.8f;          // reflectance where the soft limit towards 1 starts

// Flush-to-zero and denormals-are-zero while a thread traces (Embree asks for it); restored after.
class FlushDenormals {
 public:
#ifdef SIGHTLINE_HAS_MXCSR
  FlushDenormals() : saved_(_mm_getcsr()) { _mm_setcsr(saved_ | 0x8040u); }
  ~FlushDenormals() { _mm_setcsr(saved_); }

 private:
  unsigned saved_;
#endif
};

// Texture value T = base (0.5) + noise of standard deviation `contrast`; reflectance = 2 albedo T,
// so noise spans about 0.5 +- 0.36 at two sigma (strong corners), plain ground 0.5 +- 0.14.
float contrast_of(Texture kind) {
  switch (kind) {
    case Texture::Noise:
      return 0.18f;
    case Texture::Plain:
      return 0.07f;
    case Texture::Facade:
      return kFacadeNoise;
  }
  return 0.0f;
}

bool finite_pose(const Pose& p) {
  return p.position.allFinite() && std::isfinite(p.yaw) && std::isfinite(p.pitch) &&
         std::isfinite(p.roll);
}

struct Frame {
  Eigen::Matrix3d rotation;  // camera to NED
  Eigen::Vector3d origin;
  std::uint64_t index = 0;
};

// One packet's rays in double (the truth is computed along them) and their pixels.
struct TileRays {
  alignas(64) int valid[detail::kLanes];
  Ray rays[detail::kLanes];
};

// What a tile's shading produces before it is written out.
struct TileShade {
  int object[detail::kLanes];
  Eigen::Vector3d point[detail::kLanes];
  float light[detail::kLanes], albedo[detail::kLanes], base[detail::kLanes];
  alignas(64) float texture[detail::kLanes];
  int octaves = 0;
};

}  // namespace

struct Renderer::Impl {
  Camera camera;
  Gimbal gimbal;
  detail::Scene scene;
  // Unit camera-frame direction through each pixel centre (undistorted), row-major: rotated per
  // frame it is pixel_to_ray's direction up to double rounding, with no square root per pixel and
  // frame.
  std::vector<Eigen::Vector3d> directions;
  Lighting lighting;
  double noise_sigma = 0;
  std::uint64_t seed = 0;
  double pixel_angle = 0;  // radians a pixel subtends on the axis

  explicit Impl(const Scenario& s);
  void render_tile(const Frame& f, int x0, int y0, float* grey, RenderedFrame& out) const;
  void render_tile_row(const Frame& f, int ty, std::vector<float>& grey, std::vector<float>& noise,
                       RenderedFrame& out) const;
  void shade_lane(const Ray& ray, unsigned geom, unsigned prim, float t, int k, TileShade& shade,
                  detail::TextureLanes& lanes) const;
  void write_tile(const TileShade& shade, int x0, int y0, float* grey, RenderedFrame& out) const;
};

Renderer::Impl::Impl(const Scenario& s)
    : camera(s.camera.camera),
      gimbal(s.camera.gimbal),
      scene(s),
      lighting(s.lighting),
      noise_sigma(s.image_noise.sigma),
      seed(s.seed) {
  camera.validate();
  if (!(noise_sigma >= 0) || !std::isfinite(noise_sigma))
    throw Error("Renderer: image_noise.sigma must be >= 0");
  if (!lighting.sun.allFinite() || lighting.sun.norm() == 0)
    throw Error("Renderer: lighting.sun must be a finite, non-zero vector");
  lighting.sun.normalize();
  pixel_angle = 1.0 / std::max(camera.fx, camera.fy);
  // The same undistortion as pixels_to_rays (geometry.cpp), once for every pixel centre.
  std::vector<cv::Point2d> pixels, normalised;
  pixels.reserve(static_cast<std::size_t>(camera.width) * camera.height);
  for (int y = 0; y < camera.height; ++y)
    for (int x = 0; x < camera.width; ++x) pixels.emplace_back(x, y);
  const cv::Mat distortion =
      camera.distortion.empty() ? cv::Mat() : cv::Mat(camera.distortion, true).reshape(1, 1);
  cv::undistortPoints(
      pixels, normalised, camera.matrix(), distortion, cv::noArray(), cv::noArray(),
      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-14));
  directions.reserve(normalised.size());
  for (const auto& n : normalised)
    directions.push_back(Eigen::Vector3d(n.x, n.y, 1.0).normalized());
}

// Traces and shades one 4x4 tile; grey levels (before noise) go to grey (4 rows of the image's
// width).
void Renderer::Impl::render_tile(const Frame& f, int x0, int y0, float* grey,
                                 RenderedFrame& out) const {
  alignas(64) RTCRayHit16 packet;
  TileRays tile;
  for (int k = 0; k < detail::kLanes; ++k) {
    const int x = x0 + k % kTile, y = y0 + k / kTile;
    tile.valid[k] = x < camera.width && y < camera.height ? -1 : 0;
    const Eigen::Vector3d& n =
        directions[static_cast<std::size_t>(std::min(y, camera.height - 1)) * camera.width +
                   std::min(x, camera.width - 1)];
    tile.rays[k] = {f.origin, f.rotation * n};
    embree::set_packet_lane(packet, k, f.origin, tile.rays[k].direction);
  }
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;  // primary rays of one 4x4 tile
  rtcIntersect16(tile.valid, scene.handle(), &context, &packet);

  TileShade shade;
  detail::TextureLanes lanes;
  for (int k = 0; k < detail::kLanes; ++k) {
    shade.object[k] = kSky;
    lanes.u[k] = lanes.v[k] = 0.0f;
    lanes.footprint[k] = lanes.frequency[k] = 1.0f;
    lanes.contrast[k] = 0.0f;
    lanes.wrap[k] = 0;
    lanes.seed[k] = 0;
    if (tile.valid[k] && packet.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID)
      shade_lane(tile.rays[k], packet.hit.geomID[k], packet.hit.primID[k], packet.ray.tfar[k], k,
                 shade, lanes);
  }
  detail::noise_lanes(lanes, shade.octaves, shade.texture);
  write_tile(shade, x0, y0, grey, out);
}

// The truth point of one hit, its light, and its texture lane.
void Renderer::Impl::shade_lane(const Ray& ray, unsigned geom, unsigned prim, float t_float, int k,
                                TileShade& shade, detail::TextureLanes& lanes) const {
  const double t = scene.refine(geom, prim, ray, t_float);
  const Eigen::Vector3d p = ray.origin + t * ray.direction;
  shade.object[k] = static_cast<int>(geom);
  shade.point[k] = p;
  detail::Surface s;
  scene.describe(geom, prim, p, s);
  double cosine = s.normal.dot(ray.direction);
  if (cosine > 0) s.normal = -s.normal;  // seen from behind (inside a box, under the ground)
  cosine = std::abs(cosine);
  const double footprint = t * pixel_angle / std::max(cosine, kMinCosine);
  const detail::FaceTexture& tex = *s.texture;
  lanes.u[k] = static_cast<float>(s.u);
  lanes.v[k] = static_cast<float>(s.v);
  lanes.footprint[k] = static_cast<float>(footprint);
  lanes.frequency[k] = tex.frequency;
  lanes.contrast[k] = contrast_of(tex.kind);
  lanes.wrap[k] = tex.wrap;
  lanes.seed[k] = tex.seed;
  shade.octaves =
      std::max(shade.octaves, detail::octaves_needed(tex.frequency, lanes.footprint[k]));
  shade.light[k] = static_cast<float>(
      lighting.ambient + (1 - lighting.ambient) * std::max(0.0, s.normal.dot(lighting.sun)));
  shade.albedo[k] = tex.albedo;
  // Facade: glass (0.25) inside the window grid, wall (0.75) around it, filtered over the
  // footprint.
  shade.base[k] = tex.kind == Texture::Facade
                      ? 0.25f + 0.5f * detail::facade_coverage(lanes.u[k], lanes.v[k], tex.pitch,
                                                               lanes.footprint[k])
                      : 0.5f;
}

void Renderer::Impl::write_tile(const TileShade& shade, int x0, int y0, float* grey,
                                RenderedFrame& out) const {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const int columns = std::min(kTile, camera.width - x0);
  for (int row = 0; row < kTile && y0 + row < camera.height; ++row) {
    const int y = y0 + row;
    auto* points = out.points.ptr<cv::Vec3f>(y) + x0;
    auto* objects = out.object.ptr<std::int32_t>(y) + x0;
    float* level = grey + static_cast<std::size_t>(row) * camera.width + x0;
    for (int c = 0; c < columns; ++c) {
      const int k = row * kTile + c;
      objects[c] = shade.object[k];
      if (shade.object[k] == kSky) {
        level[c] = static_cast<float>(lighting.sky);
        points[c] = cv::Vec3f(nan, nan, nan);
        continue;
      }
      float reflectance =
          std::max(2.0f * shade.albedo[k] * (shade.base[k] + shade.texture[k]), 0.0f);
      // A soft knee instead of a hard clip at 1: bright albedos keep their texture (no flat
      // patches).
      if (reflectance > kKnee) {
        const float over = (reflectance - kKnee) / (1.0f - kKnee);
        reflectance = kKnee + (1.0f - kKnee) * over / (1.0f + over);
      }
      level[c] = 255.0f * reflectance * shade.light[k];
      const Eigen::Vector3d& p = shade.point[k];
      points[c] = cv::Vec3f(static_cast<float>(p.x()), static_cast<float>(p.y()),
                            static_cast<float>(p.z()));
    }
  }
}

// One row of tiles, then the image noise and the rounding of its (up to) four image rows.
void Renderer::Impl::render_tile_row(const Frame& f, int ty, std::vector<float>& grey,
                                     std::vector<float>& noise, RenderedFrame& out) const {
  const int width = camera.width, y0 = ty * kTile;
  for (int x0 = 0; x0 < width; x0 += kTile) render_tile(f, x0, y0, grey.data(), out);
  for (int row = 0; row < kTile && y0 + row < camera.height; ++row) {
    const int y = y0 + row;
    const float* level = grey.data() + static_cast<std::size_t>(row) * width;
    if (noise_sigma > 0)
      detail::gaussian_noise(seed, f.index, static_cast<std::uint64_t>(y) * width, width,
                             noise.data());
    const auto sigma = static_cast<float>(noise_sigma);
    auto* image = out.image.ptr<std::uint8_t>(y);
    for (int x = 0; x < width; ++x)
      image[x] = cv::saturate_cast<std::uint8_t>(level[x] + sigma * noise[x]);
  }
}

Renderer::Renderer(const Scenario& scenario) : impl_(std::make_unique<Impl>(scenario)) {}
Renderer::~Renderer() = default;
Renderer::Renderer(Renderer&&) noexcept = default;
Renderer& Renderer::operator=(Renderer&&) noexcept = default;

const Camera& Renderer::camera() const noexcept { return impl_->camera; }
const Gimbal& Renderer::gimbal() const noexcept { return impl_->gimbal; }

void Renderer::render(const Pose& pose, std::uint64_t frame_index, RenderedFrame& out) const {
  if (!finite_pose(pose))
    throw Error("Renderer.render: pose has a NaN or infinite position or angle");
  const Impl& m = *impl_;
  const int width = m.camera.width, height = m.camera.height;
  out.image.create(height, width, CV_8UC1);
  out.points.create(height, width, CV_32FC3);
  out.object.create(height, width, CV_32SC1);
  const Frame frame{camera_to_ned(pose, m.gimbal), camera_centre(pose, m.gimbal), frame_index};
  const int tile_rows = (height + kTile - 1) / kTile;
  parallel_strips(tile_rows, 2, [&](int begin, int end) {
    const FlushDenormals flush;
    std::vector<float> grey(static_cast<std::size_t>(kTile) * width), noise(width, 0.0f);
    for (int ty = begin; ty < end; ++ty) m.render_tile_row(frame, ty, grey, noise, out);
  });
  m.scene.check("rendering a frame");
}

RenderedFrame Renderer::render(const Pose& pose, std::uint64_t frame_index) const {
  RenderedFrame out;
  render(pose, frame_index, out);
  return out;
}

Hit Renderer::trace(const Pose& pose, cv::Point2d pixel) const {
  return trace(pixel_to_ray(impl_->camera, pose, impl_->gimbal, pixel));
}

Hit Renderer::trace(const Ray& ray) const {
  if (!ray.origin.allFinite() || !ray.direction.allFinite() || ray.direction.squaredNorm() == 0)
    throw Error(
        "Renderer.trace: the ray has a non-finite origin or a zero or non-finite direction");
  const Ray unit{ray.origin, ray.direction.normalized()};
  const FlushDenormals flush;
  RTCRayHit rh{};
  rh.ray.org_x = static_cast<float>(unit.origin.x());
  rh.ray.org_y = static_cast<float>(unit.origin.y());
  rh.ray.org_z = static_cast<float>(unit.origin.z());
  rh.ray.dir_x = static_cast<float>(unit.direction.x());
  rh.ray.dir_y = static_cast<float>(unit.direction.y());
  rh.ray.dir_z = static_cast<float>(unit.direction.z());
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = std::numeric_limits<float>::infinity();
  rh.ray.mask = 0xFFFFFFFFu;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  rtcIntersect1(impl_->scene.handle(), &context, &rh);
  impl_->scene.check("tracing a ray");
  Hit hit;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return hit;
  const double t = impl_->scene.refine(rh.hit.geomID, rh.hit.primID, unit, rh.ray.tfar);
  hit.object = static_cast<int>(rh.hit.geomID);
  hit.point = unit.origin + t * unit.direction;
  hit.distance = t;
  return hit;
}

}  // namespace sightline::sim
