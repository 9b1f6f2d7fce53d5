#include "sqgrasp/apps/scene_args.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "sqgrasp/apps/cli_io.h"
#include "sqgrasp/geometry/principal_axes.h"
#include "sqgrasp/perception/depth_io.h"

namespace sqgrasp::cli {

namespace {

// A scene needs this many finite points (as FitSuperquadric needs for one
// object).
constexpr int kMinScenePoints = 10;

}  // namespace

SegmentationOptions BuildSegmentationOptions(const SceneArgs& args) {
  SegmentationOptions options;
  try {
    options.mode = ParseSegmentationMode(args.segmentation);
  } catch (const std::invalid_argument&) {
    throw UsageError("unknown segmentation mode '" + args.segmentation +
                     "', use euclidean or touching");
  }
  if (!args.crop.empty()) {
    if (args.crop.size() != 6) {
      throw UsageError("--crop takes 6 numbers, got " + std::to_string(args.crop.size()) +
                       ", pass XMIN YMIN ZMIN XMAX YMAX ZMAX");
    }
    const Eigen::Vector3d min_m(args.crop[0], args.crop[1], args.crop[2]);
    const Eigen::Vector3d max_m(args.crop[3], args.crop[4], args.crop[5]);
    if (!min_m.allFinite() || !max_m.allFinite() || !(min_m.array() < max_m.array()).all()) {
      std::ostringstream given;
      given << min_m.transpose() << "  " << max_m.transpose();
      throw UsageError(
          "--crop needs finite corners with XMIN < XMAX, YMIN < YMAX and ZMIN < ZMAX, "
          "got " +
          given.str() + ", pass the box's lower corner first");
    }
    options.crop_box = CropBox{min_m, max_m};
  }
  options.seed = args.seed;
  if (args.min_object_points < 1) {
    throw UsageError("--min-object-points is " + std::to_string(args.min_object_points) +
                     ", pass a positive count (stereo cameras: about 1000)");
  }
  options.min_object_points = args.min_object_points;
  options.Validate();
  return options;
}

void AddSceneOptions(CLI::App* command, SceneArgs* args, const std::string& mode_flag) {
  command
      ->add_option("--intrinsics", args->intrinsics,
                   "Pinhole intrinsics YAML (width, height, fx, fy, cx, cy, depth_scale) for a "
                   "16-bit depth PNG INPUT.")
      ->type_name("FILE");
  command
      ->add_option(mode_flag, args->segmentation,
                   "How objects are split: touching (cuts the concave seams where objects "
                   "touch; the default, best on mOSD) or euclidean (gaps only; faster).")
      ->type_name("touching|euclidean")
      ->capture_default_str();
  command
      ->add_option("--crop", args->crop,
                   "Workspace box in the cloud's frame, metres; points outside are ignored.")
      ->expected(6)
      ->allow_extra_args(false)
      ->delimiter(',')
      ->type_name("XMIN YMIN ZMIN XMAX YMAX ZMAX");
  command->add_option("--seed", args->seed, "Seed of the table RANSAC.")->capture_default_str();
  command
      ->add_option("--min-object-points", args->min_object_points,
                   "Smaller segments are not objects (raise it for stereo cameras, whose "
                   "matching leaves floating blobs).")
      ->capture_default_str();
  command->add_flag("--no-model-split", args->no_model_split,
                    "Keep the segments as the segmentation gives them: no model-based split of "
                    "a segment that two superquadrics explain far better than one "
                    "(docs/perception.md).");
  command->add_flag("--no-model-merge", args->no_model_merge,
                    "No model-based merge of a segment that a neighbour's superquadric already "
                    "explains (the inside of a cup cut off at its seams; docs/perception.md).");
}

PointCloud ReadSceneCloud(const std::string& input, const std::string& intrinsics) {
  PointCloud cloud = ReadCloudInput(input, intrinsics);
  if (static_cast<int>(cloud.points.size()) < kMinScenePoints) {
    throw UsageError("INPUT '" + input + "' has " + std::to_string(cloud.points.size()) +
                     " finite points, a scene needs at least " + std::to_string(kMinScenePoints) +
                     ", pass a cloud of the table and its objects");
  }
  const PrincipalAxes axes = ComputePrincipalAxes(cloud.points);
  if (IsCollinear(axes)) {
    std::ostringstream spread;
    spread << std::sqrt(std::max(axes.variances[1], 0.0));
    throw UsageError("INPUT '" + input + "' has its " + std::to_string(cloud.points.size()) +
                     " points on a line (second principal spread " + spread.str() +
                     " m), a scene needs points spread over a surface, pass a cloud of the table "
                     "and its objects");
  }
  return cloud;
}

void WarnWithoutTable(const char* command, const Segmentation& segmentation,
                      const std::string& input) {
  if (segmentation.status != SegmentationStatus::kOk) {
    std::fprintf(stderr, "sqgrasp %s: warning: %s in '%s': no objects\n", command,
                 segmentation.message.c_str(), input.c_str());
  }
}

}  // namespace sqgrasp::cli
