#include "sightline/backend.hpp"

#include <cstdlib>
#include <mutex>

#include "kernels/simd/targets.hpp"
#include "sightline/types.hpp"
#ifdef SIGHTLINE_HAVE_OPENCL
#include "opencl/runtime.hpp"
#endif

namespace sightline {
namespace {

// The kernel layer reports an unknown target by its result; the error is the core's.
void force_simd_target(std::string_view name) {
  if (simd::try_force_target(name)) return;
  std::string valid;
  for (const std::string& t : simd::supported_targets()) valid += (valid.empty() ? "" : ", ") + t;
  throw Error("SIMD target '" + std::string(name) + "' is not supported here; supported: " + valid +
              " (or auto)");
}

// SIGHTLINE_SIMD_TARGET is applied once, before the first SIMD use.
void apply_simd_environment() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (const char* env = std::getenv("SIGHTLINE_SIMD_TARGET"); env && *env) {
      try {
        force_simd_target(env);
      } catch (const Error& e) {
        throw Error(std::string("environment variable SIGHTLINE_SIMD_TARGET: ") + e.what());
      }
    }
  });
}

std::string available_list() {
  std::string list;
  for (Backend b : available_backends())
    list += (list.empty() ? "" : ", ") + std::string(backend_name(b));
  return list;
}

}  // namespace

std::string_view border_name(Border border) noexcept {
  switch (border) {
    case Border::Reflect101:
      return "reflect101";
    case Border::Replicate:
      return "replicate";
    case Border::Reflect:
      return "reflect";
  }
  return "?";
}

Border parse_border(std::string_view name) {
  for (Border b : {Border::Reflect101, Border::Replicate, Border::Reflect})
    if (name == border_name(b)) return b;
  throw Error("border '" + std::string(name) + "' is not one of: reflect101, replicate, reflect");
}

std::string_view backend_name(Backend backend) noexcept {
  switch (backend) {
    case Backend::Auto:
      return "auto";
    case Backend::Scalar:
      return "scalar";
    case Backend::Simd:
      return "simd";
    case Backend::OpenCL:
      return "opencl";
  }
  return "?";
}

Backend parse_backend(std::string_view name) {
  for (Backend b : {Backend::Auto, Backend::Scalar, Backend::Simd, Backend::OpenCL})
    if (name == backend_name(b)) return b;
  throw Error("backend '" + std::string(name) + "' is not one of: auto, scalar, simd, opencl");
}

bool backend_available(Backend backend) {
  switch (backend) {
    case Backend::Auto:
    case Backend::Scalar:
    case Backend::Simd:
      return true;
    case Backend::OpenCL:
#ifdef SIGHTLINE_HAVE_OPENCL
      return opencl::available();
#else
      return false;
#endif
  }
  return false;
}

std::vector<Backend> available_backends() {
  std::vector<Backend> list;
  for (Backend b : {Backend::Scalar, Backend::Simd, Backend::OpenCL})
    if (backend_available(b)) list.push_back(b);
  return list;
}

Backend resolve_backend(Backend backend) {
  if (backend == Backend::Simd) apply_simd_environment();
  if (backend == Backend::Auto) {
#ifdef SIGHTLINE_HAVE_OPENCL
    if (opencl::available() && opencl::device_is_gpu()) return Backend::OpenCL;
#endif
    apply_simd_environment();
    return Backend::Simd;
  }
  if (!backend_available(backend)) {
    throw Error("backend '" + std::string(backend_name(backend)) + "' is not available (" +
                opencl_unavailable_reason() + "); available: " + available_list());
  }
  return backend;
}

std::vector<std::string> simd_targets() { return simd::supported_targets(); }

std::string simd_target() {
  apply_simd_environment();
  return simd::current_target();
}

void set_simd_target(std::string_view name) {
  apply_simd_environment();
  force_simd_target(name);
}

std::string opencl_unavailable_reason() {
#ifdef SIGHTLINE_HAVE_OPENCL
  return opencl::unavailable_reason();
#else
  return "built without OpenCL (SIGHTLINE_OPENCL=OFF)";
#endif
}

std::string opencl_device() {
#ifdef SIGHTLINE_HAVE_OPENCL
  return opencl::device_description();
#else
  throw Error("OpenCL backend unavailable: " + opencl_unavailable_reason());
#endif
}

}  // namespace sightline
