#pragma once

// The files `sqgrasp-sim --views-dir` writes, as the benchmark tools read
// them.

#include <filesystem>
#include <string>

namespace sqgrasp::bench {

/// A view's exact instance labels (round_R_view_V_labels.pcd), written
/// beside the view itself: ground truth, not a scene.
inline bool IsViewLabelsFile(const std::filesystem::path& path) {
  static const std::string kSuffix = "_labels.pcd";
  const std::string name = path.filename().string();
  return name.size() > kSuffix.size() &&
         name.compare(name.size() - kSuffix.size(), kSuffix.size(), kSuffix) == 0;
}

}  // namespace sqgrasp::bench
