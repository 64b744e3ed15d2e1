// The known ground under the obstacles (reference paper, III): an Embree scene of the terrain, for
// the floors of bounding cylinders and the simulator's rays. Thread-safe once built.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "sightline/geometry/rays.hpp"

namespace sightline {

// Where a heightmap lies: pixel (row r, column c) is at north = origin_north - r * cell_size,
// east = origin_east + c * cell_size (row 0 is the northern edge, like a map), with
// altitude = value * height_scale + height_offset (metres, up positive).
struct HeightmapGeometry {
  double origin_north = 0, origin_east = 0;
  double cell_size = 1;
  double height_scale = 1, height_offset = 0;
};

// The terrain's domain: every coordinate it takes or returns (vertices, ray origins, query
// positions, metres NED) lies within +-kMaxTerrainCoordinate, and ray directions are finite, not
// zero, with components within the same bound. Embree works in float32, whose spacing is 64 m at
// 1e9 m; beyond, a finite double rounds to an infinite float. Anything outside is an Error.
inline constexpr double kMaxTerrainCoordinate = 1e9;

// The pixels a heightmap file may declare by default: 4096 x 4096 (a 1 m grid 4 km square; an SRTM
// tile of 3601 x 3601 fits), about 1.2 GB of mesh and scene once built.
inline constexpr std::uint64_t kMaxHeightmapPixels = 4096ull * 4096;

class Terrain {
 public:
  // A horizontal plane at `altitude` (up positive), half_extent metres around the origin each way.
  static Terrain flat(double altitude, double half_extent = 1e5);
  // A grid of two triangles per cell from altitudes (CV_16UC1, CV_32FC1 or CV_64FC1, at least 2 x
  // 2; NaN or infinite values are an Error).
  static Terrain from_heightmap(const cv::Mat& values, const HeightmapGeometry& geometry);
  // The same from a 16-bit (or 8-bit) one-channel PNG or TIFF.
  // A file whose header declares more than max_pixels pixels is an Error before anything is
  // decoded (a small file can claim a huge image).
  static Terrain from_heightmap_file(const std::string& path, const HeightmapGeometry& geometry,
                                     std::uint64_t max_pixels = kMaxHeightmapPixels);
  // A triangle mesh from an OBJ or PLY (ASCII or binary little-endian) file whose vertices are
  // (north, east, altitude). Polygons are fanned into triangles.
  static Terrain from_mesh(const std::string& path);
  // The same from vertices (north, east, altitude) and triangles (vertex indices).
  static Terrain from_triangles(std::span<const Eigen::Vector3d> vertices,
                                std::span<const Eigen::Vector3i> triangles);

  // The altitude of the highest ground at (north, east), or none where there is no ground.
  std::optional<double> height_at(double north, double east) const;
  std::vector<std::optional<double>> heights_at(std::span<const Eigen::Vector2d> north_east) const;
  // Distance along each ray (NED origin and direction; the direction need not be unit) to the first
  // hit, in units of the direction's length; +infinity where it hits nothing. Packets of 16 rays,
  // over the library's threads.
  std::vector<double> raycast(std::span<const Ray> rays) const;
  // NED down of the lowest ground under a disc (sampled on the centre and 8 rings of 32 points), or
  // none when no sample finds ground.
  std::optional<double> lowest_ground(const Eigen::Vector2d& centre, double radius) const;
  std::size_t triangle_count() const noexcept;
  // The altitude of the highest vertex, as built (float32: within its rounding of the true top).
  double highest_altitude() const noexcept;
  // The triangles as built: vertices as (north, east, down) float triples, three indices a triangle
  // (for a renderer that puts the same ground into its own scene).
  std::span<const float> mesh_vertices() const noexcept;
  std::span<const unsigned> mesh_indices() const noexcept;

  struct Impl;  // the Embree device and scene (opaque)

  Terrain(Terrain&&) noexcept;
  Terrain& operator=(Terrain&&) noexcept;
  ~Terrain();

 private:
  explicit Terrain(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace sightline
