// Typed, located YAML reading and the --set overrides (see yaml_fields.hpp).
#include "yaml_fields.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "sightline/sim/scenario.hpp"

namespace sightline::sim::yaml {
namespace {

constexpr double kPi = 3.14159265358979323846;

bool under(const std::string& path, const std::string& prefix) {
  if (!path.starts_with(prefix)) return false;
  return path.size() == prefix.size() || path[prefix.size()] == '.' || path[prefix.size()] == '[';
}

bool quoted(const YAML::Node& node) { return node.Tag() == "!"; }

// The scalar of a number field (plain, not quoted), or an error saying what was found instead.
std::string number_text(const Field& f, const char* what) {
  if (!f.present() || !f.node.IsScalar() || quoted(f.node) || f.node.Scalar().empty())
    f.fail(std::string("must be ") + what + ", got " + describe(f.node));
  std::string s = f.node.Scalar();
  if (s.size() > 1 && s[0] == '+') s.erase(0, 1);
  return s;
}

std::optional<double> parse_double(const std::string& s) {
  double v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return v;
}

bool is_non_finite_word(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (!s.empty() && (s[0] == '-' || s[0] == '+')) s.erase(0, 1);
  return s == ".inf" || s == ".nan" || s == "inf" || s == "nan" || s == "infinity";
}

}  // namespace

double deg_to_rad(double degrees) noexcept { return degrees * kPi / 180.0; }
double rad_to_deg(double radians) noexcept { return radians * 180.0 / kPi; }

std::string format_number(double value) {
  char buffer[40];
  if (value == std::trunc(value) && std::abs(value) < 1e15) {  // integers without an exponent
    std::snprintf(buffer, sizeof buffer, "%.0f", value);
    return buffer;
  }
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(buffer, sizeof buffer, "%.*g", precision, value);
    if (std::strtod(buffer, nullptr) == value) break;
  }
  return buffer;
}

std::string format_degrees(double radians) {
  // The conversion is monotonic; among the doubles a few ulps either side of the nearest degree
  // value, take the shortest text that maps back exactly.
  const double nearest = rad_to_deg(radians);
  std::string best;
  double up = nearest, down = nearest;
  for (int step = 0; step < 8; ++step) {
    for (double d : {up, down}) {
      if (deg_to_rad(d) != radians) continue;
      std::string text = format_number(d);
      if (best.empty() || text.size() < best.size()) best = std::move(text);
    }
    up = std::nextafter(up, HUGE_VAL);
    down = std::nextafter(down, -HUGE_VAL);
  }
  return best.empty() ? format_number(nearest) : best;
}

void Origin::fail(const YAML::Node& at, const std::string& path, const std::string& what) const {
  bool from_override = false;
  for (const std::string& o : overrides_) from_override |= under(path, o);
  const bool marked = at.IsDefined() && !at.Mark().is_null();
  // A node the overrides created (no mark) that holds an overridden key came from --set as well.
  if (!marked)
    for (const std::string& o : overrides_) from_override |= under(o, path);
  if (from_override) throw ScenarioError("--set", 0, path, what);
  throw ScenarioError(source_, marked ? at.Mark().line + 1 : 0, path, what);
}

std::string child_path(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : path + "." + std::string(key);
}

std::string index_path(const std::string& path, std::size_t index) {
  return path + "[" + std::to_string(index) + "]";
}

std::string describe(const YAML::Node& node) {
  if (!node.IsDefined()) return "nothing";
  if (node.IsNull()) return "null";
  if (node.IsMap()) return "a map";
  if (node.IsSequence()) return "a list";
  if (quoted(node)) return "the string \"" + node.Scalar() + "\"";
  return "'" + node.Scalar() + "'";
}

bool Bounds::contains(double v) const noexcept {
  return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
}

std::string Bounds::text() const {
  const bool low = std::isfinite(lo), high = std::isfinite(hi);
  if (low && !high) {
    if (lo == 0) return lo_open ? "positive" : ">= 0";
    return (lo_open ? "> " : ">= ") + format_number(lo);
  }
  if (!low && high) return (hi_open ? "< " : "<= ") + format_number(hi);
  return std::string("in ") + (lo_open ? "(" : "[") + format_number(lo) + ", " + format_number(hi) +
         (hi_open ? ")" : "]");
}

double number(const Field& f, const Bounds& bounds) {
  const std::string s = number_text(f, "a number");
  const std::optional<double> v = parse_double(s);
  if (!v && is_non_finite_word(s)) f.fail("must be a finite number, got " + f.node.Scalar());
  if (!v) {
    double ignored = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), ignored);
    if (ec == std::errc::result_out_of_range && end == s.data() + s.size())
      f.fail("is out of the range of a double: " + f.node.Scalar());
    f.fail("must be a number, got " + describe(f.node));
  }
  if (!std::isfinite(*v)) f.fail("must be a finite number, got " + f.node.Scalar());
  if (!bounds.contains(*v)) f.fail("must be " + bounds.text() + ", got " + f.node.Scalar());
  return *v;
}

int integer(const Field& f, int lo, int hi) {
  const std::string s = number_text(f, "an integer");
  long long v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec == std::errc::result_out_of_range ||
      (ec == std::errc() && end == s.data() + s.size() && (v < lo || v > hi))) {
    if (hi == std::numeric_limits<int>::max())
      f.fail("must be >= " + std::to_string(lo) + ", got " + f.node.Scalar());
    f.fail("must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
           f.node.Scalar());
  }
  if (ec != std::errc() || end != s.data() + s.size())
    f.fail("must be an integer, got " + describe(f.node));
  return static_cast<int>(v);
}

std::uint64_t unsigned_integer(const Field& f) {
  const std::string s = number_text(f, "a non-negative integer");
  std::uint64_t v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size())
    f.fail("must be an integer in [0, 2^64), got " + describe(f.node));
  return v;
}

bool boolean(const Field& f) {
  if (f.present() && f.node.IsScalar() && !quoted(f.node)) {
    if (f.node.Scalar() == "true") return true;
    if (f.node.Scalar() == "false") return false;
  }
  f.fail("must be true or false, got " + describe(f.node));
}

std::string text(const Field& f) {
  if (!f.present() || !f.node.IsScalar()) f.fail("must be a string, got " + describe(f.node));
  return f.node.Scalar();
}

std::vector<Field> list(const Field& f, std::size_t min_size, std::size_t max_size) {
  const auto count = [](std::size_t n) {
    return std::to_string(n) + (n == 1 ? " entry" : " entries");
  };
  if (!f.present() || !f.node.IsSequence()) f.fail("must be a list, got " + describe(f.node));
  const std::size_t n = f.node.size();
  if (n < min_size || n > max_size) {
    const std::string want = min_size == max_size ? "exactly " + std::to_string(min_size)
                             : max_size == std::numeric_limits<std::size_t>::max()
                                 ? "at least " + std::to_string(min_size)
                                 : std::to_string(min_size) + " to " + std::to_string(max_size);
    f.fail("must have " + want + ", got " + count(n));
  }
  std::vector<Field> out;
  for (std::size_t i = 0; i < n; ++i) out.push_back({f.origin, f.node[i], index_path(f.path, i)});
  return out;
}

std::vector<double> numbers(const Field& f, std::size_t min_size, std::size_t max_size,
                            const Bounds& bounds) {
  std::vector<double> out;
  for (const Field& e : list(f, min_size, max_size)) out.push_back(number(e, bounds));
  return out;
}

Section::Section(Field field, std::initializer_list<std::string_view> keys)
    : Section(std::move(field), std::vector<std::string_view>(keys)) {}

Section::Section(Field field, const std::vector<std::string_view>& keys) : self_(std::move(field)) {
  if (!self_.present() || self_.node.IsNull()) return;
  if (!self_.node.IsMap()) self_.fail("must be a map, got " + describe(self_.node));
  for (auto it = self_.node.begin(); it != self_.node.end(); ++it) {
    const YAML::Node key = it->first;
    if (!key.IsScalar())
      self_.origin->fail(key, self_.path, "keys must be names, got " + describe(key));
    const std::string name = key.Scalar(), path = child_path(self_.path, name);
    bool known = false;
    std::string names;
    for (std::string_view k : keys) {
      known |= k == name;
      names += (names.empty() ? "" : ", ") + std::string(k);
    }
    if (!known) self_.origin->fail(key, path, "unknown key (valid here: " + names + ")");
    if (find(name)) self_.origin->fail(key, path, "appears twice");
    entries_.push_back({name, it->second});
  }
}

const Section::Entry* Section::find(std::string_view key) const {
  for (const Entry& e : entries_)
    if (e.name == key) return &e;
  return nullptr;
}

Field Section::field(std::string_view key) const {
  if (const Entry* e = find(key)) return {self_.origin, e->value, child_path(self_.path, key)};
  return {self_.origin, YAML::Node(YAML::NodeType::Undefined), child_path(self_.path, key)};
}

std::optional<Field> Section::get(std::string_view key) const {
  if (!has(key)) return std::nullopt;
  return field(key);
}

void Section::fail(std::string_view key, const std::string& what) const {
  if (const Entry* e = find(key)) self_.origin->fail(e->value, child_path(self_.path, key), what);
  self_.origin->fail(self_.node, child_path(self_.path, key), what);
}

void Section::read(std::string_view key, double& out, const Bounds& bounds) const {
  if (auto f = get(key)) out = number(*f, bounds);
}

void Section::read(std::string_view key, int& out, int lo, int hi) const {
  if (auto f = get(key)) out = integer(*f, lo, hi);
}

void Section::read(std::string_view key, bool& out) const {
  if (auto f = get(key)) out = boolean(*f);
}

void Section::read_degrees(std::string_view key, double& radians, const Bounds& degrees) const {
  if (auto f = get(key)) radians = deg_to_rad(number(*f, degrees));
}

namespace {

struct Segment {
  std::string key;                   // a map key, or empty for a list index
  std::optional<std::size_t> index;  // a list index
  std::string path;                  // the path up to and including this segment
};

[[noreturn]] void override_error(const std::string& path, const std::string& what) {
  throw ScenarioError("--set", 0, path, what);
}

// "a.b[0][1].c" into its segments; names are letters, digits and underscores.
std::vector<Segment> split_key_path(std::string_view text, const std::string& whole) {
  std::vector<Segment> out;
  std::string path;
  std::size_t i = 0;
  const auto name_char = [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  };
  while (i < text.size()) {
    if (text[i] == '[') {
      const std::size_t close = text.find(']', i);
      const std::string_view digits =
          close == std::string_view::npos ? "" : text.substr(i + 1, close - i - 1);
      std::size_t index = 0;
      const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), index);
      if (out.empty() || digits.empty() || ec != std::errc() ||
          end != digits.data() + digits.size())
        override_error(
            whole,
            "bad key path: '[' must follow a key and hold a list index, as in obstacles[0].height");
      path = index_path(path, index);
      out.push_back({"", index, path});
      i = close + 1;
    } else {
      if (!out.empty()) {
        if (text[i] != '.')
          override_error(whole, "bad key path: expected '.' or '[' after " + path);
        ++i;
      }
      std::size_t end = i;
      while (end < text.size() && name_char(text[end])) ++end;
      if (end == i)
        override_error(whole,
                       "bad key path: expected a key name at position " + std::to_string(i + 1));
      const std::string key(text.substr(i, end - i));
      path = child_path(path, key);
      out.push_back({key, std::nullopt, path});
      i = end;
    }
  }
  if (out.empty()) override_error(whole, "bad key path: empty");
  return out;
}

// The node of the defaults at the same segments, or an undefined node.
YAML::Node defaults_at(const YAML::Node& defaults, const std::vector<Segment>& segments,
                       std::size_t count) {
  YAML::Node cur;
  cur.reset(defaults);
  for (std::size_t i = 0; i < count; ++i) {
    const Segment& s = segments[i];
    const YAML::Node& c = cur;  // const access: never creates nodes
    YAML::Node next;
    if (s.index ? c.IsSequence() && *s.index < c.size() : c.IsMap())
      next.reset(s.index ? c[*s.index] : c[s.key]);
    else
      return YAML::Node(YAML::NodeType::Undefined);
    if (!next.IsDefined()) return next;
    cur.reset(next);
  }
  return cur;
}

}  // namespace

void apply_override(YAML::Node& root, std::string_view text, const YAML::Node& defaults,
                    Origin& origin) {
  const std::size_t eq = text.find('=');
  if (eq == std::string_view::npos)
    override_error(std::string(text), "expected key.path=value, as in camera.width=320");
  const std::string key_text(text.substr(0, eq));
  const std::vector<Segment> segments = split_key_path(key_text, key_text);
  YAML::Node value;
  try {
    value = YAML::Load(std::string(text.substr(eq + 1)));
  } catch (const YAML::Exception& e) {
    override_error(key_text, "the value is not valid YAML: " + e.msg);
  }
  origin.add_override(segments.back().path);
  if (!root.IsDefined() || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  YAML::Node cur = root;
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const Segment& s = segments[i];
    const bool last = i + 1 == segments.size();
    const std::string parent = i == 0 ? "the scenario" : segments[i - 1].path;
    if (!s.index) {
      if (!cur.IsMap() && !cur.IsNull()) override_error(s.path, parent + " is not a map");
      if (last) {
        cur[s.key] = value;
        return;
      }
      YAML::Node next = cur[s.key];
      if (!next.IsDefined() || next.IsNull()) {
        // A list the document lacks starts as the default's, so an index can address its entries.
        const YAML::Node d =
            segments[i + 1].index ? defaults_at(defaults, segments, i + 1) : YAML::Node();
        if (d.IsDefined() && d.IsSequence()) {
          cur[s.key] = YAML::Clone(d);
          origin.add_override(s.path);
        } else {
          cur[s.key] = YAML::Node(YAML::NodeType::Map);
        }
        next.reset(cur[s.key]);
      }
      cur.reset(next);
    } else {
      if (!cur.IsSequence()) override_error(s.path, parent + " is not a list");
      const std::size_t size = cur.size();
      if (*s.index > size)
        override_error(s.path, "index " + std::to_string(*s.index) + " is out of range: " + parent +
                                   " has " + std::to_string(size) +
                                   (size == 1 ? " entry" : " entries") + " (index " +
                                   std::to_string(size) + " appends one)");
      if (*s.index == size) {
        cur.push_back(last ? value : YAML::Node(YAML::NodeType::Map));
        if (last) return;
      }
      if (last) {
        cur[*s.index] = value;
        return;
      }
      YAML::Node next = cur[*s.index];
      cur.reset(next);
    }
  }
}

}  // namespace sightline::sim::yaml
