#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

namespace sqgrasp {

/// log(exp(a) + exp(b)) without overflow; either argument may be -infinity
/// (the log of 0). Shared by every function that evaluates superquadric
/// powers in log space.
inline double LogSumExp(double a, double b) {
  constexpr double kNegInf = -std::numeric_limits<double>::infinity();
  if (a == kNegInf) return b;
  if (b == kNegInf) return a;
  const double hi = std::max(a, b);
  return hi + std::log1p(std::exp(-std::abs(a - b)));
}

}  // namespace sqgrasp
