#include "sqgrasp/pipeline/robot_filter.h"

#include <stdexcept>
#include <string>
#include <utility>

#include "sqgrasp/geometry/pose.h"

namespace sqgrasp {

RobotFilter::RobotFilter(RobotModel robot, const Eigen::Isometry3d& X_BP,
                         const GripperSpec& gripper, std::optional<ReachabilityMap> map)
    : robot_(std::move(robot)), X_BP_(X_BP), map_(std::move(map)) {
  if (!IsRigidTransform(X_BP_)) {
    throw std::invalid_argument(
        "RobotFilter(): X_BP (the planner frame in the base frame) is not a finite rigid "
        "transform; pass a proper pose.");
  }
  gripper.Validate();
  X_GT_ = gripper.X_FG.inverse();
  if (map_ && (map_->robot() != robot_.name() || map_->dof() != robot_.dof())) {
    throw std::invalid_argument("RobotFilter(): the reachability map is for " + map_->robot() +
                                " (" + std::to_string(map_->dof()) + " joints), not " +
                                robot_.name() + "; build it for the same arm.");
  }
}

Eigen::Isometry3d RobotFilter::ToolPose(const Eigen::Isometry3d& X_PG) const {
  return X_BP_ * X_PG * X_GT_;
}

std::vector<Plane> RobotFilter::TableObstacles(const Plane& table_P) const {
  const Plane table_B = TransformPlane(X_BP_, table_P);
  // The plane's offset is the base origin's signed height above it.
  if (table_B.offset() < -kMaxBaseBelowTableM) return {};
  return {table_B};
}

bool RobotFilter::HasFreeIk(const Eigen::Isometry3d& X_PG,
                            const std::vector<Plane>& obstacles_B) const {
  const Eigen::Isometry3d X_BT = ToolPose(X_PG);
  std::optional<ReachabilityMap::Seed> seed;
  if (map_) seed = map_->NearestSeed(X_BT);
  return robot_.CollisionFreeSolution(X_BT, obstacles_B, seed ? &seed->q : nullptr).has_value();
}

bool RobotFilter::CanExecute(const Eigen::Isometry3d& X_PG, const Eigen::Isometry3d& X_PQ,
                             const Plane& table_P) const {
  const std::vector<Plane> obstacles_B = TableObstacles(table_P);
  return HasFreeIk(X_PG, obstacles_B) && HasFreeIk(X_PQ, obstacles_B);
}

std::optional<double> RobotFilter::Reachability(const Eigen::Isometry3d& X_PG) const {
  if (!map_) return std::nullopt;
  return map_->Reachability(ToolPose(X_PG).translation());
}

void RobotFilter::ApplyTo(GraspOptions* options) const {
  options->kinematic_filter = [this](const Eigen::Isometry3d& X_PG, const Eigen::Isometry3d& X_PQ,
                                     const Plane& table_P) {
    return CanExecute(X_PG, X_PQ, table_P);
  };
  if (map_) {
    options->reachability = [this](const Eigen::Isometry3d& X_PG) { return Reachability(X_PG); };
  } else {
    options->reachability = nullptr;
  }
}

}  // namespace sqgrasp
