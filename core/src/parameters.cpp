// The lookups and the range check of the parameter tables (see parameters.hpp).
#include "sightline/parameters.hpp"

#include <charconv>
#include <cmath>
#include <numbers>
#include <optional>
#include <string>

#include "sightline/types.hpp"

namespace sightline {
namespace {

std::string shortest(double v) {
  if (std::isfinite(v) && v == std::round(v) && std::abs(v) < 1e15)
    return std::to_string(static_cast<long long>(v));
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

// Degrees to radians as the scenario reader converts them, (d pi) / 180: a bound given in a file
// is then in range to the bit.
double radians(double degrees) { return degrees * std::numbers::pi / 180; }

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
  ParameterRange range = p.range;
  if (p.angle()) {
    if (std::isfinite(range.low)) range.low = radians(range.low);
    if (std::isfinite(range.high)) range.high = radians(range.high);
  }
  const bool odd = !p.range.odd || std::fmod(value, 2) != 0;
  if (std::isfinite(value) && range.contains(value) && odd) return;
  const std::string shown = p.angle() ? shortest(value * 180 / std::numbers::pi) : shortest(value);
  throw Error(std::string(who) + ": " + std::string(p.name) + " must be " +
              (p.range.odd ? "an odd integer " : "") + range_text(p.range) + ", got " + shown +
              (p.unit.empty() ? "" : " " + std::string(p.unit)));
}

}  // namespace sightline
