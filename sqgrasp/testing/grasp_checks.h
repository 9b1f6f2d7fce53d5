#pragma once

// Test support, not installed: the invariants every output grasp must meet
// (issue 4), checked against the model the grasp was planned on.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "sqgrasp/geometry/plane.h"
#include "sqgrasp/geometry/superquadric.h"
#include "sqgrasp/grasp/grasp.h"
#include "sqgrasp/grasp/gripper.h"

namespace sqgrasp::test {

inline ::testing::AssertionResult GraspMeetsInvariants(const Grasp& grasp, const Superquadric& sq,
                                                       const Plane& table,
                                                       const GripperSpec& gripper,
                                                       const GraspOptions& options) {
  const Eigen::Vector3d a = grasp.approach_W(), y = grasp.closing_W();
  const Eigen::Vector3d tcp = grasp.X_WG.translation();
  const double extent = sq.Support(y) + sq.Support(-y);
  if (grasp.width_m > gripper.max_opening_m + 1e-12) {
    return ::testing::AssertionFailure() << "width " << grasp.width_m << " > max opening";
  }
  if (grasp.width_m < extent - 1e-9) {
    return ::testing::AssertionFailure()
           << "width " << grasp.width_m << " < extent across the closing line " << extent;
  }
  // The closing line inside the object's extent along the approach.
  const double along = a.dot(tcp);
  const double line_along = along + grasp.closing_offset_m;
  if (line_along < -sq.Support(-a) - 1e-9 || line_along > sq.Support(a) + 1e-9) {
    return ::testing::AssertionFailure()
           << "closing line outside the object's extent along the approach";
  }
  if (a.dot(table.normal()) > 1e-9) {
    return ::testing::AssertionFailure() << "approach from below the table";
  }
  // Every body, swept from the pre-grasp, above the table.
  for (const GripperBox& body :
       GripperBodies(gripper, grasp.width_m, options.pregrasp_distance_m)) {
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d sign(corner & 1 ? 1 : -1, corner & 2 ? 1 : -1, corner & 4 ? 1 : -1);
      const Eigen::Vector3d p_W =
          grasp.X_WG * (body.center_G + sign.cwiseProduct(body.half_extents_m));
      if (table.SignedDistance(p_W) < options.table_clearance_m - 1e-9) {
        return ::testing::AssertionFailure()
               << "a gripper corner is " << table.SignedDistance(p_W) << " m above the table";
      }
    }
  }
  // Contacts on the fitted surface, normals within the friction cone.
  const double cone = std::atan(options.friction_coefficient);
  const double pushes[2] = {1.0, -1.0};  // contact 0 is pushed along +y, contact 1 along −y
  for (int k = 0; k < 2; ++k) {
    const Eigen::Vector3d& c = grasp.contact_W[k];
    if (std::abs(sq.SignedRadialDistance(c)) > 1e-6) {
      return ::testing::AssertionFailure()
             << "contact " << k << " is " << sq.SignedRadialDistance(c) << " m off the surface";
    }
    const double angle = std::acos(std::clamp(-sq.Normal(c).dot(pushes[k] * y), -1.0, 1.0));
    if (angle > cone + 1e-9) {
      return ::testing::AssertionFailure() << "contact " << k << " normal " << angle
                                           << " rad from the closing line, cone " << cone;
    }
  }
  // Contacts on the closing line (through the TCP, or ahead of it by the
  // closing offset, short of the fingertips), on either side of it.
  const double max_offset =
      std::max(0.0, gripper.tcp_from_fingertip_m - options.fingertip_contact_margin_m);
  if (grasp.closing_offset_m < 0.0 || grasp.closing_offset_m > max_offset + 1e-12) {
    return ::testing::AssertionFailure()
           << "closing offset " << grasp.closing_offset_m << " outside [0, " << max_offset << "]";
  }
  const Eigen::Vector3d closing_point = tcp + grasp.closing_offset_m * a;
  for (int k = 0; k < 2; ++k) {
    const Eigen::Vector3d d = grasp.contact_W[k] - closing_point;
    if ((d - d.dot(y) * y).norm() > 1e-9) {
      return ::testing::AssertionFailure() << "contact " << k << " is off the closing line";
    }
  }
  if (!((grasp.contact_W[0] - closing_point).dot(y) < 0.0 &&
        (grasp.contact_W[1] - closing_point).dot(y) > 0.0)) {
    return ::testing::AssertionFailure() << "contacts not on the -y and +y sides of the line";
  }
  // A right-handed frame, x = y × z.
  const Eigen::Matrix3d R = grasp.X_WG.linear();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-9 ||
      (R.col(0) - y.cross(a)).norm() > 1e-9) {
    return ::testing::AssertionFailure() << "the grasp frame is not right-handed with x = y × z";
  }
  // Deep enough: the closing line and the pads meet the object (a thin
  // object: half its extent along the approach).
  const double depth = along + sq.Support(-a);  // TCP's depth past the object's near end
  const double pad_overlap =
      std::min(options.min_pad_overlap_m, 0.5 * (sq.Support(a) + sq.Support(-a)));
  if (depth + grasp.closing_offset_m < options.min_insertion_m - 1e-9 ||
      depth + gripper.tcp_from_fingertip_m < pad_overlap - 1e-9) {
    return ::testing::AssertionFailure()
           << "the closing line is only " << depth + grasp.closing_offset_m << " m into the object";
  }
  if (!((grasp.pregrasp_W - (tcp - options.pregrasp_distance_m * a)).norm() < 1e-9)) {
    return ::testing::AssertionFailure() << "pre-grasp not back along the approach";
  }
  return ::testing::AssertionSuccess();
}

}  // namespace sqgrasp::test
