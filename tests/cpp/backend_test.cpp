// The backend registry: stable names, honest availability, forceable SIMD targets.
#include <cstdlib>
#include <string>

#include <gtest/gtest.h>

#include "sightline/backend.hpp"
#include "sightline/types.hpp"

namespace sightline {
namespace {

TEST(BackendRegistry, NamesRoundTripAndUnknownNamesListTheValidOnes) {
  for (Backend b : {Backend::Auto, Backend::Scalar, Backend::Simd, Backend::OpenCL})
    EXPECT_EQ(parse_backend(backend_name(b)), b);
  try {
    parse_backend("cuda");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'cuda'"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("scalar, simd, opencl"), std::string::npos);
  }
  EXPECT_THROW(parse_border("wrap"), Error);
  EXPECT_EQ(parse_border("reflect"), Border::Reflect);
}

TEST(BackendRegistry, ScalarAndSimdAreAlwaysThere) {
  const auto list = available_backends();
  ASSERT_GE(list.size(), 2u);
  EXPECT_EQ(list[0], Backend::Scalar);
  EXPECT_EQ(list[1], Backend::Simd);
  EXPECT_EQ(resolve_backend(Backend::Scalar), Backend::Scalar);
  const Backend automatic = resolve_backend(Backend::Auto);
  EXPECT_TRUE(automatic == Backend::Simd || automatic == Backend::OpenCL);
}

TEST(BackendRegistry, OpenClAvailableWhenRequired) {
  const char* required = std::getenv("SIGHTLINE_REQUIRE_OPENCL");
  if (backend_available(Backend::OpenCL)) {
    EXPECT_FALSE(opencl_device().empty());
    EXPECT_EQ(opencl_unavailable_reason(), "");
    EXPECT_EQ(resolve_backend(Backend::OpenCL), Backend::OpenCL);
  } else {
    EXPECT_FALSE(required && std::string(required) == "ON")
        << "SIGHTLINE_REQUIRE_OPENCL is set but OpenCL is unavailable: "
        << opencl_unavailable_reason();
    EXPECT_THROW(resolve_backend(Backend::OpenCL), Error);
    EXPECT_THROW(opencl_device(), Error);
  }
}

TEST(BackendRegistry, EverySimdTargetCanBeForcedAndUnknownOnesAreRejected) {
  const auto targets = simd_targets();
  ASSERT_FALSE(targets.empty());
  for (const std::string& t : targets) {
    set_simd_target(t);
    EXPECT_EQ(simd_target(), t);
  }
  set_simd_target("auto");
  EXPECT_EQ(simd_target(), targets.front());
  try {
    set_simd_target("avx9000");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(targets.front()), std::string::npos) << e.what();
  }
  EXPECT_EQ(simd_target(), targets.front());
}

TEST(BackendRegistry, ThreadCount) {
  set_num_threads(3);
  EXPECT_EQ(num_threads(), 3);
  set_num_threads(0);
  EXPECT_GE(num_threads(), 1);
}

}  // namespace
}  // namespace sightline
