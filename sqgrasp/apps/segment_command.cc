// sqgrasp segment: the table and the objects on it, as JSON
// (sqgrasp-segmentation/1) and optionally a labelled copy of the cloud.

#include <cstdio>
#include <memory>
#include <string>

#include "sqgrasp/apps/cli_io.h"
#include "sqgrasp/apps/commands.h"
#include "sqgrasp/apps/scene_args.h"
#include "sqgrasp/common/stopwatch.h"
#include "sqgrasp/perception/cloud_io.h"
#include "sqgrasp/perception/segmentation.h"
#include "sqgrasp/pipeline/scene.h"

namespace sqgrasp::cli {
namespace {

struct SegmentArgs {
  std::string input;
  SceneArgs scene;
  std::string labels_out;
  std::string output;
};

Json BoundsJson(const Eigen::AlignedBox3d& box) {
  Json json;
  json["min_m"] = ToJson(box.min());
  json["max_m"] = ToJson(box.max());
  return json;
}

int RunSegment(const SegmentArgs& args) {
  const SegmentationOptions options = BuildSegmentationOptions(args.scene);
  if (!args.output.empty()) CheckOutputPath(args.output);
  if (!args.labels_out.empty()) CheckOutputPath(args.labels_out);

  const PointCloud cloud = ReadSceneCloud(args.input, args.scene.intrinsics);
  const Stopwatch loaded;
  // The model-based split and merge need the fits: then the segmentation is
  // FitScene's.
  Segmentation segmentation;
  const bool model_based = !args.scene.no_model_split || !args.scene.no_model_merge;
  if (!model_based) {
    segmentation = SegmentScene(cloud, options);
  } else {
    SceneOptions scene;
    scene.segmentation = options;
    scene.model_split = !args.scene.no_model_split;
    scene.model_merge = !args.scene.no_model_merge;
    segmentation = FitScene(cloud, scene).segmentation;
  }
  const double perception_ms = loaded.ElapsedMs();
  WarnWithoutTable("segment", segmentation, args.input);

  Json document;
  document["schema"] = "sqgrasp-segmentation/1";
  document["frame"] = "camera";
  document["input"] = args.input;
  document["mode"] = ToString(options.mode);
  document["status"] = ToString(segmentation.status);
  document["num_file_points"] = cloud.num_source_points;
  document["num_valid_points"] = static_cast<int>(cloud.points.size());
  if (segmentation.table) {
    Json table;
    table["normal"] = ToJson(segmentation.table->plane.normal());
    table["offset_m"] = segmentation.table->plane.offset();
    table["hull_m"] = Json::array();
    for (const Eigen::Vector3d& p : segmentation.table->hull_m)
      table["hull_m"].push_back(ToJson(p));
    document["table"] = table;
    document["table"]["label"] = kTableLabel;
    document["table"]["num_points"] = segmentation.table->num_points;
  } else {
    document["table"] = nullptr;
  }
  document["objects"] = Json::array();
  for (size_t k = 0; k < segmentation.objects.size(); ++k) {
    const SceneObject& object = segmentation.objects[k];
    Json json;
    json["id"] = kFirstObjectLabel + k;
    json["num_points"] = static_cast<int>(object.point_indices.size());
    json["bounds_m"] = BoundsJson(object.bounds);
    document["objects"].push_back(json);
  }
  document["timing_ms"] = {{"perception", perception_ms}, {"total", loaded.ElapsedMs()}};

  if (!args.labels_out.empty()) {
    WriteLabelledCloud(
        args.input,
        LabelsPerFilePoint(segmentation.labels, cloud.source_indices, cloud.num_source_points),
        args.labels_out, args.scene.intrinsics);
  }
  EmitDocument(document, args.output);
  std::fprintf(stderr, "sqgrasp segment: %zu objects (%s mode%s) in %.1f ms%s%s\n",
               segmentation.objects.size(), ToString(options.mode).c_str(),
               !args.scene.no_model_split && !args.scene.no_model_merge
                   ? ", model-based split and merge"
               : !args.scene.no_model_split ? ", model-based split"
               : !args.scene.no_model_merge ? ", model-based merge"
                                            : "",
               perception_ms, args.labels_out.empty() ? "" : "; labels in ",
               args.labels_out.empty() ? "" : args.labels_out.c_str());
  return kExitSuccess;
}

}  // namespace

Command AddSegmentCommand(CLI::App& app) {
  auto args = std::make_shared<SegmentArgs>();
  CLI::App* segment = app.add_subcommand(
      "segment",
      "Find the table and split the objects on it; write the table plane and hull and each "
      "object's point count and bounds as JSON, and optionally a labelled copy of the cloud.");
  segment
      ->add_option("INPUT", args->input,
                   "Scene in the camera frame, metres: .pcd, .ply, or a 16-bit depth .png with "
                   "--intrinsics. A `label` field in INPUT is never read.")
      ->required()
      ->type_name("FILE");
  AddSceneOptions(segment, &args->scene, "--mode");
  segment
      ->add_option("--labels-out", args->labels_out,
                   "Write INPUT again (same points, order and width x height) with a uint32 "
                   "`label` field: 0 invalid or background, 1 table, 2, 3, ... objects (the ids "
                   "of the JSON). Binary PCD, written atomically.")
      ->type_name("LABELS.pcd");
  segment
      ->add_option("-o,--output", args->output,
                   "Write the JSON result to FILE (atomically) instead of stdout.")
      ->type_name("FILE");
  segment->footer(
      "Example:\n"
      "  sqgrasp segment scene.pcd --labels-out labels.pcd -o segments.json\n"
      "Exit codes: 0 success (also when no table or object is found), 2 bad input or usage, "
      "1 internal error.");
  return {segment, [args] { return RunSegment(*args); }};
}

}  // namespace sqgrasp::cli
