// Harris corner response: every Sightline backend (scalar, each SIMD target, OpenCL with Mat and
// UMat) and cv::cornerHarris (Mat, and UMat on OpenCV's own OpenCL path), over sizes x threads.
//
// Names: <family>/<variant>/<width>x<height>/threads:<n>, e.g.
// harris/simd:avx3_dl/640x480/threads:1 or opencv/cornerHarris:umat/1280x720/threads:2 (Google
// Benchmark appends /real_time to the OpenCL ones, which are timed by the wall clock: the work
// happens on the device's threads).
//
// Each benchmark checks its output once before it times: Sightline backends must equal the scalar
// reference bit for bit, OpenCV within 1e-5 * max|R|. A failed check, or a backend this machine
// lacks, skips the benchmark with the reason; nothing here aborts the run.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <exception>
#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/core/ocl.hpp>
#include <opencv2/imgproc.hpp>

#include "bench_common.hpp"
#include "sightline/backend.hpp"
#include "sightline/harris.hpp"

namespace sightline::bench {
namespace {

struct Size {
  int width, height;
};
constexpr Size kSizes[] = {{640, 480}, {1280, 720}};
constexpr int kThreads[] = {1, 2};

// The cornerHarris parameters every benchmark uses: cv::cornerHarris(src, dst, 3, 3, 0.04).
constexpr int kBlockSize = 3;
constexpr int kApertureSize = 3;
constexpr double kK = 0.04;

HarrisOptions options_for(Backend backend) {
  HarrisOptions options;
  options.block_size = kBlockSize;
  options.k = kK;
  options.backend = backend;
  return options;
}

// Both libraries get the same thread count (cv::cornerHarris itself is mostly single-threaded).
void set_threads(int n) {
  set_num_threads(n);
  cv::setNumThreads(n);
}

void set_counters(benchmark::State& state, const Case& c) {
  const auto pixels = static_cast<std::int64_t>(c.image.total());
  state.SetItemsProcessed(state.iterations() * pixels);
  // Bytes that must move at least: the 8-bit input read, the float response written.
  state.SetBytesProcessed(state.iterations() * pixels *
                          static_cast<std::int64_t>(sizeof(std::uint8_t) + sizeof(float)));
}

// Skips the benchmark (and returns false) unless `error` is empty.
bool passes(benchmark::State& state, const std::string& error) {
  if (error.empty()) return true;
  state.SkipWithError(error.c_str());
  return false;
}

// Runs a benchmark body, turning any exception into a skipped benchmark with its message.
void guarded(benchmark::State& state, const std::function<void()>& body) {
  try {
    body();
  } catch (const std::exception& e) {
    state.SkipWithError((std::string("exception: ") + e.what()).c_str());
  }
}

std::string opencl_problem() {
  if (!backend_available(Backend::OpenCL))
    return "OpenCL unavailable: " + opencl_unavailable_reason();
  return {};
}

std::string opencv_opencl_problem() {
  if (!cv::ocl::haveOpenCL()) return "OpenCV finds no OpenCL runtime";
  cv::ocl::setUseOpenCL(true);
  if (!cv::ocl::useOpenCL()) return "OpenCV's OpenCL is disabled (no usable device)";
  return {};
}

// "" when the UMat lives in OpenCL device memory; otherwise a UMat benchmark would time host
// copies.
std::string device_resident(const cv::UMat& m) {
  if (m.handle(cv::ACCESS_READ) != nullptr) return {};
  return "the input UMat is in host memory (OpenCV has no OpenCL context here; "
         "set OPENCV_OPENCL_DEVICE, e.g. :CPU: for PoCL)";
}

// --- Sightline, CPU backends: Mat in, Mat out --------------------------------------------------

void bench_cpu(benchmark::State& state, Backend backend, const std::string& target, Size size,
               int threads) {
  guarded(state, [&] {
    set_threads(threads);
    if (backend == Backend::Simd) set_simd_target(target);
    const Case& c = test_case(size.width, size.height);
    const HarrisOptions options = options_for(backend);
    cv::Mat dst;
    harris(c.image, dst, options);
    if (backend == Backend::Simd && simd_target() != target) {
      passes(state, "SIMD target is '" + simd_target() + "', expected '" + target + "'");
      return;
    }
    if (!passes(state, check_bit_exact(c, dst))) return;
    for (auto _ : state) {
      harris(c.image, dst, options);
      benchmark::DoNotOptimize(dst.data);
      benchmark::ClobberMemory();
    }
    set_counters(state, c);
  });
  if (backend == Backend::Simd) set_simd_target("auto");
}

// --- Sightline, OpenCL backend -----------------------------------------------------------------

// Mat in, Mat out: includes the transfers to and from the device.
void bench_opencl_mat(benchmark::State& state, Size size, int threads) {
  guarded(state, [&] {
    if (!passes(state, opencl_problem())) return;
    set_threads(threads);
    const Case& c = test_case(size.width, size.height);
    const HarrisOptions options = options_for(Backend::OpenCL);
    cv::Mat dst;
    harris(c.image, dst, options);  // also builds the program, outside the timing
    if (!passes(state, check_bit_exact(c, dst))) return;
    for (auto _ : state) {
      harris(c.image, dst, options);
      benchmark::DoNotOptimize(dst.data);
      benchmark::ClobberMemory();
    }
    set_counters(state, c);
  });
}

// UMat in, UMat out: the data stays on the device; each iteration waits for the queue to drain.
void bench_opencl_umat(benchmark::State& state, Size size, int threads) {
  guarded(state, [&] {
    if (!passes(state, opencl_problem())) return;
    set_threads(threads);
    const Case& c = test_case(size.width, size.height);
    const HarrisOptions options = options_for(Backend::OpenCL);
    cv::UMat src, dst;
    c.image.copyTo(src);
    if (!passes(state, device_resident(src))) return;
    harris(src, dst, options);
    cv::ocl::finish();
    if (!passes(state, check_bit_exact(c, dst.getMat(cv::ACCESS_READ).clone()))) return;
    for (auto _ : state) {
      harris(src, dst, options);
      cv::ocl::finish();
    }
    set_counters(state, c);
  });
}

// --- OpenCV --------------------------------------------------------------------------------------

void bench_opencv_mat(benchmark::State& state, Size size, int threads) {
  guarded(state, [&] {
    set_threads(threads);
    const Case& c = test_case(size.width, size.height);
    cv::Mat dst;
    cv::cornerHarris(c.image, dst, kBlockSize, kApertureSize, kK);
    if (!passes(state, check_near(c, dst))) return;
    for (auto _ : state) {
      cv::cornerHarris(c.image, dst, kBlockSize, kApertureSize, kK);
      benchmark::DoNotOptimize(dst.data);
      benchmark::ClobberMemory();
    }
    set_counters(state, c);
  });
}

// OpenCV's own OpenCL path (CV_OCL_RUN in cornerHarris takes it for a UMat destination).
void bench_opencv_umat(benchmark::State& state, Size size, int threads) {
  guarded(state, [&] {
    if (!passes(state, opencv_opencl_problem())) return;
    set_threads(threads);
    const Case& c = test_case(size.width, size.height);
    cv::UMat src, dst;
    c.image.copyTo(src);
    if (!passes(state, device_resident(src))) return;
    cv::cornerHarris(src, dst, kBlockSize, kApertureSize, kK);
    cv::ocl::finish();
    if (!passes(state, check_near(c, dst.getMat(cv::ACCESS_READ).clone()))) return;
    for (auto _ : state) {
      cv::cornerHarris(src, dst, kBlockSize, kApertureSize, kK);
      cv::ocl::finish();
    }
    set_counters(state, c);
  });
}

// --- Registration --------------------------------------------------------------------------------

std::string suffix(Size size, int threads) {
  // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on "/" + std::to_string(...).
  std::string s("/");
  s += std::to_string(size.width);
  s += 'x';
  s += std::to_string(size.height);
  s += "/threads:";
  s += std::to_string(threads);
  return s;
}

void register_all() {
  const std::vector<std::string> targets = simd_targets();
  for (const Size size : kSizes) {
    for (const int threads : kThreads) {
      const std::string tail = suffix(size, threads);
      auto cpu = [](benchmark::internal::Benchmark* b) { b->Unit(benchmark::kMicrosecond); };
      auto device = [](benchmark::internal::Benchmark* b) {
        b->Unit(benchmark::kMicrosecond)->UseRealTime();
      };
      cpu(benchmark::RegisterBenchmark(("harris/scalar" + tail).c_str(), bench_cpu, Backend::Scalar,
                                       std::string(), size, threads));
      for (const std::string& target : targets) {
        cpu(benchmark::RegisterBenchmark(("harris/simd:" + target + tail).c_str(), bench_cpu,
                                         Backend::Simd, target, size, threads));
      }
      device(benchmark::RegisterBenchmark(("harris/opencl:mat" + tail).c_str(), bench_opencl_mat,
                                          size, threads));
      device(benchmark::RegisterBenchmark(("harris/opencl:umat" + tail).c_str(), bench_opencl_umat,
                                          size, threads));
      cpu(benchmark::RegisterBenchmark(("opencv/cornerHarris:mat" + tail).c_str(), bench_opencv_mat,
                                       size, threads));
      device(benchmark::RegisterBenchmark(("opencv/cornerHarris:umat" + tail).c_str(),
                                          bench_opencv_umat, size, threads));
    }
  }
}

// Facts that make the numbers readable later, in the console header and the JSON "context".
void add_context() {
  std::string targets;
  for (const std::string& t : simd_targets()) targets += (targets.empty() ? "" : ",") + t;
  benchmark::AddCustomContext("sightline_simd_targets", targets);
  benchmark::AddCustomContext("opencv_version", CV_VERSION);
  try {
    benchmark::AddCustomContext("opencl_device", opencl_device());
  } catch (const std::exception& e) {
    benchmark::AddCustomContext("opencl_device", std::string("none: ") + e.what());
  }
  benchmark::AddCustomContext("harris_parameters", "blockSize=3 ksize=3 k=0.04 reflect101");
  benchmark::AddCustomContext("image_seed", std::to_string(kImageSeed));
}

}  // namespace
}  // namespace sightline::bench

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  sightline::bench::register_all();
  sightline::bench::add_context();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
