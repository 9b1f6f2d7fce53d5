#include "sqgrasp/pipeline/robot_filter.h"

#include <stdexcept>
#include <string>
#include <utility>

#include "sqgrasp/geometry/pose.h"

namespace sqgrasp {

struct RobotFilter::Arm {
  RobotModel robot;
  Eigen::Isometry3d X_BP;
  Eigen::Isometry3d X_GT;
  std::optional<ReachabilityMap> map;

  Eigen::Isometry3d ToolPose(const Eigen::Isometry3d& X_PG) const { return X_BP * X_PG * X_GT; }

  std::vector<Plane> TableObstacles(const Plane& table_P) const {
    const Plane table_B = TransformPlane(X_BP, table_P);
    // The plane's offset is the base origin's signed height above it.
    if (table_B.offset() < -kMaxBaseBelowTableM) return {};
    return {table_B};
  }

  bool HasFreeIk(const Eigen::Isometry3d& X_PG, const std::vector<Plane>& obstacles_B) const {
    const Eigen::Isometry3d X_BT = ToolPose(X_PG);
    std::optional<ReachabilityMap::Seed> seed;
    if (map) seed = map->NearestSeed(X_BT);
    return robot.CollisionFreeSolution(X_BT, obstacles_B, seed ? &seed->q : nullptr).has_value();
  }

  bool CanExecute(const Eigen::Isometry3d& X_PG, const Eigen::Isometry3d& X_PQ,
                  const Plane& table_P) const {
    const std::vector<Plane> obstacles_B = TableObstacles(table_P);
    return HasFreeIk(X_PG, obstacles_B) && HasFreeIk(X_PQ, obstacles_B);
  }

  std::optional<double> Reachability(const Eigen::Isometry3d& X_PG) const {
    if (!map) return std::nullopt;
    return map->Reachability(ToolPose(X_PG).translation());
  }
};

RobotFilter::RobotFilter(RobotModel robot, const Eigen::Isometry3d& X_BP,
                         const GripperSpec& gripper, std::optional<ReachabilityMap> map) {
  if (!IsRigidTransform(X_BP)) {
    throw std::invalid_argument(
        "RobotFilter(): X_BP (the planner frame in the base frame) is not a finite rigid "
        "transform; pass a proper pose.");
  }
  gripper.Validate();
  if (map && (map->robot() != robot.name() || map->dof() != robot.dof())) {
    throw std::invalid_argument("RobotFilter(): the reachability map is for " + map->robot() +
                                " (" + std::to_string(map->dof()) + " joints), not " +
                                robot.name() + "; build it for the same arm.");
  }
  arm_ = std::make_shared<const Arm>(
      Arm{std::move(robot), X_BP, gripper.X_FG.inverse(), std::move(map)});
}

const RobotModel& RobotFilter::robot() const { return arm_->robot; }
const std::optional<ReachabilityMap>& RobotFilter::map() const { return arm_->map; }
const Eigen::Isometry3d& RobotFilter::X_BP() const { return arm_->X_BP; }

Eigen::Isometry3d RobotFilter::ToolPose(const Eigen::Isometry3d& X_PG) const {
  return arm_->ToolPose(X_PG);
}

std::vector<Plane> RobotFilter::TableObstacles(const Plane& table_P) const {
  return arm_->TableObstacles(table_P);
}

bool RobotFilter::CanExecute(const Eigen::Isometry3d& X_PG, const Eigen::Isometry3d& X_PQ,
                             const Plane& table_P) const {
  return arm_->CanExecute(X_PG, X_PQ, table_P);
}

std::optional<double> RobotFilter::Reachability(const Eigen::Isometry3d& X_PG) const {
  return arm_->Reachability(X_PG);
}

void RobotFilter::ApplyTo(GraspOptions* options) const {
  const std::shared_ptr<const Arm> arm = arm_;
  options->kinematic_filter = [arm](const Eigen::Isometry3d& X_PG, const Eigen::Isometry3d& X_PQ,
                                    const Plane& table_P) {
    return arm->CanExecute(X_PG, X_PQ, table_P);
  };
  if (arm->map) {
    options->reachability = [arm](const Eigen::Isometry3d& X_PG) {
      return arm->Reachability(X_PG);
    };
  } else {
    options->reachability = nullptr;
  }
}

}  // namespace sqgrasp
