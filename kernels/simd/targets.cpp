// Compiled with the same Highway target policy as the kernels, so HWY_TARGETS here is theirs.
#include "kernels/simd/targets.hpp"

#include <cctype>
#include <mutex>

#include <hwy/highway.h>
#include <hwy/targets.h>

#include "sightline/types.hpp"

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

void force_target(std::string_view name) {
  std::lock_guard lock(target_mutex());
  const std::string wanted = lowercase(name);
  if (wanted.empty() || wanted == "auto") {
    forced = 0;
    hwy::SetSupportedTargetsForTest(0);
    return;
  }
  std::string valid;
  for (std::int64_t t : natural_targets()) {
    const std::string n = lowercase(hwy::TargetName(t));
    if (n == wanted) {
      forced = t;
      hwy::SetSupportedTargetsForTest(t);
      return;
    }
    valid += (valid.empty() ? "" : ", ") + n;
  }
  throw Error("SIMD target '" + std::string(name) + "' is not supported here; supported: " + valid +
              " (or auto)");
}

}  // namespace sightline::simd
