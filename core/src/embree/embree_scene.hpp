// Embree 3 behind two small owners, for the terrain (core) and the renderer (core/sim) alike: a
// Device with the one error sink every Embree call of it reports to, and a Scene on it (robust
// traversal), with triangle meshes attached by id and released in one step. Internal: no public
// header of the library names an Embree type (libembree-dev is needed to build, not to use it).
#pragma once

#include <limits>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include <embree3/rtcore.h>
#include <Eigen/Core>

namespace sightline::embree {

class Device {
 public:
  // `owner` starts every error message ("terrain", "Renderer").
  explicit Device(std::string owner);
  ~Device();
  Device(const Device&) = delete;
  Device& operator=(const Device&) = delete;

  RTCDevice get() const noexcept { return device_; }
  // Throws the first Embree error reported since the last check, as an Error
  // "<owner>: <what>: Embree error <code>: <text>".
  void check(std::string_view what) const;

  struct Sink;  // the first error, from Embree's callback (which may run on any thread)

 private:
  std::string owner_;
  std::unique_ptr<Sink> sink_;
  RTCDevice device_ = nullptr;
};

class Scene {
 public:
  explicit Scene(const Device& device);
  ~Scene();
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  RTCScene get() const noexcept { return scene_; }
  // Commits `geometry`, attaches it as geometry `id` and releases this reference to it.
  void attach(RTCGeometry geometry, unsigned id);
  // Builds the acceleration structure, then checks the device (`what` names the scene in errors).
  void commit(std::string_view what);
  RTCBounds bounds() const;

 private:
  const Device& device_;
  RTCScene scene_ = nullptr;
};

// A triangle mesh geometry: `vertices` x y z per vertex (float32, NED), `indices` three per
// triangle.
RTCGeometry triangle_mesh(const Device& device, std::span<const float> vertices,
                          std::span<const unsigned> indices);

// Lane k of a 16-ray packet, filled the one way the library traces rays: float32 origin and
// direction, the whole ray [0, inf), every geometry mask, no hit yet.
inline void set_packet_lane(RTCRayHit16& packet, int k, const Eigen::Vector3d& origin,
                            const Eigen::Vector3d& direction) {
  packet.ray.org_x[k] = static_cast<float>(origin.x());
  packet.ray.org_y[k] = static_cast<float>(origin.y());
  packet.ray.org_z[k] = static_cast<float>(origin.z());
  packet.ray.dir_x[k] = static_cast<float>(direction.x());
  packet.ray.dir_y[k] = static_cast<float>(direction.y());
  packet.ray.dir_z[k] = static_cast<float>(direction.z());
  packet.ray.tnear[k] = 0.0f;
  packet.ray.tfar[k] = std::numeric_limits<float>::infinity();
  packet.ray.time[k] = 0.0f;
  packet.ray.mask[k] = 0xFFFFFFFFu;
  packet.ray.id[k] = static_cast<unsigned>(k);
  packet.ray.flags[k] = 0;
  packet.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
  packet.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
}

}  // namespace sightline::embree
