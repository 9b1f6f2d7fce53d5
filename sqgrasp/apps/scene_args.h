#pragma once

// The scene options that `segment`, `fit` (without --object-only) and `plan`
// share, and reading their INPUT.

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "sqgrasp/perception/point_cloud.h"
#include "sqgrasp/perception/segmentation.h"

namespace sqgrasp::cli {

// Scene options shared by `segment`, `plan` and `fit` without --object-only.
struct SceneArgs {
  std::string intrinsics;
  std::string segmentation = "touching";
  std::vector<double> crop;
  std::uint64_t seed = 0;
  int min_object_points = SegmentationOptions().min_object_points;
  /// --no-model-split: keep the segments as the segmentation gives them.
  bool no_model_split = false;
  /// --no-model-merge: no model-based merge of segments one model explains.
  bool no_model_merge = false;
};

/// Registers --intrinsics, the segmentation mode (as `mode_flag`), --crop,
/// --seed, --min-object-points, --no-model-split and --no-model-merge.
void AddSceneOptions(CLI::App* command, SceneArgs* args, const std::string& mode_flag);

/// The segmentation options the arguments give (the library's defaults
/// otherwise).
/// @throws UsageError naming the option for a bad mode, crop box or count.
SegmentationOptions BuildSegmentationOptions(const SceneArgs& args);

/// Reads a scene: a PCD/PLY file, or a depth PNG with --intrinsics.
/// @throws UsageError when the cloud cannot describe a scene: fewer than 10
/// finite points, or all of them on a line (README, "Conventions"); the
/// readers' std::invalid_argument for an unreadable file.
PointCloud ReadSceneCloud(const std::string& input, const std::string& intrinsics);

/// A warning on stderr when no table was found: the result has no objects.
void WarnWithoutTable(const char* command, const Segmentation& segmentation,
                      const std::string& input);

}  // namespace sqgrasp::cli
