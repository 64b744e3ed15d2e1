// The OpenCL backend's device and memory handling. CTest runs these twice: with the tests'
// OPENCV_OPENCL_DEVICE and with it unset, where OpenCV looks for GPUs only and Sightline must find
// a CPU device by itself. Each test runs in a fresh process (gtest_discover_tests), so "before the
// backend was used" really is before.
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <sys/mman.h>
#include <unistd.h>
#include <opencv2/core/ocl.hpp>

#include "sightline/backend.hpp"
#include "sightline/harris.hpp"
#include "sightline/tracking.hpp"
#include "test_images.hpp"

namespace sightline {
namespace {

bool opencl_required() {
  const char* required = std::getenv("SIGHTLINE_REQUIRE_OPENCL");
  return required && std::string(required) == "ON";
}

#define REQUIRE_OPENCL()                                                                        \
  do {                                                                                          \
    if (!backend_available(Backend::OpenCL)) {                                                  \
      ASSERT_FALSE(opencl_required()) << "OpenCL unavailable: " << opencl_unavailable_reason(); \
      GTEST_SKIP() << "OpenCL unavailable: " << opencl_unavailable_reason();                    \
    }                                                                                           \
  } while (0)

cv::Mat scalar_response(const cv::Mat& img) {
  HarrisOptions o;
  o.backend = Backend::Scalar;
  return harris(img, o);
}

HarrisOptions on_opencl() {
  HarrisOptions o;
  o.backend = Backend::OpenCL;
  return o;
}

// Runs call(t, i) for i < calls on each of `threads` threads at once and expects every call to
// return true (the reference's bits) and none to throw.
void expect_every_call_succeeds(int threads, int calls, const std::function<bool(int, int)>& call) {
  std::vector<int> failures(threads, 0), wrong(threads, 0);
  std::vector<std::string> first_error(threads);
  std::vector<std::thread> running;
  for (int t = 0; t < threads; ++t) {
    running.emplace_back([&, t] {
      for (int i = 0; i < calls; ++i) {
        try {
          wrong[t] += !call(t, i);
        } catch (const std::exception& e) {
          if (failures[t]++ == 0) first_error[t] = e.what();
        }
      }
    });
  }
  for (std::thread& th : running) th.join();
  for (int t = 0; t < threads; ++t) {
    EXPECT_EQ(failures[t], 0) << "thread " << t << ": " << first_error[t];
    EXPECT_EQ(wrong[t], 0) << "thread " << t;
  }
}

// Calls from several threads at once: each thread binds its own execution context on first use.
// Fresh UMats (Mat in, UMat in and out, different sizes so the buffer pool keeps allocating) and
// correlation batches interleave; every call must succeed with the reference's bits.
TEST(OpenCLRuntime, FourThreadsCallingAtOnceNeverFail) {
  REQUIRE_OPENCL();
  const std::uint32_t seed = test::test_seed();
  struct Case {
    cv::Mat img, expected, surfaces;
  };
  std::vector<Case> cases;
  const std::vector<cv::Point> templates = {{12, 12}, {20, 15}, {25, 20}};
  CorrelationOptions correlation;
  correlation.search_radius = 4;
  for (const auto& [w, h] : {std::pair{97, 61}, {64, 48}, {160, 120}, {41, 33}}) {
    Case c;
    c.img = test::make_mat(w, h, test::Texture::Natural, seed + static_cast<std::uint32_t>(w));
    c.expected = scalar_response(c.img);
    correlation.backend = Backend::Scalar;
    correlation_surfaces(c.img, c.img, templates, templates, c.surfaces, correlation);
    cases.push_back(std::move(c));
  }
  CorrelationOptions on_device = correlation;
  on_device.backend = Backend::OpenCL;
  expect_every_call_succeeds(4, 1000, [&](int t, int i) {
    const Case& c = cases[static_cast<std::size_t>(i + t) % cases.size()];
    cv::Mat out;
    switch ((i + t) % 3) {
      case 0:
        harris(c.img, out, on_opencl());
        return test::same_bits(c.expected, out);
      case 1: {
        cv::UMat in = c.img.getUMat(cv::ACCESS_READ), result;
        harris(in, result, on_opencl());
        return test::same_bits(c.expected, result.getMat(cv::ACCESS_READ).clone());
      }
      default:
        correlation_surfaces(c.img, c.img, templates, templates, out, on_device);
        return test::same_bits(c.surfaces, out);
    }
  });
}

// PoCL before 7.0 (Debian 12 ships 3.1) keeps one loaded work-group function per kernel, local size
// and grid width, and on completion releases the first one with the kernel's name and local size:
// when a thread's kernel ends while another thread loads a wider variant of the same kernel, the
// wrong variant is released and PoCL aborts ("found->ref_count > 0"). Threads running the same
// kernels over ever wider images make a new variant on nearly every call; the backend must keep
// PoCL out of that (CI hit it in the test above).
TEST(OpenCLRuntime, ThreadsGrowingTheGridWidthTogetherNeverAbort) {
  REQUIRE_OPENCL();
  constexpr int kThreads = 4, kWidths = 24;
  const cv::Mat widest =
      test::make_mat(64 * kThreads * kWidths + 64, 12, test::Texture::Natural, test::test_seed());
  expect_every_call_succeeds(kThreads, kWidths, [&](int t, int i) {
    const cv::Mat img = widest.colRange(0, 64 * (i * kThreads + t + 1) + 7).clone();
    cv::Mat out;
    harris(img, out, on_opencl());
    return i % 6 != t ||
           test::same_bits(scalar_response(img), out);  // a sixth checked: the reference is slow
  });
}

TEST(OpenCLRuntime, SaysWhichDeviceItRunsOn) {
  REQUIRE_OPENCL();
  const std::string device = opencl_device();
  EXPECT_TRUE(device.find("CPU") != std::string::npos || device.find("GPU") != std::string::npos ||
              device.find("accelerator") != std::string::npos)
      << device;
}

TEST(OpenCLRuntime, UMatMadeBeforeTheBackendWasUsed) {
  const cv::Mat img = test::make_mat(97, 61, test::Texture::Natural, test::test_seed());
  cv::UMat early = img.getUMat(cv::ACCESS_READ);  // may live in host memory: no context yet
  REQUIRE_OPENCL();
  cv::UMat out;
  harris(early, out, on_opencl());
  EXPECT_TRUE(test::same_bits(scalar_response(img), out.getMat(cv::ACCESS_READ)));
}

// Between calls OpenCV's own OpenCL use is as the caller left it (off without a device of its own),
// so a UMat made then lives in host memory; the backend must move it to its device.
TEST(OpenCLRuntime, UMatMadeBetweenCalls) {
  REQUIRE_OPENCL();
  const cv::Mat img = test::make_mat(83, 59, test::Texture::Noise, test::test_seed());
  cv::Mat first;
  harris(img, first, on_opencl());
  cv::UMat between = img.getUMat(cv::ACCESS_READ);
  cv::UMat out;
  harris(between, out, on_opencl());
  const cv::Mat expected = scalar_response(img);
  EXPECT_TRUE(test::same_bits(expected, first));
  EXPECT_TRUE(test::same_bits(expected, out.getMat(cv::ACCESS_READ)));
}

// A Mat over memory OpenCV did not allocate, a strided view whose last row ends at an inaccessible
// page: the backend must read exactly the view's pixels (Mat::getUMat would map rows x step bytes).
TEST(OpenCLRuntime, MatOverForeignMemoryEndingAtAGuardPage) {
  REQUIRE_OPENCL();
  const long page = ::sysconf(_SC_PAGESIZE);
  const int width = 53, height = 40, step = 80;
  const std::size_t bytes = static_cast<std::size_t>(step) * (height - 1) + width;
  const std::size_t pages = (bytes + page - 1) / page;
  void* map = ::mmap(nullptr, (pages + 1) * page, PROT_READ | PROT_WRITE,
                     MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  ASSERT_NE(map, MAP_FAILED);
  auto* base = static_cast<std::uint8_t*>(map);
  ASSERT_EQ(::mprotect(base + pages * page, page, PROT_NONE), 0);
  std::uint8_t* data = base + pages * page - bytes;
  const cv::Mat pixels = test::make_mat(width, height, test::Texture::Noise, test::test_seed());
  cv::Mat view(height, width, CV_8UC1, data, step);
  pixels.copyTo(view);
  ASSERT_EQ(::mprotect(base, pages * page, PROT_READ), 0);  // and the input is read-only
  cv::Mat out;
  harris(view, out, on_opencl());
  EXPECT_TRUE(test::same_bits(scalar_response(pixels), out));
  ::munmap(map, (pages + 1) * page);
}

TEST(OpenCLRuntime, LeavesOpenCVsUseOpenCLSettingAsItFoundIt) {
  REQUIRE_OPENCL();
  const cv::Mat img = test::make_mat(64, 48, test::Texture::Smooth, test::test_seed());
  cv::ocl::setUseOpenCL(false);
  cv::UMat out;
  harris(img.getUMat(cv::ACCESS_READ), out, on_opencl());
  EXPECT_FALSE(cv::ocl::useOpenCL());
  EXPECT_TRUE(test::same_bits(scalar_response(img), out.getMat(cv::ACCESS_READ)));
}

}  // namespace
}  // namespace sightline
