// The backend configurations every kernel test template runs over: each SIMD target, and OpenCL.
#pragma once

#include <ostream>
#include <string>
#include <vector>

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

}  // namespace sightline::test
