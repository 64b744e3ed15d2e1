#include "embree/embree_scene.hpp"

#include <algorithm>
#include <mutex>

#include "sightline/types.hpp"

namespace sightline::embree {

struct Device::Sink {
  std::mutex mutex;
  std::string message;
};

namespace {

void on_error(void* user, RTCError code, const char* text) {
  auto* sink = static_cast<Device::Sink*>(user);
  std::lock_guard lock(sink->mutex);
  if (sink->message.empty())
    sink->message =
        "Embree error " + std::to_string(static_cast<int>(code)) + ": " + (text ? text : "");
}

}  // namespace

Device::Device(std::string owner) : owner_(std::move(owner)), sink_(std::make_unique<Sink>()) {
  // Default configuration: a thread count here would make Embree cap TBB for the whole process.
  device_ = rtcNewDevice(nullptr);
  if (!device_)
    throw Error(owner_ + ": cannot create an Embree device (error " +
                std::to_string(rtcGetDeviceError(nullptr)) + ")");
  rtcSetDeviceErrorFunction(device_, on_error, sink_.get());
}

Device::~Device() {
  if (device_) rtcReleaseDevice(device_);
}

void Device::check(std::string_view what) const {
  std::lock_guard lock(sink_->mutex);
  if (sink_->message.empty()) return;
  std::string message = std::move(sink_->message);
  sink_->message.clear();
  throw Error(owner_ + ": " + std::string(what) + ": " + message);
}

Scene::Scene(const Device& device) : device_(device), scene_(rtcNewScene(device.get())) {
  device.check("creating a scene");
  rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_ROBUST);
}

Scene::~Scene() {
  if (scene_) rtcReleaseScene(scene_);
}

void Scene::attach(RTCGeometry geometry, unsigned id) {
  rtcCommitGeometry(geometry);
  rtcAttachGeometryByID(scene_, geometry, id);
  rtcReleaseGeometry(geometry);
}

void Scene::commit(std::string_view what) {
  rtcCommitScene(scene_);
  device_.check(what);
}

RTCBounds Scene::bounds() const {
  RTCBounds b;
  rtcGetSceneBounds(scene_, &b);
  return b;
}

RTCGeometry triangle_mesh(const Device& device, std::span<const float> vertices,
                          std::span<const unsigned> indices) {
  RTCGeometry g = rtcNewGeometry(device.get(), RTC_GEOMETRY_TYPE_TRIANGLE);
  const std::size_t nv = vertices.size() / 3, nt = indices.size() / 3;
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0,
                                                        RTC_FORMAT_FLOAT3, 3 * sizeof(float), nv));
  auto* t = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), nt));
  if (v && t) {
    std::copy(vertices.begin(), vertices.end(), v);
    std::copy(indices.begin(), indices.end(), t);
  }
  return g;
}

}  // namespace sightline::embree
