#pragma once

// Helpers shared by the perception readers and writers; not installed.

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <string>

namespace sqgrasp::internal {

/// Extent (largest side of the bounding box) above which a cloud is taken to
/// be in millimetres, or read with a wrong depth scale: no tabletop scene
/// measured in metres is this large.
inline constexpr double kMaxCloudExtentM = 50.0;

/// The extension of `path` in lower case, with its dot (".pcd"), or "".
inline std::string LowercaseExtension(const std::string& path) {
  std::string extension = std::filesystem::path(path).extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return extension;
}

}  // namespace sqgrasp::internal
