#pragma once

// Not installed: a pose as the words the simulator writes for planners and
// kept views (--planner-cmd's {camera_pose}, round_R_view_V.json).

#include <Eigen/Geometry>
#include <sstream>
#include <string>

namespace sqgrasp::sim::internal {

/// "X Y Z QW QX QY QZ" of X, 9 significant digits.
inline std::string PoseWords(const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q(X.linear());
  std::ostringstream out;
  out.precision(9);
  out << X.translation().x() << ' ' << X.translation().y() << ' ' << X.translation().z() << ' '
      << q.w() << ' ' << q.x() << ' ' << q.y() << ' ' << q.z();
  return out.str();
}

}  // namespace sqgrasp::sim::internal
