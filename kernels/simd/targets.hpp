// Run-time choice among the SIMD targets compiled into the library (Highway dynamic dispatch).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace sightline::simd {

// Lowercase Highway names ("avx3_dl", "avx3", "avx2", "sse4", "ssse3", "emu128", "neon", ...) of the
// targets both compiled in and supported by this CPU, best first.
std::vector<std::string> supported_targets();

// The target the SIMD kernels dispatch to now.
std::string current_target();

// Forces one of supported_targets() for every later SIMD call in the process; "" or "auto" restores
// the best. An unknown or unsupported name is a sightline::Error that lists the supported ones.
void force_target(std::string_view name);

}  // namespace sightline::simd
