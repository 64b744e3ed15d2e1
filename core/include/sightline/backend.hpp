// The backend registry: which implementation of the kernels runs, and with how many threads.
//
// Names are stable and lowercase, shared by the C++ API, the environment, the CLI, Python and the
// test names: "scalar" (the fallback/ reference, always there), "simd" (the best SIMD target of
// this CPU, or the forced one), "opencl" (OpenCV's OpenCL device), and "auto" (OpenCL on a GPU,
// else SIMD).
//
// Environment (read once, at the first call that needs it):
//   SIGHTLINE_SIMD_TARGET   force a SIMD target ("avx2", "sse4", ...); unknown names are an Error
//   OPENCV_OPENCL_DEVICE    OpenCV's own device selection (e.g. ":CPU:" for PoCL)
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace sightline {

enum class Backend { Auto, Scalar, Simd, OpenCL };

std::string_view backend_name(Backend backend) noexcept;
// "auto", "scalar", "simd" or "opencl"; anything else is an Error listing the valid names.
Backend parse_backend(std::string_view name);

// The concrete backends that work on this machine, in the order scalar, simd, opencl.
std::vector<Backend> available_backends();
bool backend_available(Backend backend);
// Auto becomes OpenCL on a GPU device, else Simd; a concrete backend that is unavailable is an
// Error that says why and lists the available ones. Never a silent fallback.
Backend resolve_backend(Backend backend);

// SIMD targets compiled in and supported by this CPU, best first ("avx3_dl", "avx3", "avx2", ...).
std::vector<std::string> simd_targets();
// The target the SIMD backend runs now.
std::string simd_target();
// Forces a target for the whole process; "auto" or "" restores the best one.
void set_simd_target(std::string_view name);

// The OpenCL device the OpenCL backend runs on ("<name> (<vendor>, <type>, OpenCL x.y)"), or an
// Error saying why there is none.
std::string opencl_device();
// Why the OpenCL backend is unavailable ("" when it is available).
std::string opencl_unavailable_reason();

// Threads the CPU backends split their work over (row strips); results do not depend on it.
// 0 or negative restores the default (all hardware threads).
void set_num_threads(int n);
int num_threads();

}  // namespace sightline
