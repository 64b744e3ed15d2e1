// The scenario's world as the simulator and the scorer see it: the known terrain, obstacle
// footprints.
#include <array>
#include <cmath>
#include <string>

#include "sightline/sim/scenario.hpp"

namespace sightline::sim {
namespace {

constexpr std::array<std::string_view, 3> kTextureNames = {"noise", "facade", "plain"};

}  // namespace

std::string_view texture_name(Texture texture) noexcept {
  const auto i = static_cast<std::size_t>(texture);
  return i < kTextureNames.size() ? kTextureNames[i] : "unknown";
}

std::optional<Texture> parse_texture(std::string_view name) noexcept {
  for (std::size_t i = 0; i < kTextureNames.size(); ++i)
    if (kTextureNames[i] == name) return static_cast<Texture>(i);
  return std::nullopt;
}

Terrain make_terrain(const Scenario& scenario) {
  const TerrainSpec& t = scenario.terrain;
  switch (t.kind) {
    case TerrainSpec::Kind::Flat:
      return Terrain::flat(t.altitude);
    case TerrainSpec::Kind::Heightmap:
      return Terrain::from_heightmap_file(t.path.string(), t.heightmap);
    case TerrainSpec::Kind::Mesh:
      return Terrain::from_mesh(t.path.string());
  }
  throw Error("make_terrain: unknown terrain kind");
}

double footprint_distance(const Obstacle& o, const Eigen::Vector2d& ne) {
  const Eigen::Vector2d d = ne - Eigen::Vector2d(o.north, o.east);
  if (o.shape == Obstacle::Shape::Cylinder) return std::max(0.0, d.norm() - o.radius);
  // Into the box's own axes (yaw clockwise from north, seen from above with north up, east right).
  const double c = std::cos(o.yaw), s = std::sin(o.yaw);
  const double along = c * d.x() + s * d.y(), across = -s * d.x() + c * d.y();
  const double ex = std::max(0.0, std::abs(along) - o.size_north / 2);
  const double ey = std::max(0.0, std::abs(across) - o.size_east / 2);
  return std::hypot(ex, ey);
}

double obstacle_base(const Obstacle& o, const Terrain& terrain) {
  if (o.base) return *o.base;
  return terrain.height_at(o.north, o.east).value_or(0.0);
}

}  // namespace sightline::sim
