// Which SIMD targets this machine runs, proven by dispatch: a target that silently fell back to
// another (a missing CPU feature, a target not compiled in, a forcing that does not take) fails
// here.
//
// With SIGHTLINE_EXPECT_TARGETS (comma-separated, best first, e.g. "sve2,sve,neon,emu128") the
// supported targets must be exactly those; with SIGHTLINE_EXPECT_VECTOR_BYTES the best target's
// vectors must have that size (SVE's length is the CPU's: qemu's sve-max-vq). scripts/test-arm64.sh
// sets both for every emulated CPU; without them the test reports what it found.
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "kernel_test_support.hpp"

namespace sightline::kernel_test {
namespace {

std::string joined(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ",") + n;
  return s;
}

const char* env(const char* name) {
  const char* v = std::getenv(name);
  return v && *v ? v : nullptr;
}

TEST(SimdTargets, SupportedTargetsAreTheExpectedOnes) {
  const std::vector<std::string> supported = simd::supported_targets();
  ASSERT_FALSE(supported.empty());
  std::cout << "[ targets  ] supported: " << joined(supported) << "; best: " << supported.front()
            << ", " << simd::dispatched_vector_bytes() << "-byte vectors\n";
  if (const char* expected = env("SIGHTLINE_EXPECT_TARGETS")) {
    EXPECT_EQ(joined(supported), expected);
  }
  if (const char* bytes = env("SIGHTLINE_EXPECT_VECTOR_BYTES")) {
    EXPECT_EQ(simd::dispatched_target(), supported.front());
    EXPECT_EQ(simd::dispatched_vector_bytes(), std::stoul(bytes)) << "on " << supported.front();
  }
}

TEST(SimdTargets, TheBestTargetRunsByDefault) {
  ASSERT_TRUE(simd::try_force_target("auto"));
  EXPECT_EQ(simd::current_target(), simd::supported_targets().front());
  EXPECT_EQ(simd::dispatched_target(), simd::supported_targets().front());
}

TEST(SimdTargets, AForcedTargetIsTheOneThatRuns) {
  for (const std::string& t : simd::supported_targets()) {
    ASSERT_TRUE(simd::try_force_target(t)) << t;
    EXPECT_EQ(simd::current_target(), t);
    EXPECT_EQ(simd::dispatched_target(), t)
        << "forced " << t << ", dispatched " << simd::dispatched_target();
    std::cout << "[ targets  ] " << t << " runs with " << simd::dispatched_vector_bytes()
              << "-byte vectors\n";
  }
  ASSERT_TRUE(simd::try_force_target("auto"));
}

TEST(SimdTargets, UnknownTargetsAreRefusedAndChangeNothing) {
  const std::string before = simd::current_target();
  EXPECT_FALSE(simd::try_force_target("avx9000"));
  EXPECT_EQ(simd::current_target(), before);
  EXPECT_TRUE(simd::try_force_target(""));
  EXPECT_EQ(simd::current_target(), simd::supported_targets().front());
}

}  // namespace
}  // namespace sightline::kernel_test
