// Output files that are either complete or absent: written to a temporary file beside the target,
// flushed to disk, then renamed over it. A failure leaves any earlier file untouched.
#pragma once

#include <cstddef>
#include <filesystem>
#include <span>
#include <string_view>

#include <opencv2/core.hpp>

namespace sightline {

// Writes bytes to path atomically; an Error names the path and the reason on failure.
void write_file_atomically(const std::filesystem::path& path, std::span<const std::byte> bytes);
void write_file_atomically(const std::filesystem::path& path, std::string_view text);

// Encodes image by the path's extension (.png, .jpg, .tiff, ...) and writes it atomically.
void write_image_atomically(const std::filesystem::path& path, const cv::Mat& image);

}  // namespace sightline
