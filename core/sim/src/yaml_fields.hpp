// Typed, located reading of a YAML document for the scenario loader: every value is read through a
// Field (its node and key path), so every error names the file, the line and the key path. Also the
// --set overrides (set into the tree before conversion) and the number formatting of the JSON form.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>
#include <Eigen/Core>

namespace sightline::sim::yaml {

// Degrees in files, radians inside. Written (d * pi) / 180 like the library's own defaults
// (VehicleLimits::max_bank), so "30" in a file gives the same bits as the default.
double deg_to_rad(double degrees) noexcept;
double rad_to_deg(double radians) noexcept;
// The shortest decimal text that parses back to exactly `value` (at most 17 significant digits).
std::string format_number(double value);
// Degrees for an angle in radians: the shortest text d with deg_to_rad(d) == radians exactly, when
// a double within a few ulps of the exact conversion has that property, else the nearest.
std::string format_degrees(double radians);

// Where the document's nodes came from: the file, or --set overrides (file "--set", no line).
class Origin {
 public:
  explicit Origin(std::string source) : source_(std::move(source)) {}
  void add_override(std::string path) { overrides_.push_back(std::move(path)); }
  // Throws ScenarioError for the node at `path` (a node without a mark gives no line).
  [[noreturn]] void fail(const YAML::Node& at, const std::string& path,
                         const std::string& what) const;
  const std::string& source() const noexcept { return source_; }

 private:
  std::string source_;
  std::vector<std::string> overrides_;
};

std::string child_path(const std::string& path, std::string_view key);
std::string index_path(const std::string& path, std::size_t index);
// How a node reads in a message: "a map", "a list", "null", "'abc'", "the string \"3\"".
std::string describe(const YAML::Node& node);

// One value of the document: its node (possibly undefined when absent) and key path.
struct Field {
  const Origin* origin = nullptr;
  YAML::Node node;
  std::string path;
  bool present() const { return node.IsDefined(); }
  [[noreturn]] void fail(const std::string& what) const { origin->fail(node, path, what); }
};

// An interval a number must lie in; the message says so in words ("must be positive").
struct Bounds {
  double lo = -std::numeric_limits<double>::infinity(),
         hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;
  bool contains(double v) const noexcept;
  std::string text() const;
};
inline constexpr Bounds kAnyNumber{};
inline constexpr Bounds kPositive{0, std::numeric_limits<double>::infinity(), true, false};
inline constexpr Bounds kNonNegative{0, std::numeric_limits<double>::infinity(), false, false};
inline constexpr Bounds kUnitInterval{0, 1, false, false};

// Scalars. Numbers are plain (unquoted) YAML scalars, finite, within bounds.
double number(const Field& field, const Bounds& bounds = kAnyNumber);
int integer(const Field& field, int lo, int hi);
std::uint64_t unsigned_integer(const Field& field);
bool boolean(const Field& field);
std::string text(const Field& field);
// The elements of a list of between min_size and max_size entries.
std::vector<Field> list(const Field& field, std::size_t min_size, std::size_t max_size);
std::vector<double> numbers(const Field& field, std::size_t min_size, std::size_t max_size,
                            const Bounds& bounds = kAnyNumber);
template <int N>
Eigen::Matrix<double, N, 1> vector(const Field& field, const Bounds& bounds = kAnyNumber) {
  const std::vector<double> v = numbers(field, N, N, bounds);
  return Eigen::Map<const Eigen::Matrix<double, N, 1>>(v.data());
}
// A name from a fixed table.
template <class E>
E choice(const Field& field, std::initializer_list<std::pair<std::string_view, E>> table) {
  const std::string name = text(field);
  std::string names;
  for (const auto& [n, e] : table) {
    if (n == name) return e;
    names += (names.empty() ? "" : ", ") + std::string(n);
  }
  field.fail("must be one of " + names + "; got '" + name + "'");
}

// A mapping with a fixed set of keys: unknown or repeated keys are errors at construction. A null
// or absent node is an empty section (every field keeps its value).
class Section {
 public:
  Section(Field field, std::initializer_list<std::string_view> keys);
  Section(Field field, const std::vector<std::string_view>& keys);
  bool has(std::string_view key) const { return find(key) != nullptr; }
  // The key's field; absent keys give an undefined node located at the section.
  Field field(std::string_view key) const;
  std::optional<Field> get(std::string_view key) const;
  [[noreturn]] void fail(std::string_view key, const std::string& what) const;
  const Field& self() const noexcept { return self_; }

  // Reads the key into `out` when present.
  void read(std::string_view key, double& out, const Bounds& bounds = kAnyNumber) const;
  void read(std::string_view key, int& out, int lo, int hi) const;
  void read(std::string_view key, bool& out) const;
  // A key in degrees into radians; bounds are in degrees.
  void read_degrees(std::string_view key, double& radians,
                    const Bounds& degrees = kAnyNumber) const;

 private:
  struct Entry {
    std::string name;
    YAML::Node value;
  };
  const Entry* find(std::string_view key) const;
  Field self_;
  std::vector<Entry> entries_;
};

// Sets "key.path=value" (the value parsed as YAML) into the document. A path through a list the
// document lacks (`obstacles[0].height=55` over the built-in obstacles) copies that list from
// `defaults` first. Every problem is a ScenarioError naming --set.
void apply_override(YAML::Node& root, std::string_view text, const YAML::Node& defaults,
                    Origin& origin);

}  // namespace sightline::sim::yaml
