#pragma once

// Test support, not installed: random joint configurations within limits.

#include <Eigen/Core>
#include <random>

namespace sqgrasp::test {

/// Joint angles drawn uniformly within [lower, upper], joint by joint.
inline Eigen::VectorXd RandomInLimits(const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                                      std::mt19937_64* rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Eigen::VectorXd q(lower.size());
  for (int j = 0; j < lower.size(); ++j) q[j] = lower[j] + (upper[j] - lower[j]) * unit(*rng);
  return q;
}

}  // namespace sqgrasp::test
