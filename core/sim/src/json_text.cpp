#include "json_text.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace sightline::sim::detail {

std::string number(double value) {
  if (!std::isfinite(value)) return "null";
  char buffer[32];
  // The shortest of %.15g / %.17g that reads back to the same double: compact and exact.
  std::snprintf(buffer, sizeof buffer, "%.15g", value);
  if (std::strtod(buffer, nullptr) != value) std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

std::string json_string(std::string_view text) {
  std::string out = "\"";
  for (char c : text) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char u[8];
          std::snprintf(u, sizeof u, "\\u%04x", c);
          out += u;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

JsonObject& JsonObject::add(std::string_view key, std::string_view raw_json) {
  members_.emplace_back(std::string(key), std::string(raw_json));
  return *this;
}

std::string JsonObject::str(int indent) const {
  if (members_.empty()) return "{}";
  const std::string pad(indent + 2, ' ');
  std::string out = "{\n";
  for (std::size_t i = 0; i < members_.size(); ++i) {
    out += pad + json_string(members_[i].first) + ": " + members_[i].second;
    out += i + 1 < members_.size() ? ",\n" : "\n";
  }
  return out + std::string(indent, ' ') + "}";
}

std::string array(const std::vector<std::string>& items, bool one_per_line, int indent) {
  if (items.empty()) return "[]";
  std::string out = "[";
  const std::string pad(indent + 2, ' ');
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (one_per_line) out.append("\n").append(pad);
    out += items[i];
    if (i + 1 < items.size()) out += one_per_line ? "," : ", ";
  }
  if (one_per_line) out.append("\n").append(static_cast<std::size_t>(indent), ' ');
  return out + "]";
}

}  // namespace sightline::sim::detail
