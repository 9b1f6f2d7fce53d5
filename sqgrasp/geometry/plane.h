#pragma once

#include <Eigen/Geometry>

namespace sqgrasp {

/// An oriented plane n·p + d = 0 with unit normal n. For a support surface n
/// points up, towards the camera's side, and a point is above the plane when
/// n·p + d > 0 (DESIGN.md §2, `--table`).
class Plane {
 public:
  /// Normalises (normal, offset) by |normal|.
  /// @throws std::invalid_argument when the normal is not finite or shorter
  /// than 1e-9, or the offset is not finite.
  Plane(const Eigen::Vector3d& normal, double offset);

  /// Unit normal.
  const Eigen::Vector3d& normal() const { return normal_; }
  /// d in n·p + d = 0, metres.
  double offset() const { return offset_; }
  /// Signed distance of p above the plane, metres.
  double SignedDistance(const Eigen::Vector3d& p) const { return normal_.dot(p) + offset_; }
  /// Orthogonal projection of p onto the plane.
  Eigen::Vector3d Project(const Eigen::Vector3d& p) const {
    return p - SignedDistance(p) * normal_;
  }

 private:
  Eigen::Vector3d normal_;
  double offset_;
};

/// The plane given in frame A, expressed in frame B, for X_BA the pose of A
/// in B: n_B = R_BA n_A, d_B = d_A − n_B · p_BA.
Plane TransformPlane(const Eigen::Isometry3d& X_BA, const Plane& plane_A);

}  // namespace sqgrasp
