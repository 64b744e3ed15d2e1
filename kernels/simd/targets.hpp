// Run-time choice among the SIMD targets compiled into the library (Highway dynamic dispatch).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace sightline::simd {

// Lowercase Highway names ("avx3_dl", "avx3", "avx2", "sse4", "ssse3", "emu128", "neon", ...) of
// the targets both compiled in and supported by this CPU, best first.
std::vector<std::string> supported_targets();

// The target the SIMD kernels dispatch to now.
std::string current_target();

// Forces one of supported_targets() (any letter case) for every later SIMD call in the process; ""
// or "auto" restores the best. Returns false, changing nothing, for an unknown or unsupported name:
// the kernel layer throws nothing, the core turns that into a sightline::Error naming the choices.
[[nodiscard]] bool try_force_target(std::string_view name);

// What a kernel call dispatches to now, reported by code compiled like the kernels (one body per
// target, HWY_DYNAMIC_DISPATCH): the lowercase name of the target that ran, and its vector size in
// bytes (SVE's is the CPU's, known only at run time). Tests use it to prove that a target they
// force really runs and that no target silently falls back to another.
std::string dispatched_target();
std::size_t dispatched_vector_bytes();

}  // namespace sightline::simd
