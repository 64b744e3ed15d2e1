// Compiled with the same Highway target policy as the kernels, so HWY_TARGETS here is theirs; the
// dispatch probe is compiled once per target, as the kernels are.
#include "kernels/simd/targets.hpp"

#include <cctype>
#include <mutex>

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "kernels/simd/targets.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>
#include <hwy/targets.h>

HWY_BEFORE_NAMESPACE();
namespace sightline::simd {
namespace HWY_NAMESPACE {

std::int64_t ProbeTarget() { return HWY_TARGET; }
std::size_t ProbeVectorBytes() {
  return hwy::HWY_NAMESPACE::Lanes(hwy::HWY_NAMESPACE::ScalableTag<std::uint8_t>());
}

}  // namespace HWY_NAMESPACE
}  // namespace sightline::simd
HWY_AFTER_NAMESPACE();

#if HWY_ONCE

namespace sightline::simd {
namespace {

std::mutex& target_mutex() {
  static std::mutex m;
  return m;
}

std::string lowercase(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// Targets compiled in and supported by the CPU, best first, ignoring any forcing.
const std::vector<std::int64_t>& natural_targets() {
  static const std::vector<std::int64_t> targets = [] {
    hwy::SetSupportedTargetsForTest(0);
    std::vector<std::int64_t> t = hwy::SupportedAndGeneratedTargets();  // bit order: best first
    // Highway 1.0.3's SupportedTargets() initialises the dispatcher with the targets found before
    // it adds the vector-size ones (SVE_256 at 256 bits, SVE2_128 at 128): called directly, as
    // here, it would leave every later call on SVE2 or SVE while SVE_256 or SVE2_128 is reported
    // best. Resetting makes the next dispatch choose again, from the complete set.
    hwy::GetChosenTarget().DeInit();
    return t;
  }();
  return targets;
}

std::int64_t forced = 0;  // 0: best available

}  // namespace

std::vector<std::string> supported_targets() {
  std::lock_guard lock(target_mutex());
  std::vector<std::string> names;
  for (std::int64_t t : natural_targets()) names.push_back(lowercase(hwy::TargetName(t)));
  return names;
}

std::string current_target() {
  std::lock_guard lock(target_mutex());
  const std::int64_t t = forced ? forced : natural_targets().front();
  return lowercase(hwy::TargetName(t));
}

bool try_force_target(std::string_view name) {
  std::lock_guard lock(target_mutex());
  const std::string wanted = lowercase(name);
  if (wanted.empty() || wanted == "auto") {
    forced = 0;
    hwy::SetSupportedTargetsForTest(0);
    return true;
  }
  for (std::int64_t t : natural_targets()) {
    if (lowercase(hwy::TargetName(t)) == wanted) {
      forced = t;
      hwy::SetSupportedTargetsForTest(t);
      return true;
    }
  }
  return false;
}

HWY_EXPORT(ProbeTarget);
HWY_EXPORT(ProbeVectorBytes);

std::string dispatched_target() {
  return lowercase(hwy::TargetName(HWY_DYNAMIC_DISPATCH(ProbeTarget)()));
}

std::size_t dispatched_vector_bytes() { return HWY_DYNAMIC_DISPATCH(ProbeVectorBytes)(); }

}  // namespace sightline::simd
#endif  // HWY_ONCE
