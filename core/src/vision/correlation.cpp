// The public correlation API: argument checks and backend dispatch (fallback, SIMD, OpenCL).
#include <cstdint>
#include <string>
#include <vector>

#include "fallback/correlation.hpp"
#include "kernels/simd/correlation_simd.hpp"
#include "parallel.hpp"
#include "sightline/tracking.hpp"
#include "sightline/types.hpp"
#include "vision/correlation.hpp"
#ifdef SIGHTLINE_HAVE_OPENCL
#include "opencl/runtime.hpp"
#include "vision/correlation_opencl.hpp"
#endif

namespace sightline {
namespace detail {

correlation_kernel::Params checked_correlation_params(int template_size, int search_radius,
                                                      const char* caller) {
  using namespace correlation_kernel;
  if (template_size < kMinTemplateSize || template_size > kMaxTemplateSize ||
      template_size % 2 == 0) {
    throw Error(std::string(caller) + ": template_size must be odd and in 3..31, got " +
                std::to_string(template_size));
  }
  if (search_radius < kMinSearchRadius || search_radius > kMaxSearchRadius) {
    throw Error(std::string(caller) + ": search_radius must be in 1..32, got " +
                std::to_string(search_radius));
  }
  return {template_size, search_radius};
}

void check_frames(cv::Size prev, int prev_type, cv::Size curr, int curr_type, const char* caller) {
  const std::string who(caller);
  if (prev.empty()) throw Error(who + ": prev is empty");
  if (curr.empty()) throw Error(who + ": curr is empty");
  if (prev_type != CV_8UC1)
    throw Error(who + ": prev must be 8-bit one-channel (CV_8UC1), got " +
                cv::typeToString(prev_type));
  if (curr_type != CV_8UC1)
    throw Error(who + ": curr must be 8-bit one-channel (CV_8UC1), got " +
                cv::typeToString(curr_type));
  if (prev != curr) {
    throw Error(who + ": prev and curr differ in size (" + std::to_string(prev.width) + "x" +
                std::to_string(prev.height) + " and " + std::to_string(curr.width) + "x" +
                std::to_string(curr.height) + ")");
  }
}

// In 64 bits: a position near INT_MAX plus the half-width once overflowed and passed the test.
bool template_fits(cv::Point p, int half, cv::Size size) noexcept {
  const std::int64_t x = p.x, y = p.y, h = half;
  return x - h >= 0 && y - h >= 0 && x + h < size.width && y + h < size.height;
}

bool search_fits(cv::Point p, int half, int radius, cv::Size size) noexcept {
  return template_fits(p, half + radius, size);
}

GrayView gray_view(const cv::Mat& m) noexcept {
  return {m.ptr<std::uint8_t>(), static_cast<std::ptrdiff_t>(m.step), m.cols, m.rows};
}

void run_surfaces(Backend backend, cv::InputArray prev, cv::InputArray curr,
                  std::span<const correlation_kernel::Query> queries,
                  const correlation_kernel::Params& params, cv::OutputArray surfaces) {
  const int rows = static_cast<int>(queries.size());
  const int cols = static_cast<int>(params.surface_size());
#ifdef SIGHTLINE_HAVE_OPENCL
  if (backend == Backend::OpenCL) {
    const opencl::Activation active;
    const auto upload = [](cv::InputArray in) {
      cv::UMat u;
      if (in.isUMat()) u = in.getUMat();
      if (u.empty() || u.handle(cv::ACCESS_READ) == nullptr) {
        u.release();
        in.copyTo(u);  // pixel by pixel: never map memory OpenCV does not own (see harris.cpp)
      }
      return u;
    };
    cv::UMat result;
    if (rows == 0) {
      result.create(0, cols, CV_32FC1);
    } else {
      opencl::correlation_surfaces(upload(prev), upload(curr), queries, params, result);
    }
    if (surfaces.isUMat()) {
      surfaces.assign(result);
    } else {
      result.copyTo(surfaces);
    }
    return;
  }
#endif
  const cv::Mat f1 = prev.getMat(), f2 = curr.getMat();
  surfaces.create(rows, cols, CV_32FC1);
  cv::Mat out = surfaces.getMat();
  if (rows == 0) return;
  float* data = out.ptr<float>();
  const GrayView v1 = gray_view(f1), v2 = gray_view(f2);
  parallel_strips(rows, 4, [&](int begin, int end) {
    cpu_surfaces(backend, v1, v2, queries.subspan(begin, end - begin), params,
                 data + static_cast<std::size_t>(begin) * cols);
  });
}

void cpu_surfaces(Backend backend, const GrayView& prev, const GrayView& curr,
                  std::span<const correlation_kernel::Query> queries,
                  const correlation_kernel::Params& params, float* surfaces) {
  if (backend == Backend::Scalar) {
    correlation_kernel::surfaces_reference(prev, curr, queries, params, surfaces);
  } else {
    correlation_kernel::simd::surfaces(
        prev, curr, queries, params, surfaces,
        thread_scratch(correlation_kernel::simd::workspace_bytes(params)));
  }
}

}  // namespace detail

namespace {

// The batch, its errors naming `who`; `single`: one feature, so its errors say no "feature 0".
void surfaces_for(cv::InputArray prev, cv::InputArray curr, std::span<const cv::Point> templates,
                  std::span<const cv::Point> searches, cv::OutputArray surfaces,
                  const CorrelationOptions& options, const char* who, bool single) {
  const correlation_kernel::Params params =
      detail::checked_correlation_params(options.template_size, options.search_radius, who);
  detail::check_frames(prev.size(), prev.type(), curr.size(), curr.type(), who);
  if (templates.size() != searches.size()) {
    throw Error(std::string(who) + ": templates and searches differ in length (" +
                std::to_string(templates.size()) + " and " + std::to_string(searches.size()) + ")");
  }
  const cv::Size size = prev.size();
  const int half = params.template_size / 2;
  std::vector<correlation_kernel::Query> queries(templates.size());
  for (std::size_t i = 0; i < templates.size(); ++i) {
    const cv::Point t = templates[i], s = searches[i];
    const std::string feature = single ? "" : "feature " + std::to_string(i) + ": ";
    if (!detail::template_fits(t, half, size)) {
      throw Error(std::string(who) + ": " + feature + "the " +
                  std::to_string(params.template_size) + "x" +
                  std::to_string(params.template_size) + " template at (" + std::to_string(t.x) +
                  ", " + std::to_string(t.y) + ") does not fit in prev");
    }
    if (!detail::search_fits(s, half, params.search_radius, size)) {
      throw Error(std::string(who) + ": " + feature + "the search area of radius " +
                  std::to_string(params.search_radius) + " at (" + std::to_string(s.x) + ", " +
                  std::to_string(s.y) + ") does not fit in curr");
    }
    queries[i] = {t.x, t.y, s.x, s.y};
  }
  const Backend backend = resolve_backend(options.backend);
  try {
    detail::run_surfaces(backend, prev, curr, queries, params, surfaces);
  } catch (const cv::Exception& e) {
    throw Error(std::string(who) + ": OpenCV error: " + e.what());
  }
}

}  // namespace

void correlation_surfaces(cv::InputArray prev, cv::InputArray curr,
                          std::span<const cv::Point> templates, std::span<const cv::Point> searches,
                          cv::OutputArray surfaces, const CorrelationOptions& options) {
  surfaces_for(prev, curr, templates, searches, surfaces, options, "correlation_surfaces", false);
}

cv::Mat correlation_surface(const cv::Mat& prev, const cv::Mat& curr, cv::Point at,
                            cv::Point predicted, const CorrelationOptions& options) {
  cv::Mat rows;
  const cv::Point t[1] = {at}, s[1] = {predicted};
  surfaces_for(prev, curr, t, s, rows, options, "correlation_surface", true);
  const int side = 2 * options.search_radius + 1;
  return rows.reshape(1, side).clone();
}

}  // namespace sightline
