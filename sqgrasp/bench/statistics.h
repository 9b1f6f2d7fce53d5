#pragma once

// Summary statistics shared by the benchmark tools.

#include <algorithm>
#include <vector>

namespace sqgrasp::bench {

/// Linear-interpolation quantile q in [0, 1] of `v`; 0 for an empty input.
inline double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(pos);
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

inline double Median(const std::vector<double>& v) { return Quantile(v, 0.5); }

}  // namespace sqgrasp::bench
