#include "sqgrasp/geometry/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "sqgrasp/geometry/sampling.h"

namespace sqgrasp {
namespace {

/// Strict order on shapes by volume, then by every parameter, so that the
/// choice of the sampled shape (and so the IoU) is symmetric in its arguments.
bool SampleFirst(const Superquadric& a, const Superquadric& b) {
  if (a.Volume() != b.Volume()) return a.Volume() < b.Volume();
  const auto key = [](const Superquadric& sq) {
    std::vector<double> k{sq.a1(), sq.a2(), sq.a3(), sq.e1(), sq.e2()};
    const Eigen::Matrix4d& m = sq.X_WO().matrix();
    k.insert(k.end(), m.data(), m.data() + 16);
    return k;
  };
  return key(a) < key(b);
}

/// Static k-d tree over 3D points for exact nearest-neighbour queries
/// (median splits on the widest axis, stored implicitly in one array).
class KdTree {
 public:
  explicit KdTree(std::vector<Eigen::Vector3d> points)
      : points_(std::move(points)), axis_(points_.size(), 0) {
    Build(0, points_.size());
  }

  /// Distance from q to the nearest point; +infinity for an empty tree.
  /// `hint` (an index from an earlier query, e.g. of a neighbouring point)
  /// seeds the search bound and is updated to the nearest point's index.
  double NearestDistance(const Eigen::Vector3d& q, std::size_t* hint) const {
    if (points_.empty()) return std::numeric_limits<double>::infinity();
    if (*hint >= points_.size()) *hint = 0;
    double best_sq = (points_[*hint] - q).squaredNorm();
    Search(q, 0, points_.size(), Eigen::Vector3d::Zero(), 0.0, &best_sq, hint);
    return std::sqrt(best_sq);
  }

 private:
  static constexpr std::size_t kLeafSize = 16;

  void Build(std::size_t lo, std::size_t hi) {
    if (hi - lo <= kLeafSize) return;
    Eigen::Vector3d min = points_[lo];
    Eigen::Vector3d max = points_[lo];
    for (std::size_t i = lo + 1; i < hi; ++i) {
      min = min.cwiseMin(points_[i]);
      max = max.cwiseMax(points_[i]);
    }
    int axis;
    (max - min).maxCoeff(&axis);
    const std::size_t mid = lo + (hi - lo) / 2;
    std::nth_element(
        points_.begin() + lo, points_.begin() + mid, points_.begin() + hi,
        [axis](const Eigen::Vector3d& p, const Eigen::Vector3d& q) { return p[axis] < q[axis]; });
    axis_[mid] = axis;
    Build(lo, mid);
    Build(mid + 1, hi);
  }

  /// Visits the subtree [lo, hi) whose cell lies `cell_sq` (squared) away
  /// from q, with per-axis gaps `gap` (Arya & Mount's incremental distance).
  void Search(const Eigen::Vector3d& q, std::size_t lo, std::size_t hi, Eigen::Vector3d gap,
              double cell_sq, double* best_sq, std::size_t* best) const {
    if (hi - lo <= kLeafSize) {
      for (std::size_t i = lo; i < hi; ++i) Consider(q, i, best_sq, best);
      return;
    }
    const std::size_t mid = lo + (hi - lo) / 2;
    const int axis = axis_[mid];
    const double diff = q[axis] - points_[mid][axis];
    Consider(q, mid, best_sq, best);
    const bool left_first = diff < 0.0;
    Search(q, left_first ? lo : mid + 1, left_first ? mid : hi, gap, cell_sq, best_sq, best);
    const double far_sq = cell_sq - gap[axis] * gap[axis] + diff * diff;
    if (far_sq < *best_sq) {
      gap[axis] = diff;
      Search(q, left_first ? mid + 1 : lo, left_first ? hi : mid, gap, far_sq, best_sq, best);
    }
  }

  void Consider(const Eigen::Vector3d& q, std::size_t i, double* best_sq, std::size_t* best) const {
    const double d_sq = (points_[i] - q).squaredNorm();
    if (d_sq < *best_sq) {
      *best_sq = d_sq;
      *best = i;
    }
  }

  std::vector<Eigen::Vector3d> points_;
  std::vector<int> axis_;
};

double MeanNearestDistance(const std::vector<Eigen::Vector3d>& from, const KdTree& to) {
  // Samples come ring by ring: each query's answer seeds the next one.
  double sum = 0.0;
  std::size_t hint = 0;
  for (const Eigen::Vector3d& p : from) sum += to.NearestDistance(p, &hint);
  return sum / static_cast<double>(from.size());
}

}  // namespace

double VolumetricIoU(const Superquadric& a, const Superquadric& b, int samples_per_axis) {
  if (samples_per_axis < 4) {
    std::ostringstream msg;
    msg << "VolumetricIoU(): samples_per_axis = " << samples_per_axis
        << "; at least 4 are needed (48 is the default).";
    throw std::invalid_argument(msg.str());
  }
  const Superquadric& small = SampleFirst(a, b) ? a : b;
  const Superquadric& large = SampleFirst(a, b) ? b : a;
  const double volume_a = a.Volume();
  const double volume_b = b.Volume();

  // Bounding spheres apart: no overlap.
  const double distance = (small.center_W() - large.center_W()).norm();
  if (distance > small.semi_axes().norm() + large.semi_axes().norm()) return 0.0;

  // Cell centres of the small shape's canonical box, tested in both frames.
  const Eigen::Isometry3d X_LS = large.X_WO().inverse(Eigen::Isometry) * small.X_WO();
  const Eigen::Vector3d& half = small.semi_axes();
  const Eigen::Vector3d& large_half = large.semi_axes();
  const Eigen::Vector3d cell = 2.0 * half / samples_per_axis;
  long long inside_both = 0;
  for (int i = 0; i < samples_per_axis; ++i) {
    const double x = -half.x() + (i + 0.5) * cell.x();
    for (int j = 0; j < samples_per_axis; ++j) {
      const double y = -half.y() + (j + 0.5) * cell.y();
      for (int k = 0; k < samples_per_axis; ++k) {
        const Eigen::Vector3d p_S(x, y, -half.z() + (k + 0.5) * cell.z());
        if (small.LogInsideOutsideO(p_S) > 0.0) continue;
        const Eigen::Vector3d p_L = X_LS * p_S;
        if ((p_L.cwiseAbs() - large_half).maxCoeff() > 0.0) continue;
        if (large.LogInsideOutsideO(p_L) <= 0.0) ++inside_both;
      }
    }
  }
  const double intersection =
      std::min({static_cast<double>(inside_both) * cell.prod(), volume_a, volume_b});
  const double union_volume = volume_a + volume_b - intersection;
  return std::clamp(intersection / union_volume, 0.0, 1.0);
}

double ChamferDistance(const Superquadric& a, const Superquadric& b, double spacing_m) {
  if (!(spacing_m > 0.0) || !std::isfinite(spacing_m)) {
    std::ostringstream msg;
    msg << "ChamferDistance(): spacing " << spacing_m
        << " m must be positive and finite (1 mm is the default).";
    throw std::invalid_argument(msg.str());
  }
  const std::vector<Eigen::Vector3d> samples_a = SampleEqualDistance(a, spacing_m);
  const std::vector<Eigen::Vector3d> samples_b = SampleEqualDistance(b, spacing_m);
  const KdTree tree_a(samples_a);
  const KdTree tree_b(samples_b);
  return 0.5 * (MeanNearestDistance(samples_a, tree_b) + MeanNearestDistance(samples_b, tree_a));
}

}  // namespace sqgrasp
