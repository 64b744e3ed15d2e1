// The widest vector any target compiled into this build can have, for sizing scratch slack outside
// the per-target code: AVX-512's 64 bytes on x86, SVE's architectural 2048 bits on AArch64 (qemu
// runs it; A64FX has 512). Slack of a few such vectors lets whole vectors run past an array's end.
#pragma once

#include <cstddef>

#include <hwy/detect_compiler_arch.h>

namespace sightline::simd {

inline constexpr std::size_t kWidestVectorBytes = HWY_ARCH_ARM_A64 ? 256 : 64;

}  // namespace sightline::simd
