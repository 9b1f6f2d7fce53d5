#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "sqgrasp/grasp/grasp.h"
#include "sqgrasp/grasp/gripper.h"
#include "sqgrasp/pipeline/scene.h"

namespace sqgrasp {

/// Options of the whole planner: perception and fitting, then grasps.
struct PlannerOptions {
  SceneOptions scene;
  GripperSpec gripper = GripperPreset("franka");
  GraspOptions grasp;
  /// At most this many grasps per object are kept (best first); 0 keeps all.
  int top_per_object = 5;
  /// Observed points become obstacles on a grid of this cell size (one
  /// centroid per occupied cell) ...
  double obstacle_voxel_m = 0.01;
  /// ... within this distance of the objects' bounding box, ...
  double obstacle_margin_m = 0.3;
  /// ... more than this above the table (lower points are table noise; the
  /// table itself is the plane) ...
  double obstacle_min_height_m = 0.01;
  /// ... and in a cell with at least this many input points (a single point
  /// in a cell is sensor noise: a flying pixel, a stereo speck).
  int obstacle_min_points_per_cell = 2;
  /// A model whose centre, seen from the sensor, lies more than this outside
  /// its object's silhouette (the bounding rectangle of its points' viewing
  /// directions, at the points' distance) is not grasped: the centroid of a
  /// convex body always projects inside it, so the fit is wrong (a concave
  /// piece, such as a cup's inner wall, fitted with a convex model lies
  /// beside it). Negative: no check. Metres.
  double max_centre_outside_silhouette_m = 0.01;
  /// Wall-time budget of the grasp stage (collision world and every
  /// object's hypotheses, after fitting), milliseconds: hypotheses are tried
  /// best first and those not started when it has run out are skipped
  /// (GraspOptions::deadline), so a busy scene gets fewer grasps, not a late
  /// answer. 50 ms keeps a 640 × 480 scene within 100 ms on two threads.
  /// 0: no budget.
  double grasp_budget_ms = 50.0;

  /// @throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

/// Grasps planned for one scene object.
struct PlannedObject {
  /// Index into PlanResult::scene.objects.
  int scene_index = -1;
  /// At most top_per_object grasps, best first (object_index is scene_index).
  std::vector<Grasp> grasps;
  /// How many admissible grasps were found before the cut to top_per_object.
  int num_grasps = 0;
  /// Why there is none (unfitted, too wide, every grasp collides, ...).
  std::string no_grasp_reason;
  GraspRejections rejected;
  int num_hypotheses = 0;
  /// Hypotheses skipped because the grasp stage's time budget ran out.
  int num_skipped = 0;
};

/// One grasp in the overall ranking.
struct RankedGrasp {
  int object = -1;  ///< index into PlanResult::objects (= scene index)
  int grasp = -1;   ///< index into that object's grasps
};

/// The planner's result, in the input cloud's frame.
struct PlanResult {
  SceneResult scene;
  std::vector<PlannedObject> objects;  ///< parallel to scene.objects
  /// All kept grasps over all objects, best first.
  std::vector<RankedGrasp> ranking;
  /// The object to pick first when clearing the table: the one with the best
  /// grasp (index into objects); empty when nothing is graspable.
  std::optional<int> pick_first;
  /// Wall times, milliseconds: collision world + grasp synthesis, and the
  /// whole Plan() (perception + fitting + grasps).
  double grasps_ms = 0.0;
  double total_ms = 0.0;

  /// Hypotheses skipped over all objects because grasp_budget_ms ran out.
  int NumSkipped() const {
    int skipped = 0;
    for (const PlannedObject& object : objects) skipped += object.num_skipped;
    return skipped;
  }

  const Grasp& RankedGraspAt(std::size_t rank) const {
    return objects[ranking[rank].object].grasps[ranking[rank].grasp];
  }
};

/// The next pick of a table-clearing loop: the best grasp of the object to
/// pick first, or none with the reason.
struct NextPick {
  bool found = false;
  int object = -1;  ///< index into the plan's objects
  std::uint32_t label = 0;
  Grasp grasp;
  std::string reason;  ///< why nothing was found (no table, no graspable object)
  PlanResult plan;
};

/// Plans grasps on a cloud: segmentation and superquadric fits (FitScene),
/// then antipodal grasps on every fitted object (PlanObjectGrasps) against
/// a collision world of all models and the observed points, in parallel.
/// Immutable; Plan() may be called from several threads.
class Planner {
 public:
  /// @throws std::invalid_argument for invalid options.
  explicit Planner(PlannerOptions options);

  const PlannerOptions& options() const { return options_; }

  /// Plans on a cloud in the camera frame C (its sensor origin the camera
  /// centre); the result is in the same frame.
  /// @throws std::invalid_argument for an inconsistent cloud or non-finite
  /// points.
  PlanResult Plan(const CloudView& cloud) const;
  /// The same for bare points, `sensor_origin` in their frame.
  PlanResult Plan(const std::vector<Eigen::Vector3d>& points,
                  const Eigen::Vector3d& sensor_origin) const;

  /// Plan(), then the best grasp of the best object: one step of clearing a
  /// table (pick it, take a new view, call again).
  NextPick PlanNext(const CloudView& cloud) const;
  NextPick PlanNext(const std::vector<Eigen::Vector3d>& points,
                    const Eigen::Vector3d& sensor_origin) const;

 private:
  PlannerOptions options_;
};

}  // namespace sqgrasp
