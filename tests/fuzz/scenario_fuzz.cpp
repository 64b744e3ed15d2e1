// The scenario loader on arbitrary YAML (with an override taken from the same bytes): a scenario,
// whose JSON form parses back to the same JSON, or an Error naming the problem.
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "sightline/sim/scenario.hpp"
#include "sightline/types.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  // Bytes after the last NUL (if any) are an override, "key.path=value".
  std::vector<std::string> overrides;
  std::string_view yaml = text;
  if (const auto nul = text.rfind('\0'); nul != std::string_view::npos) {
    overrides.emplace_back(text.substr(nul + 1));
    yaml = text.substr(0, nul);
  }
  try {
    const sightline::sim::Scenario s =
        sightline::sim::parse_scenario(yaml, "fuzz.yaml", overrides, "/nonexistent");
    const std::string json = sightline::sim::scenario_to_json(s);
    const sightline::sim::Scenario again =
        sightline::sim::parse_scenario(json, "fuzz.json", {}, "/nonexistent");
    if (sightline::sim::scenario_to_json(again) != json)
      std::abort();  // the round trip lost something
  } catch (const sightline::Error&) {
  }
  return 0;
}
