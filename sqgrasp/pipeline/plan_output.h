#pragma once

// The sqgrasp/1 documents (DESIGN.md §2) and the viewer scene of a plan:
// the one writer for every front end (the CLI today; the Python module and
// any other front end are to call it too), so that they all write the same
// bytes for the same plan.

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "sqgrasp/fitting/fit.h"
#include "sqgrasp/geometry/plane.h"
#include "sqgrasp/pipeline/planner.h"
#include "sqgrasp/pipeline/scene.h"
#include "sqgrasp/viewer/html_view.h"

namespace sqgrasp {

/// The schema name of every document below.
inline constexpr char kResultSchema[] = "sqgrasp/1";

/// The output frame of a plan: W = C (frame "camera") unless the camera's
/// pose X_WC in a world frame is given (frame "world").
struct OutputFrame {
  std::optional<Eigen::Isometry3d> X_WC;
  const char* name() const { return X_WC ? "world" : "camera"; }
  Eigen::Isometry3d transform() const { return X_WC.value_or(Eigen::Isometry3d::Identity()); }
};

/// Wall time of a run's stages, milliseconds (DESIGN.md §2: after the cloud
/// is loaded).
struct TimingMs {
  double perception = 0.0;
  double fitting = 0.0;
  double grasps = 0.0;
  double total = 0.0;
};

/// The sqgrasp/1 document of a plan, as indented JSON text (two spaces, a
/// final newline), in `frame`: the camera pose (frame "world"), the gripper,
/// the table, every object (with num_grasps and no_grasp_reason; a null
/// superquadric for an object that has no model), the ranked grasps (at most
/// `top_overall`; 0: all), the object to pick first, and the stage times.
std::string PlanJson(const PlanResult& plan, const PlannerOptions& options,
                     const OutputFrame& frame, int top_overall = 0);

/// The sqgrasp/1 document of a scene's fits (`sqgrasp fit SCENE`), in the
/// camera frame: the detected table (when found), every object that has a
/// model (ids are the segment labels), no grasps, the stage times.
std::string SceneFitJson(const SceneResult& scene);

/// The sqgrasp/1 document of one object's fit (`sqgrasp fit --object-only`):
/// object id 1 with `num_points`, the support plane when one was given
/// (without a hull), no grasps. A failed fit (FitTermination::kFailed) has a
/// null superquadric, a null RMS and cost, and its summary's message says why.
std::string ObjectFitJson(const FitResult& fit, int num_points, const std::optional<Plane>& table,
                          const TimingMs& timing);

/// The viewer's scene of a plan in `frame`: the cloud (the planner's input
/// points, in the camera frame) with its segment labels, the table and its
/// hull, the models, and each object's best grasp as gripper boxes at the
/// grasp pose, in the overall ranking's order.
ViewerScene PlanViewerScene(const PlanResult& plan, const PlannerOptions& options,
                            const std::vector<Eigen::Vector3d>& points_C,
                            const Eigen::Vector3d& sensor_origin_C, const OutputFrame& frame,
                            const std::string& title);

}  // namespace sqgrasp
