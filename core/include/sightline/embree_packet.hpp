// One lane of an Embree 16-ray packet, filled the one way the library traces rays (the terrain's
// ray casts and the simulator's camera): float32 origin and direction, the whole ray [0, inf), every
// geometry mask, no hit yet. Public so that layers above the core share it; it needs Embree's headers
// (libembree-dev), which only its includers do.
#pragma once

#include <limits>

#include <Eigen/Core>
#include <embree3/rtcore.h>

namespace sightline {

inline void set_packet_lane(RTCRayHit16& packet, int k, const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) {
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

}  // namespace sightline
