// Plain data shared by every layer: image views, rectangles, border policies and the library's
// error. No OpenCV here. The kernels' own types (Border, border_index, Rect, GrayView,
// FloatImageView) are defined once in fallback/kernel_types.hpp, the ground floor, and are
// sightline:: types here too.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

// Found beside this header once installed (include/sightline/fallback/), through the project root
// in the build tree.
#include "fallback/kernel_types.hpp"

namespace sightline {

// Every error the library reports. The message names the argument and the offending value.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

std::string_view border_name(Border border) noexcept;
// Parses "reflect101", "replicate" or "reflect"; anything else is an Error listing the valid names.
Border parse_border(std::string_view name);

}  // namespace sightline
