// The lookups and the range check of the parameter tables (see parameters.hpp).
#include "sightline/parameters.hpp"

#include <charconv>
#include <cmath>
#include <optional>
#include <string>

#include "sightline/types.hpp"

namespace sightline {
namespace {

std::string shortest(double v) {
  char buffer[32];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, v);
  return ec == std::errc() ? std::string(buffer, end) : std::to_string(v);
}

std::string range_text(const ParameterRange& r) {
  const bool low = std::isfinite(r.low), high = std::isfinite(r.high);
  if (low && !high) {
    if (r.low == 0) return r.low_open ? "positive" : ">= 0";
    return (r.low_open ? "> " : ">= ") + shortest(r.low);
  }
  if (!low && high) return (r.high_open ? "< " : "<= ") + shortest(r.high);
  if (!low && !high) return "finite";
  return std::string("in ") + (r.low_open ? "(" : "[") + shortest(r.low) + ", " + shortest(r.high) +
         (r.high_open ? ")" : "]");
}

}  // namespace

Parameter tracking_parameter(std::string_view name) {
  std::optional<Parameter> found;
  const TrackerOptions defaults;
  visit_tracking_parameters(defaults, [&](const Parameter& p, const auto&) {
    if (p.name == name) found = p;
  });
  if (!found) throw Error("tracking_parameter: no parameter named " + std::string(name));
  return *found;
}

void check_parameter(const Parameter& p, double value, std::string_view who) {
  if (std::isfinite(value) && p.range.contains(value)) return;
  throw Error(std::string(who) + ": " + std::string(p.name) + " must be " + range_text(p.range) +
              (p.unit.empty() ? "" : " " + std::string(p.unit)) + ", got " + shortest(value));
}

}  // namespace sightline
