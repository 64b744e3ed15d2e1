// What every harness shares: a reader that turns libFuzzer's bytes into sizes, parameters and
// pixels (running out of bytes gives zeros, so every input is a valid draw), and a scratch file for
// the loaders that take paths.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

namespace sightline::fuzz {

class Input {
 public:
  Input(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  std::uint8_t byte() { return pos_ < size_ ? data_[pos_++] : 0; }
  // An integer in [lo, hi].
  int in(int lo, int hi) {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v = v << 8 | byte();
    return lo + static_cast<int>(v % static_cast<std::uint32_t>(hi - lo + 1));
  }
  // Eight raw bytes as a double: NaN, infinities, subnormals and huge values all come up.
  double raw_double() {
    std::uint64_t bits = 0;
    for (int i = 0; i < 8; ++i) bits = bits << 8 | byte();
    double d;
    std::memcpy(&d, &bits, sizeof d);
    return d;
  }
  // Usually a value in [lo, hi], sometimes any double at all.
  double number(double lo, double hi) {
    if (byte() < 16) return raw_double();
    return lo + (hi - lo) * in(0, 1 << 20) / static_cast<double>(1 << 20);
  }
  std::size_t remaining() const { return size_ - pos_; }
  const std::uint8_t* rest() const { return data_ + pos_; }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

// A file in the temporary folder, unique to this process, rewritten by each call.
inline std::string scratch_file(const std::string& extension, const std::uint8_t* data,
                                std::size_t size) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("sightline_fuzz_" + std::to_string(::getpid()) + extension);
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path.string();
}

}  // namespace sightline::fuzz
