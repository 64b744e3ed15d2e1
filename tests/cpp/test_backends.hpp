// The backend configurations every kernel test template runs over: each SIMD target, and OpenCL.
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sightline/backend.hpp"

namespace sightline::test {

struct Config {
  std::string name;  // the test-name suffix: simd_<target> or opencl
  Backend backend;
  std::string target;  // SIMD target, "" otherwise
  friend void PrintTo(const Config& c, std::ostream* os) { *os << c.name; }
};

inline std::vector<Config> accelerated_configs() {
  std::vector<Config> configs;
  for (const std::string& t : simd_targets()) configs.push_back({"simd_" + t, Backend::Simd, t});
  if (backend_available(Backend::OpenCL)) configs.push_back({"opencl", Backend::OpenCL, ""});
  return configs;
}

// The fixture of every backend test template: forces the SIMD target under test, and restores the
// best target and the default thread count afterwards.
class BackendTest : public ::testing::TestWithParam<Config> {
 protected:
  void SetUp() override {
    if (GetParam().backend == Backend::Simd) set_simd_target(GetParam().target);
  }
  void TearDown() override {
    set_simd_target("auto");
    set_num_threads(0);
  }
};

}  // namespace sightline::test
