#pragma once

// Not installed: the camera-pose check shared by the synthetic renderers.

#include <Eigen/Geometry>
#include <sstream>
#include <string>

#include "sqgrasp/geometry/pose.h"

namespace sqgrasp::internal {

/// Empty when X_WC is a finite rigid transform with the camera above the
/// table z = 0; otherwise what is wrong and what to pass instead.
inline std::string CameraPoseProblem(const Eigen::Isometry3d& X_WC) {
  if (!IsRigidTransform(X_WC)) {
    return "X_WC is not a finite rigid transform; pass a proper rotation.";
  }
  if (!(X_WC.translation().z() > 0.0)) {
    std::ostringstream msg;
    msg << "the camera is at height " << X_WC.translation().z()
        << " m; it must be above the table z = 0.";
    return msg.str();
  }
  return "";
}

}  // namespace sqgrasp::internal
