#include "harris_command.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <sstream>

#include <opencv2/core/ocl.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common.hpp"
#include "demo_image.hpp"
#include "sightline/backend.hpp"
#include "sightline/harris.hpp"
#include "sightline/io.hpp"
#include "sightline/types.hpp"

namespace sightline::cli {
namespace {

bool same_bits(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  for (int y = 0; y < a.rows; ++y)
    if (std::memcmp(a.ptr(y), b.ptr(y), a.cols * a.elemSize()) != 0) return false;
  return true;
}

// A heat map of the corner strength: the positive response on a log scale spanning four decades
// below the strongest corner (so weak corners still show), through the inferno colour map; edges
// and flat areas (R <= 0) show the image, dimmed, underneath.
cv::Mat heat_map(const cv::Mat& response, const cv::Mat& image) {
  double peak = 0;
  cv::minMaxLoc(response, nullptr, &peak);
  cv::Mat strength = cv::max(response, 0.0f);
  if (peak > 0) strength *= 1e4 / peak;
  cv::log(strength + 1.0f, strength);
  cv::Mat gray, colour;
  strength.convertTo(gray, CV_8U, 255.0 / std::log(1e4 + 1.0));
  cv::applyColorMap(gray, colour, cv::COLORMAP_INFERNO);
  cv::Mat backdrop;
  cv::cvtColor(image, backdrop, cv::COLOR_GRAY2BGR);
  cv::addWeighted(colour, 1.0, backdrop, 0.35, 0.0, colour);
  return colour;
}

struct Row {
  std::string name;
  double ms;
  std::string check;
};

}  // namespace

void HarrisCommand::add_options(CLI::App& app) {
  CLI::App* cmd = &app;
  cmd->add_option("image", image_,
                  "8-bit image to process (any format OpenCV reads; colour is "
                  "converted to gray). Default: a built-in 640x480 test scene");
  cmd->add_option("--block-size", block_size_, "window size of the structure tensor (odd, 3..15)")
      ->capture_default_str();
  cmd->add_option("-k", k_, "Harris free parameter k (eq. 2)")->capture_default_str();
  cmd->add_option("--border", border_, "border extension: reflect101, replicate or reflect")
      ->capture_default_str();
  cmd->add_option("--roi", roi_, "region of interest: x y width height")->expected(4);
  cmd->add_option("--repeat", repeat_, "timed runs per backend (the median is shown)")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--threads", threads_, "threads for the CPU backends (0: all cores)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  cmd->add_option("-o,--output", output_, "heat map to write (PNG); empty string: none")
      ->capture_default_str();
  cmd->add_option("--backends", backends_,
                  "comma-separated backends to run (scalar, simd, opencl, "
                  "auto) or all")
      ->capture_default_str();
}

int HarrisCommand::run() {
  if (!output_.empty() && !cv::haveImageWriter(output_)) {
    throw Error("--output " + output_ +
                ": OpenCV has no image writer for this extension (use .png)");
  }
  const cv::Mat img = image_.empty() ? demo_image() : load_image(image_);
  HarrisOptions options;
  options.block_size = block_size_;
  options.k = k_;
  options.border = parse_border(border_);
  if (!roi_.empty()) options.roi = Rect{roi_[0], roi_[1], roi_[2], roi_[3]};
  set_num_threads(threads_);

  // The reference first: it also validates every argument before anything is timed.
  HarrisOptions scalar = options;
  scalar.backend = Backend::Scalar;
  const cv::Mat reference = harris(img, scalar);

  const std::vector<Backend> backends = chosen_backends(backends_);
  const std::vector<std::string> targets = simd_targets();
  std::printf("Sightline Harris response (reference paper, eqs. 1-2)\n");
  std::printf("  image       %s, %dx%d\n", image_.empty() ? "built-in test scene" : image_.c_str(),
              img.cols, img.rows);
  std::printf("  parameters  block_size %d, k %g, border %s", options.block_size, options.k,
              std::string(border_name(options.border)).c_str());
  if (options.roi)
    std::printf(", roi %d %d %d %d", options.roi->x, options.roi->y, options.roi->width,
                options.roi->height);
  std::printf("\n");
  std::printf("%s\n", environment_report().c_str());

  std::vector<Row> rows;
  bool all_agree = true;
  auto timed = [&](const std::string& name, HarrisOptions opts) {
    cv::Mat out;
    const double ms = median_ms(repeat_, [&] { harris(img, out, opts); });
    const bool agree = same_bits(reference, out);
    all_agree = all_agree && agree;
    rows.push_back({name, ms,
                    opts.backend == Backend::Scalar ? "reference"
                    : agree                         ? "identical bits"
                                                    : "DIFFERENT BITS"});
  };
  for (Backend b : backends) {
    HarrisOptions opts = options;
    opts.backend = b;
    if (b == Backend::Simd) {
      const std::string running = simd_target();
      for (const auto& target : targets) {
        set_simd_target(target);
        timed("simd:" + target, opts);
      }
      set_simd_target(running == targets.front() ? "auto" : running);
    } else if (b == Backend::OpenCL) {
      timed("opencl (Mat)", opts);
      const cv::UMat src = img.getUMat(cv::ACCESS_READ);
      cv::UMat dst;
      const double ms = median_ms(repeat_, [&] {
        harris(src, dst, opts);
        cv::ocl::finish();
      });
      const bool agree = same_bits(reference, dst.getMat(cv::ACCESS_READ));
      all_agree = all_agree && agree;
      rows.push_back({"opencl (UMat)", ms, agree ? "identical bits" : "DIFFERENT BITS"});
    } else {
      timed(std::string(backend_name(b)), opts);
    }
  }

  // OpenCV on the same pixels (whole image: it has no ROI; compare on the ROI part).
  const int cv_border = options.border == Border::Replicate ? cv::BORDER_REPLICATE
                        : options.border == Border::Reflect ? cv::BORDER_REFLECT
                                                            : cv::BORDER_REFLECT_101;
  cv::Mat opencv;
  const bool use_ocl = cv::ocl::useOpenCL();
  cv::ocl::setUseOpenCL(false);
  const double cv_ms = median_ms(
      repeat_, [&] { cv::cornerHarris(img, opencv, options.block_size, 3, options.k, cv_border); });
  cv::ocl::setUseOpenCL(use_ocl);
  if (options.roi)
    opencv =
        opencv(cv::Rect(options.roi->x, options.roi->y, options.roi->width, options.roi->height));
  double peak = 0;
  cv::minMaxLoc(cv::abs(reference), nullptr, &peak);
  char diff[96];
  std::snprintf(diff, sizeof diff, "max |diff| %.2g of max |R|",
                peak > 0 ? cv::norm(reference, opencv, cv::NORM_INF) / peak : 0.0);
  rows.push_back({"cv::cornerHarris", cv_ms, diff});

  std::printf("  %-18s %10s %14s   %s\n", "backend", "median ms", "vs OpenCV", "result");
  for (const Row& r : rows) {
    char ratio[32];
    std::snprintf(ratio, sizeof ratio, "%.2fx", cv_ms / r.ms);
    std::printf("  %-18s %10.3f %14s   %s\n", r.name.c_str(), r.ms, ratio, r.check.c_str());
  }
  std::printf("  (median of %d runs; \"vs OpenCV\" > 1 is faster than cv::cornerHarris on a Mat)\n",
              repeat_);

  if (!output_.empty()) {
    const cv::Mat shown =
        options.roi
            ? img(cv::Rect(options.roi->x, options.roi->y, options.roi->width, options.roi->height))
            : img;
    write_image_atomically(output_, heat_map(reference, shown));
    std::printf("\nheat map written to %s\n", output_.c_str());
  }
  if (!all_agree) {
    std::fprintf(stderr, "error: a backend's response differs from the reference\n");
    return 1;
  }
  return 0;
}

}  // namespace sightline::cli
