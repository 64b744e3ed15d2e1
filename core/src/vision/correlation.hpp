// The correlation search's internals (correlation.cpp), shared with track() and the Tracker: the
// checks of its inputs and the backend dispatch of the score surfaces.
#pragma once

#include <span>

#include <opencv2/core.hpp>

#include "fallback/correlation.hpp"
#include "sightline/backend.hpp"
#include "sightline/types.hpp"

namespace sightline::detail {

correlation_kernel::Params checked_correlation_params(int template_size, int search_radius,
                                                      const char* caller);
void check_frames(cv::Size prev, int prev_type, cv::Size curr, int curr_type, const char* caller);
bool template_fits(cv::Point p, int half, cv::Size size) noexcept;
bool search_fits(cv::Point p, int half, int radius, cv::Size size) noexcept;
GrayView gray_view(const cv::Mat& m) noexcept;

// Surfaces of valid queries on a resolved backend (OpenCL: one launch).
void run_surfaces(Backend backend, cv::InputArray prev, cv::InputArray curr,
                  std::span<const correlation_kernel::Query> queries,
                  const correlation_kernel::Params& params, cv::OutputArray surfaces);

// The surfaces of queries on a CPU backend (Scalar or Simd), on the calling thread: each query's
// row is a function of that query alone, whatever the batch (the bits of any split are the same).
void cpu_surfaces(Backend backend, const GrayView& prev, const GrayView& curr,
                  std::span<const correlation_kernel::Query> queries,
                  const correlation_kernel::Params& params, float* surfaces);

}  // namespace sightline::detail
