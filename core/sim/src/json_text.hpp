// JSON text for a run's files: numbers in their shortest exact form, strings, and an object built
// in insertion order. Private to the simulator.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace sightline::sim::detail {

// Numbers as JSON/CSV text: shortest round-trip form ("%.17g" trimmed), "null" / "" for non-finite.
std::string number(double value);
std::string json_string(std::string_view text);  // a JSON string literal

// A JSON object built in insertion order; values are raw JSON text (number(), json_string(),
// another object's str(), an array()).
class JsonObject {
 public:
  JsonObject& add(std::string_view key, std::string_view raw_json);
  JsonObject& add(std::string_view key, double value) {
    return add(key, std::string_view(number(value)));
  }
  JsonObject& add(std::string_view key, int value) {
    return add(key, std::string_view(std::to_string(value)));
  }
  JsonObject& add(std::string_view key, bool value) {
    return add(key, std::string_view(value ? "true" : "false"));
  }
  JsonObject& add_string(std::string_view key, std::string_view text) {
    return add(key, std::string_view(json_string(text)));
  }
  std::string str(int indent = 0) const;

 private:
  std::vector<std::pair<std::string, std::string>> members_;
};
std::string array(const std::vector<std::string>& raw_items, bool one_per_line = false,
                  int indent = 0);

}  // namespace sightline::sim::detail
