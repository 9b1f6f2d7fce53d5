#pragma once

#include <optional>

namespace sqgrasp {

/// How a grasp's score is formed (DESIGN.md §5).
enum class ScoreFormula {
  /// Every term mapped to [0, 1] and averaged with GraspScoreWeights; the
  /// score is in [0, 1].
  kNormalized,
  /// Thesis eq. 5.11 as printed, G = (RI/100 + c·t − d)·s, with t the travel
  /// from `home` to the pre-grasp (m), d the TCP's distance from the centre
  /// (m), s the TCP's height above the table (m) and RI = 0 without a map.
  /// Mixed units; kept for comparison.
  kThesis,
};

/// Weights of the normalised score's terms (each term is in [0, 1]; a weight
/// of 0 drops the term). See GraspQuality for the terms.
struct GraspScoreWeights {
  double reachability = 1.0;  ///< RI/100, only when a reachability function is set
  double approach = 0.5;      ///< approach from the robot's side (the thesis's t)
  double vertical = 1.0;      ///< approach along the preferred direction
  double centre = 1.0;        ///< TCP close to the superquadric's centre (the thesis's d)
  double clearance = 0.5;     ///< TCP high above the table (the thesis's s)
  double antipodal = 1.0;     ///< contact normals well inside the friction cone
  double width = 0.5;         ///< room to spare in the opening
};

/// The terms of one grasp's score (each normalised term in [0, 1]) and the
/// raw quantities they come from.
struct GraspQuality {
  double antipodal = 0.0;  ///< 1 − worst contact angle / atan(μ)
  double approach = 0.0;   ///< (1 + a·u)/2, u from home towards the object
  double vertical = 0.0;   ///< (1 + a·p)/2, p the preferred direction
  double centre = 0.0;     ///< 1 − min(1, d / largest semi-axis)
  double clearance = 0.0;  ///< min(1, s / clearance_cap_m)
  double width = 0.0;      ///< 1 − opening / max opening
  /// RI (0–100; 0 outside the map); std::nullopt without a reachability function.
  std::optional<double> reachability;
  double worst_contact_angle_rad = 0.0;
  double distance_to_centre_m = 0.0;
  double height_above_table_m = 0.0;
  double travel_m = 0.0;
  double angle_from_preferred_rad = 0.0;
};

/// The score of a grasp from its quality terms (DESIGN.md §5): kNormalized,
/// the weighted mean of the terms in [0, 1] (reachability only when the
/// quality has it); kThesis, eq. 5.11 as printed with the normalising factor
/// `thesis_c` (1/m).
double GraspScore(const GraspQuality& quality, ScoreFormula formula,
                  const GraspScoreWeights& weights, double thesis_c);

}  // namespace sqgrasp
