#include "sqgrasp/common/pinhole_camera.h"

#include <cmath>
#include <string>

#include "sqgrasp/common/option_checks.h"

namespace sqgrasp {

void PinholeCamera::Validate(std::string_view owner) const {
  CheckOption(width >= 1 && width <= kMaxSide, owner, "width", width,
              "it must be 1 to 65536 pixels");
  CheckOption(height >= 1 && height <= kMaxSide, owner, "height", height,
              "it must be 1 to 65536 pixels");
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
