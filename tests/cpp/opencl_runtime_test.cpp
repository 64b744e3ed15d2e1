// The OpenCL backend's device and memory handling. CTest runs these twice: with the tests'
// OPENCV_OPENCL_DEVICE and with it unset, where OpenCV looks for GPUs only and Sightline must find a
// CPU device by itself. Each test runs in a fresh process (gtest_discover_tests), so "before the
// backend was used" really is before.
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/core/ocl.hpp>
#include <sys/mman.h>
#include <unistd.h>

#include "sightline/backend.hpp"
#include "sightline/harris.hpp"
#include "test_images.hpp"

namespace sightline {
namespace {

bool opencl_required() {
  const char* required = std::getenv("SIGHTLINE_REQUIRE_OPENCL");
  return required && std::string(required) == "ON";
}

#define REQUIRE_OPENCL()                                                                  \
  do {                                                                                    \
    if (!backend_available(Backend::OpenCL)) {                                            \
      ASSERT_FALSE(opencl_required()) << "OpenCL unavailable: " << opencl_unavailable_reason(); \
      GTEST_SKIP() << "OpenCL unavailable: " << opencl_unavailable_reason();              \
    }                                                                                     \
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

TEST(OpenCLRuntime, SaysWhichDeviceItRunsOn) {
  REQUIRE_OPENCL();
  const std::string device = opencl_device();
  EXPECT_TRUE(device.find("CPU") != std::string::npos || device.find("GPU") != std::string::npos ||
              device.find("accelerator") != std::string::npos)
      << device;
}

TEST(OpenCLRuntime, UMatMadeBeforeTheBackendWasUsed) {
  const cv::Mat img = test::make_image(97, 61, test::Texture::Natural, test::test_seed());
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
  const cv::Mat img = test::make_image(83, 59, test::Texture::Noise, test::test_seed());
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
  void* map = ::mmap(nullptr, (pages + 1) * page, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  ASSERT_NE(map, MAP_FAILED);
  auto* base = static_cast<std::uint8_t*>(map);
  ASSERT_EQ(::mprotect(base + pages * page, page, PROT_NONE), 0);
  std::uint8_t* data = base + pages * page - bytes;
  const cv::Mat pixels = test::make_image(width, height, test::Texture::Noise, test::test_seed());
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
  const cv::Mat img = test::make_image(64, 48, test::Texture::Smooth, test::test_seed());
  cv::ocl::setUseOpenCL(false);
  cv::UMat out;
  harris(img.getUMat(cv::ACCESS_READ), out, on_opencl());
  EXPECT_FALSE(cv::ocl::useOpenCL());
  EXPECT_TRUE(test::same_bits(scalar_response(img), out.getMat(cv::ACCESS_READ)));
}

}  // namespace
}  // namespace sightline
