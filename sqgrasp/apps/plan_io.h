#pragma once

// The `sqgrasp plan` and `sqgrasp demo` outputs: the sqgrasp/1 document with
// grasps (DESIGN.md §2) and the viewer scene, both in the output frame.

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "sqgrasp/apps/cli_io.h"
#include "sqgrasp/pipeline/planner.h"
#include "sqgrasp/viewer/html_view.h"

namespace sqgrasp::cli {

/// The output frame: W = C (frame "camera") unless a camera pose X_WC is
/// given (frame "world").
struct OutputFrame {
  std::optional<Eigen::Isometry3d> X_WC;
  const char* name() const { return X_WC ? "world" : "camera"; }
  Eigen::Isometry3d transform() const { return X_WC.value_or(Eigen::Isometry3d::Identity()); }
};

/// A pose from X Y Z QW QX QY QZ (metres; a unit quaternion, normalised when
/// its norm is within 1e-3 of 1), given as `option` (its name in messages).
/// @throws UsageError for a wrong count, non-finite values or a quaternion
/// that is not unit.
Eigen::Isometry3d ParsePose(const std::vector<double>& values, const std::string& option);

/// The sqgrasp/1 document of a plan: table, every object (with num_grasps and
/// no_grasp_reason), the ranked grasps (at most top_overall, 0: all), the
/// object to pick first, and the stage times.
Json PlanDocument(const PlanResult& plan, const PlannerOptions& options, const OutputFrame& frame,
                  int top_overall);

/// The viewer's scene of a plan: the cloud with its segment labels, table,
/// models and each object's best grasp (gripper boxes at the grasp pose), in the
/// output frame.
ViewerScene PlanViewerScene(const PlanResult& plan, const PlannerOptions& options,
                            const std::vector<Eigen::Vector3d>& points_C,
                            const Eigen::Vector3d& sensor_origin_C, const OutputFrame& frame,
                            const std::string& title);

}  // namespace sqgrasp::cli
