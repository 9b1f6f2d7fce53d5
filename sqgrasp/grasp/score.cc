#include "sqgrasp/grasp/score.h"

namespace sqgrasp {

double GraspScore(const GraspQuality& q, ScoreFormula formula, const GraspScoreWeights& w,
                  double thesis_c) {
  if (formula == ScoreFormula::kThesis) {
    return (q.reachability.value_or(0.0) / 100.0 + thesis_c * q.travel_m - q.distance_to_centre_m) *
           q.height_above_table_m;
  }
  double sum = w.approach * q.approach + w.vertical * q.vertical + w.centre * q.centre +
               w.clearance * q.clearance + w.antipodal * q.antipodal + w.width * q.width;
  double total = w.approach + w.vertical + w.centre + w.clearance + w.antipodal + w.width;
  if (q.reachability) {
    sum += w.reachability * *q.reachability / 100.0;
    total += w.reachability;
  }
  return sum / total;
}

}  // namespace sqgrasp
