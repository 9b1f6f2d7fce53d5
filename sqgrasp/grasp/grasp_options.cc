#include "sqgrasp/grasp/grasp_options.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/common/format.h"
#include "sqgrasp/common/option_checks.h"

namespace sqgrasp {
namespace {

void Require(bool ok, const std::string& field, double value, const std::string& rule) {
  CheckOption(ok, "GraspOptions", field, value, rule);
}

}  // namespace

void CheckGripperReach(const GripperSpec& gripper, const GraspOptions& options) {
  const double reach =
      gripper.finger_depth_m - gripper.tcp_from_fingertip_m - options.palm_clearance_m;
  if (reach < options.min_insertion_m ||
      gripper.finger_depth_m - options.palm_clearance_m < options.min_pad_overlap_m) {
    throw std::invalid_argument(
        "gripper '" + gripper.name + "': its fingers reach only " + FormatNumber(reach) +
        " m past the TCP (" + FormatNumber(gripper.finger_depth_m - options.palm_clearance_m) +
        " m of pad) with the palm clearance " + FormatNumber(options.palm_clearance_m) +
        " m, less than min_insertion_m " + FormatNumber(options.min_insertion_m) +
        " or min_pad_overlap_m " + FormatNumber(options.min_pad_overlap_m) +
        "; check finger_depth_m and tcp_from_fingertip_m.");
  }
}

void GraspOptions::Validate() const {
  contacts.Validate();
  const auto finite_in = IsFiniteIn;
  Require(finite_in(friction_coefficient, 1e-3, 10.0), "friction_coefficient", friction_coefficient,
          "it must be in [0.001, 10]");
  Require(finite_in(tilt_range_rad, 0.0, kPi), "tilt_range_rad", tilt_range_rad,
          "it must be in [0, pi]");
  Require(finite_in(tilt_step_rad, 1e-3, kPi), "tilt_step_rad", tilt_step_rad,
          "it must be in [0.001, pi]");
  Require(finite_in(max_approach_angle_rad, 0.0, 0.5 * kPi + 1e-12), "max_approach_angle_rad",
          max_approach_angle_rad, "it must be in [0, pi/2]: an approach never comes from below");
  Require(finite_in(pregrasp_distance_m, 0.0, 1.0), "pregrasp_distance_m", pregrasp_distance_m,
          "it must be in [0, 1] m");
  Require(finite_in(opening_margin_m, 0.0, 0.1), "opening_margin_m", opening_margin_m,
          "it must be in [0, 0.1] m");
  Require(finite_in(min_opening_margin_m, 0.0, opening_margin_m), "min_opening_margin_m",
          min_opening_margin_m, "it must be in [0, opening_margin_m]");
  Require(finite_in(table_clearance_m, 0.0, 0.1), "table_clearance_m", table_clearance_m,
          "it must be in [0, 0.1] m");
  Require(finite_in(palm_clearance_m, 0.0, 0.1), "palm_clearance_m", palm_clearance_m,
          "it must be in [0, 0.1] m");
  Require(finite_in(min_insertion_m, 0.0, 0.5), "min_insertion_m", min_insertion_m,
          "it must be in [0, 0.5] m");
  Require(finite_in(min_pad_overlap_m, 0.0, 0.5), "min_pad_overlap_m", min_pad_overlap_m,
          "it must be in [0, 0.5] m");
  Require(finite_in(level_lines_within_rad, 0.0, kHalfPi), "level_lines_within_rad",
          level_lines_within_rad, "it must be in [0, pi/2] rad");
  Require(std::isfinite(free_space_margin_m) && free_space_margin_m <= 0.1, "free_space_margin_m",
          free_space_margin_m, "it must be at most 0.1 m (negative: off)");
  Require(sampled_headings >= 0 && sampled_headings <= 360, "sampled_headings", sampled_headings,
          "it must be in [0, 360]");
  Require(finite_in(neighbour_clearance_m, 0.0, 0.05), "neighbour_clearance_m",
          neighbour_clearance_m, "it must be in [0, 0.05] m");
  Require(finite_in(raised_object_min_m, 0.0, 1.0), "raised_object_min_m", raised_object_min_m,
          "it must be in [0, 1] m");
  Require(extra_heights >= 0 && extra_heights <= 20, "extra_heights", extra_heights,
          "it must be in [0, 20]");
  Require(finite_in(fingertip_contact_margin_m, 0.0, 0.5), "fingertip_contact_margin_m",
          fingertip_contact_margin_m, "it must be in [0, 0.5] m");
  Require(finite_in(point_tolerance_m, 0.0, 0.05), "point_tolerance_m", point_tolerance_m,
          "it must be in [0, 0.05] m");
  Require(max_points_in_body >= 0, "max_points_in_body", max_points_in_body,
          "it must be at least 0");
  Require(finite_in(model_sample_spacing_m, 1e-3, 0.05), "model_sample_spacing_m",
          model_sample_spacing_m, "it must be in [0.001, 0.05] m");
  const GraspScoreWeights& w = weights;
  for (const auto& [name, value] :
       {std::pair<const char*, double>{"weights.reachability", w.reachability},
        {"weights.approach", w.approach},
        {"weights.vertical", w.vertical},
        {"weights.centre", w.centre},
        {"weights.clearance", w.clearance},
        {"weights.antipodal", w.antipodal},
        {"weights.width", w.width}}) {
    Require(finite_in(value, 0.0, 1e6), name, value, "a weight must be finite and at least 0");
  }
  Require(w.approach + w.vertical + w.centre + w.clearance + w.antipodal + w.width > 0.0,
          "the sum of the weights without reachability",
          w.approach + w.vertical + w.centre + w.clearance + w.antipodal + w.width,
          "at least one of them must be positive");
  if (preferred_approach_W) {
    Require(preferred_approach_W->allFinite() && preferred_approach_W->norm() > 1e-9,
            "|preferred_approach_W|", preferred_approach_W->norm(),
            "it must be a finite non-zero direction");
  }
  if (home_W) {
    Require(home_W->allFinite(), "home_W", home_W->norm(), "it must be finite");
  }
  Require(finite_in(clearance_cap_m, 1e-4, 1.0), "clearance_cap_m", clearance_cap_m,
          "it must be in [0.0001, 1] m");
  Require(finite_in(thesis_c, -1e6, 1e6), "thesis_c", thesis_c, "it must be finite");
}

}  // namespace sqgrasp
