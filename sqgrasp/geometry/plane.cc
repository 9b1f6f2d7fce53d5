#include "sqgrasp/geometry/plane.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace sqgrasp {

Plane::Plane(const Eigen::Vector3d& normal, double offset) {
  const double norm = normal.norm();
  if (!normal.allFinite() || !std::isfinite(offset) || !(norm > 1e-9)) {
    std::ostringstream msg;
    msg << "Plane(): normal (" << normal.x() << ", " << normal.y() << ", " << normal.z()
        << ") with offset " << offset
        << " is not a plane; the normal must be finite and non-zero, the offset finite.";
    throw std::invalid_argument(msg.str());
  }
  normal_ = normal / norm;
  offset_ = offset / norm;
}

Plane TransformPlane(const Eigen::Isometry3d& X_BA, const Plane& plane_A) {
  const Eigen::Vector3d n_B = X_BA.linear() * plane_A.normal();
  return Plane(n_B, plane_A.offset() - n_B.dot(X_BA.translation()));
}

}  // namespace sqgrasp
