// The public Harris API: argument checks, backend dispatch, and the cv::cornerHarris drop-in.
#include "sightline/harris.hpp"

#include <cmath>
#include <string>

#include <opencv2/imgproc.hpp>

#include "fallback/harris.hpp"
#include "kernels/simd/harris_simd.hpp"
#include "parallel.hpp"
#include "vision/harris.hpp"
#ifdef SIGHTLINE_HAVE_OPENCL
#include "opencl/runtime.hpp"
#include "vision/harris_opencl.hpp"
#endif

namespace sightline {
namespace {

std::string rect_text(const Rect& r) {
  return "(x=" + std::to_string(r.x) + ", y=" + std::to_string(r.y) +
         ", width=" + std::to_string(r.width) + ", height=" + std::to_string(r.height) + ")";
}

void check_options(const HarrisOptions& o) {
  if (o.block_size < harris_kernel::kMinBlockSize || o.block_size > harris_kernel::kMaxBlockSize ||
      o.block_size % 2 == 0) {
    throw Error("harris: block_size must be odd and in 3..15, got " + std::to_string(o.block_size));
  }
  if (!std::isfinite(o.k)) throw Error("harris: k must be finite, got " + std::to_string(o.k));
}

// The ROI to compute (the whole image without one); throws unless it is non-empty and inside.
Rect checked_roi(const HarrisOptions& o, int width, int height) {
  if (!o.roi) return {0, 0, width, height};
  const Rect r = *o.roi;
  if (r.width <= 0 || r.height <= 0 || r.x < 0 || r.y < 0 || r.x > width - r.width ||
      r.y > height - r.height) {
    throw Error("harris: roi " + rect_text(r) + " is empty or not inside the " +
                std::to_string(width) + "x" + std::to_string(height) + " image");
  }
  return r;
}

void check_source(int type, int width, int height) {
  if (width <= 0 || height <= 0) throw Error("harris: src is empty");
  if (type != CV_8UC1) {
    throw Error("harris: src must be 8-bit one-channel (CV_8UC1), got " + cv::typeToString(type));
  }
}

harris_kernel::Params params_of(const HarrisOptions& o) { return {o.block_size, o.k, o.border}; }

// The CPU backends on plain views; arguments already checked.
void run_cpu(Backend backend, GrayView src, Rect roi, const harris_kernel::Params& params,
             FloatImageView dst, bool cached_output = false) {
  if (backend == Backend::Scalar) {
    harris_kernel::response_reference(src, roi, params, dst);
    return;
  }
  const harris_kernel::simd::Job job{
      src, roi, params, harris_kernel::response_scale(params.block_size), dst, cached_output};
  const std::size_t scratch = harris_kernel::simd::workspace_bytes(job);
  // A strip recomputes block_size - 1 rows of warm-up; 32 rows keeps that overhead small.
  detail::parallel_strips(roi.height, 32, [&](int begin, int end) {
    harris_kernel::simd::response_rows(job, begin, end, detail::thread_scratch(scratch));
  });
}

GrayView view_of(const cv::Mat& m) {
  return {m.ptr<std::uint8_t>(), static_cast<std::ptrdiff_t>(m.step), m.cols, m.rows};
}

FloatImageView view_of_float(cv::Mat& m) {
  return {m.ptr<float>(), static_cast<std::ptrdiff_t>(m.step), m.cols, m.rows};
}

std::optional<Border> border_of_opencv(int border_type) {
  switch (border_type) {
    case cv::BORDER_REFLECT_101:
      return Border::Reflect101;
    case cv::BORDER_REPLICATE:
      return Border::Replicate;
    case cv::BORDER_REFLECT:
      return Border::Reflect;
    default:
      return std::nullopt;
  }
}

}  // namespace

void harris(GrayView src, FloatImageView dst, const HarrisOptions& options) {
  check_options(options);
  if (src.data == nullptr) throw Error("harris: src is empty (null data)");
  check_source(CV_8UC1, src.width, src.height);
  if (src.stride < src.width) {
    throw Error("harris: src stride " + std::to_string(src.stride) + " is less than its width " +
                std::to_string(src.width));
  }
  const Rect roi = checked_roi(options, src.width, src.height);
  if (dst.data == nullptr || dst.width != roi.width || dst.height != roi.height ||
      dst.stride < static_cast<std::ptrdiff_t>(roi.width * sizeof(float))) {
    throw Error("harris: dst must be a " + std::to_string(roi.width) + "x" +
                std::to_string(roi.height) + " float image, got " + std::to_string(dst.width) +
                "x" + std::to_string(dst.height) + " with stride " + std::to_string(dst.stride));
  }
  const Backend backend = resolve_backend(options.backend);
  if (backend == Backend::OpenCL) {
    throw Error("harris: the plain-view API runs on the CPU backends; pass a cv::UMat for opencl");
  }
  run_cpu(backend, src, roi, params_of(options), dst);
}

namespace {

void harris_any(cv::InputArray src, cv::OutputArray dst, const HarrisOptions& options,
                bool cached_output) {
  check_options(options);
  if (src.empty()) throw Error("harris: src is empty");
  const cv::Size size = src.size();
  check_source(src.type(), size.width, size.height);
  const Rect roi = checked_roi(options, size.width, size.height);
  const Backend backend = resolve_backend(options.backend);
  const harris_kernel::Params params = params_of(options);
  try {
#ifdef SIGHTLINE_HAVE_OPENCL
    if (backend == Backend::OpenCL) {
      const opencl::Activation
          active;  // before any UMat is made here, so that it lives on our device
      cv::UMat usrc;
      if (src.isUMat()) {
        usrc = src.getUMat();
      }
      if (usrc.empty() || usrc.handle(cv::ACCESS_READ) == nullptr) {
        // A Mat is uploaded pixel by pixel (Mat::getUMat would map rows x step bytes of memory it
        // may not own); a UMat made before our context existed lives in host memory and moves the
        // same way.
        usrc.release();
        src.copyTo(usrc);
      }
      cv::UMat result;
      opencl::harris_response(usrc, roi, params, result);
      if (dst.isUMat()) {
        dst.assign(result);
      } else {
        result.copyTo(dst);
      }
      return;
    }
#endif
    const cv::Mat msrc = src.getMat();
    dst.create(roi.height, roi.width, CV_32FC1);
    cv::Mat mdst = dst.getMat();
    if (mdst.data == msrc.data) throw Error("harris: dst must not share memory with src");
    run_cpu(backend, view_of(msrc), roi, params, view_of_float(mdst), cached_output);
  } catch (const cv::Exception& e) {
    throw Error(std::string("harris: OpenCV error: ") + e.what());
  }
}

}  // namespace

void harris(cv::InputArray src, cv::OutputArray dst, const HarrisOptions& options) {
  harris_any(src, dst, options, false);
}

void detail::harris_for_selection(const cv::Mat& src, cv::Mat& dst, const HarrisOptions& options) {
  harris_any(src, dst, options, true);
}

std::optional<harris_kernel::simd::Job> detail::harris_selection_job(const cv::Mat& src,
                                                                     cv::Mat& dst,
                                                                     const HarrisOptions& options) {
  if (options.roi || resolve_backend(options.backend) != Backend::Simd) return std::nullopt;
  check_options(options);
  if (src.empty()) throw Error("harris: src is empty");
  check_source(src.type(), src.cols, src.rows);
  dst.create(src.rows, src.cols, CV_32FC1);
  if (dst.data == src.data) throw Error("harris: dst must not share memory with src");
  const harris_kernel::Params params = params_of(options);
  return harris_kernel::simd::Job{view_of(src),
                                  {0, 0, src.cols, src.rows},
                                  params,
                                  harris_kernel::response_scale(params.block_size),
                                  view_of_float(dst),
                                  /*cached_output=*/true};
}

cv::Mat harris(const cv::Mat& src, const HarrisOptions& options) {
  cv::Mat dst;
  harris(cv::InputArray(src), cv::OutputArray(dst), options);
  return dst;
}

void cornerHarris(cv::InputArray src, cv::OutputArray dst, int blockSize, int ksize, double k,
                  int borderType) {
  const std::optional<Border> border = border_of_opencv(borderType);
  const bool accelerated = src.type() == CV_8UC1 && !src.empty() && ksize == 3 &&
                           blockSize >= harris_kernel::kMinBlockSize &&
                           blockSize <= harris_kernel::kMaxBlockSize && blockSize % 2 == 1 &&
                           std::isfinite(k) && border.has_value();
  if (!accelerated) {
    cv::cornerHarris(src, dst, blockSize, ksize, k, borderType);
    return;
  }
  HarrisOptions options;
  options.block_size = blockSize;
  options.k = k;
  options.border = *border;
  // OpenCV's T-API convention: UMat in and out runs on the OpenCL device when there is one.
  options.backend = src.isUMat() && dst.isUMat() && backend_available(Backend::OpenCL)
                        ? Backend::OpenCL
                        : Backend::Simd;
  harris(src, dst, options);
}

}  // namespace sightline
