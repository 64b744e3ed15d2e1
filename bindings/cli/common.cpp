#include "common.hpp"

#include <algorithm>
#include <filesystem>
#include <optional>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "sightline/stopwatch.hpp"
#include "sightline/types.hpp"

namespace sightline::cli {

namespace {

std::optional<PythonHandOff>& hand_off_override() {
  static std::optional<PythonHandOff> value;
  return value;
}

std::filesystem::path found_package_folder() {
  namespace fs = std::filesystem;
  const fs::path build_tree = SIGHTLINE_BUILD_PYTHON_DIR;
  if (fs::exists(build_tree / "sightline" / "figures.py")) return build_tree;
  std::error_code error;
  const fs::path exe = fs::read_symlink("/proc/self/exe", error);
  if (!error) {
    const fs::path installed =
        (exe.parent_path() / SIGHTLINE_INSTALLED_PYTHON_DIR).lexically_normal();
    if (fs::exists(installed / "sightline" / "figures.py")) return installed;
  }
  return {};
}

}  // namespace

PythonHandOff python_hand_off() {
  if (hand_off_override()) return *hand_off_override();
  return {found_package_folder(), SIGHTLINE_PYTHON_EXECUTABLE};
}

void set_python_hand_off(PythonHandOff hand_off) { hand_off_override() = std::move(hand_off); }

std::filesystem::path python_package_folder() { return python_hand_off().package; }

double median_ms(int repeat, const std::function<void()>& fn) {
  fn();
  std::vector<double> times;
  for (int i = 0; i < repeat; ++i) {
    const Stopwatch watch;
    fn();
    times.push_back(watch.ms());
  }
  std::nth_element(times.begin(), times.begin() + times.size() / 2, times.end());
  return times[times.size() / 2];
}

cv::Mat load_image(const std::string& path) {
  if (!std::filesystem::exists(path)) throw Error("image " + path + " does not exist");
  cv::Mat img;
  try {
    img = cv::imread(path, cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception& e) {  // e.g. a header claiming more pixels than imread allows
    throw Error("image " + path + " cannot be decoded: " + e.err);
  }
  if (img.empty())
    throw Error("image " + path + " cannot be read (not an image OpenCV can decode)");
  return img;
}

std::vector<Backend> chosen_backends(const std::string& list) {
  if (list == "all") return available_backends();
  std::vector<Backend> out;
  std::stringstream ss(list);
  for (std::string name; std::getline(ss, name, ',');) {
    const Backend b = resolve_backend(parse_backend(name));  // unavailable: an Error naming why
    if (std::find(out.begin(), out.end(), b) == out.end()) out.push_back(b);
  }
  return out;
}

std::string join(const std::vector<std::string>& items, const std::string& separator) {
  std::string s;
  for (const auto& item : items) s += (s.empty() ? "" : separator) + item;
  return s;
}

std::string environment_report() {
  std::vector<std::string> names;
  for (Backend b : available_backends()) names.emplace_back(backend_name(b));
  std::ostringstream out;
  out << "  threads     " << num_threads() << "\n";
  out << "  backends    " << join(names) << " (auto -> "
      << backend_name(resolve_backend(Backend::Auto)) << ")\n";
  out << "  SIMD        " << join(simd_targets()) << " (running " << simd_target() << ")\n";
  out << "  OpenCL      "
      << (backend_available(Backend::OpenCL) ? opencl_device() : opencl_unavailable_reason())
      << "\n";
  return out.str();
}

}  // namespace sightline::cli
