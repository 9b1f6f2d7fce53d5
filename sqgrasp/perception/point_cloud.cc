#include "sqgrasp/perception/point_cloud.h"

#include <stdexcept>
#include <string>

namespace sqgrasp {

void CloudView::Validate(const char* caller) const {
  const auto fail = [caller](const std::string& problem) {
    throw std::invalid_argument(std::string(caller) + ": the cloud " + problem);
  };
  const std::string n = std::to_string(points.size());
  if (!rgb.empty() && rgb.size() != points.size()) {
    fail("has " + std::to_string(rgb.size()) + " colours for " + n +
         " points; pass one per point or none.");
  }
  if (!sensor_origin.allFinite()) fail("has a non-finite sensor origin; pass a finite point.");
  if (width < 0 || height < 0) {
    fail("grid is " + std::to_string(width) + " x " + std::to_string(height) +
         "; pass 0 x 0 for an unorganised cloud.");
  }
  const long long pixels = static_cast<long long>(width) * height;
  if (!organised()) {
    if (!source_indices.empty()) {
      fail("has pixel indices but no grid (height " + std::to_string(height) +
           "); give its width and height, or no indices.");
    }
    return;
  }
  if (source_indices.size() != points.size()) {
    fail("is organised (" + std::to_string(width) + " x " + std::to_string(height) + ") but has " +
         std::to_string(source_indices.size()) + " pixel indices for " + n +
         " points; pass one per point.");
  }
  for (std::size_t i = 0; i < source_indices.size(); ++i) {
    if (source_indices[i] < 0 || source_indices[i] >= pixels) {
      fail("has point " + std::to_string(i) + " at pixel index " +
           std::to_string(source_indices[i]) + ", outside the " + std::to_string(width) + " x " +
           std::to_string(height) + " grid.");
    }
  }
}

}  // namespace sqgrasp
