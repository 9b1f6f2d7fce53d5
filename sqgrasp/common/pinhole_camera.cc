#include "sqgrasp/common/pinhole_camera.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "sqgrasp/common/option_checks.h"

namespace sqgrasp {

void PinholeCamera::Validate(std::string_view owner, int max_side) const {
  max_side = std::min(max_side, kMaxSide);
  const std::string sides = "it must be 1 to " + std::to_string(max_side) + " pixels";
  CheckOption(width >= 1 && width <= max_side, owner, "width", width, sides);
  CheckOption(height >= 1 && height <= max_side, owner, "height", height, sides);
  CheckOption(num_pixels() <= kMaxPixels, owner, "width x height",
              static_cast<double>(num_pixels()), "it must be at most 2^26 pixels");
  CheckOption(fx > 0.0 && std::isfinite(fx), owner, "fx", fx,
              "it must be finite and positive (pixels)");
  CheckOption(fy > 0.0 && std::isfinite(fy), owner, "fy", fy,
              "it must be finite and positive (pixels)");
  CheckOption(std::isfinite(cx), owner, "cx", cx, "it must be finite (pixels)");
  CheckOption(std::isfinite(cy), owner, "cy", cy, "it must be finite (pixels)");
}

}  // namespace sqgrasp
