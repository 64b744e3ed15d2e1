// The renderer's Embree scene (private to the simulator): the terrain's triangles (geometry 0) and
// every obstacle (geometry i + 1): boxes as 12 triangles, cylinders as an analytic user geometry
// (exact truth points). Each hit is described as a Surface (outward normal, face coordinates,
// texture).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <embree3/rtcore.h>
#include <Eigen/Core>

#include "embree_scene.hpp"
#include "sightline/geometry.hpp"
#include "sightline/sim/scenario.hpp"

namespace sightline::sim::detail {

inline constexpr unsigned kTerrainGeometry = 0;  // obstacle i is geometry i + 1

// One face's texture, resolved from the scenario.
struct FaceTexture {
  Texture kind = Texture::Noise;
  float frequency = 0.25f;  // 1 / coarsest wavelength
  std::int32_t wrap = 0;  // lattice cells around u at the coarsest octave (cylinder sides), 0: none
  float pitch = 4.0f;     // facade window pitch, metres
  float albedo = 0.5f;
  std::uint32_t seed = 0;
};

// What shading needs to know of a hit.
struct Surface {
  Eigen::Vector3d normal;  // unit, outward (not yet turned towards the viewer)
  double u = 0, v = 0;     // the face's own coordinates, metres
  const FaceTexture* texture = nullptr;
};

class Scene {
 public:
  explicit Scene(const Scenario& scenario);
  ~Scene();  // where Body is complete
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  RTCScene handle() const noexcept { return scene_.get(); }
  // The surface at point p of primitive `prim` of geometry `geom` (p on it).
  void describe(unsigned geom, unsigned prim, const Eigen::Vector3d& p, Surface& out) const;
  // The hit distance recomputed in double along `ray` (unit direction) from Embree's float one.
  double refine(unsigned geom, unsigned prim, const Ray& ray, double t) const;
  // Throws the first Embree error reported since the last check, naming `what` was being done.
  void check(const char* what) const { device_.check(what); }

  struct Body;  // one obstacle

 private:
  void add_terrain(const Scenario& scenario, const Terrain& terrain);
  void add_box(const Scenario& scenario, std::size_t index, double base);
  void add_cylinder(const Scenario& scenario, std::size_t index, double base);

  embree::Device device_;
  embree::Scene scene_;                   // after device_: released before it
  std::vector<double> terrain_vertices_;  // (north, east, down) triples
  std::vector<unsigned> terrain_indices_;
  FaceTexture terrain_texture_;
  std::vector<std::unique_ptr<Body>> bodies_;  // stable addresses: Embree holds pointers to them
};

}  // namespace sightline::sim::detail
