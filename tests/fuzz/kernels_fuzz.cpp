// The kernel entry points with fuzzed sizes, ROIs, parameters and pixels, on every CPU backend and
// SIMD target, against the scalar reference: the same bits, or the same Error.
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "fuzz_input.hpp"
#include "sightline/backend.hpp"
#include "sightline/features.hpp"
#include "sightline/harris.hpp"
#include "sightline/tracking.hpp"
#include "sightline/types.hpp"

namespace {

using namespace sightline;

// The outcome of one call: its bits, or its error message.
struct Outcome {
  std::optional<std::string> error;
  std::vector<std::uint8_t> bits;
  bool operator==(const Outcome&) const = default;
};

template <class F>
Outcome outcome(F&& f) {
  Outcome o;
  try {
    f(o.bits);
  } catch (const Error& e) {
    o.error = e.what();
  }
  return o;
}

void append(std::vector<std::uint8_t>& bits, const void* p, std::size_t n) {
  const auto* b = static_cast<const std::uint8_t*>(p);
  bits.insert(bits.end(), b, b + n);
}
void append(std::vector<std::uint8_t>& bits, const cv::Mat& m) {
  for (int y = 0; y < m.rows; ++y) append(bits, m.ptr(y), m.cols * m.elemSize());
}

// Every CPU configuration: scalar, then the SIMD backend forced to each target.
template <class F>
void check_all(F&& run) {
  const Outcome reference = outcome([&](auto& bits) { run(Backend::Scalar, bits); });
  for (const std::string& target : simd_targets()) {
    set_simd_target(target);
    if (!(outcome([&](auto& bits) { run(Backend::Simd, bits); }) == reference)) std::abort();
  }
  set_simd_target("");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Input in(data, size);
  const int width = in.in(0, 80), height = in.in(0, 60);
  cv::Mat img(height, width, CV_8UC1);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) img.at<std::uint8_t>(y, x) = in.byte();
  set_num_threads(in.in(1, 3));

  HarrisOptions h;
  h.block_size = in.in(1, 17);
  h.k = in.number(-0.3, 0.3);
  h.border = static_cast<Border>(in.in(0, 2));
  if (in.byte() < 64) h.roi = Rect{in.in(-4, 80), in.in(-4, 60), in.in(-2, 80), in.in(-2, 60)};
  check_all([&](Backend b, std::vector<std::uint8_t>& bits) {
    HarrisOptions o = h;
    o.backend = b;
    append(bits, harris(img, o));
  });

  // Selection on the (scalar) response when there is one, else on fuzzed floats.
  cv::Mat response;
  try {
    HarrisOptions o = h;
    o.backend = Backend::Scalar;
    response = harris(img, o);
  } catch (const Error&) {
    response = cv::Mat(std::max(height, 1), std::max(width, 1), CV_32FC1);
    for (int y = 0; y < response.rows; ++y)
      for (int x = 0; x < response.cols; ++x)
        response.at<float>(y, x) = static_cast<float>(in.number(-1, 1));
  }
  FeatureOptions f;
  f.max_features = in.in(-1, 300);
  f.min_distance = in.in(0, 40);
  f.min_strength = in.number(-1, 1);
  f.min_relative_strength = in.number(-0.1, 1.1);
  f.margin = in.in(-1, 30);
  if (in.byte() < 64) f.roi = Rect{in.in(-4, 80), in.in(-4, 60), in.in(-2, 80), in.in(-2, 60)};
  if (in.byte() < 64) f.epipole = cv::Point2d(in.number(-100, 200), in.number(-100, 200));
  f.epipole_weight = in.number(-0.1, 1.1);
  check_all([&](Backend b, std::vector<std::uint8_t>& bits) {
    FeatureOptions o = f;
    o.backend = b;
    for (const Feature& p : select_features(response, o)) append(bits, &p, sizeof p);
  });

  // Correlation surfaces of a few fuzzed windows of the image against itself.
  CorrelationOptions c;
  c.template_size = in.in(1, 33);
  c.search_radius = in.in(0, 33);
  std::vector<cv::Point> templates, searches;
  for (int i = in.in(0, 4); i > 0; --i) {
    templates.emplace_back(in.in(-5, 85), in.in(-5, 65));
    searches.emplace_back(in.in(-5, 85), in.in(-5, 65));
  }
  if (!img.empty()) {
    check_all([&](Backend b, std::vector<std::uint8_t>& bits) {
      CorrelationOptions o = c;
      o.backend = b;
      cv::Mat surfaces;
      correlation_surfaces(img, img, templates, searches, surfaces, o);
      append(bits, surfaces);
    });
  }
  set_num_threads(0);
  return 0;
}
