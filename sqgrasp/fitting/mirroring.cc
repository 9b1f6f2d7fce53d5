#include "sqgrasp/fitting/internal/mirroring.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "sqgrasp/common/angles.h"

namespace sqgrasp::internal {
namespace {

// Samples of the free-space test: latitudes and longitudes of a fixed grid.
constexpr int kViolationEta = 16, kViolationOmega = 32;

// sign(v)·|v|^e for the grid, from precomputed log|v| (one exp, no pow).
void GridPowers(const std::vector<double>& log_abs, const std::vector<double>& sign, double e,
                std::vector<double>* out) {
  out->resize(log_abs.size());
  for (size_t k = 0; k < log_abs.size(); ++k) (*out)[k] = sign[k] * std::exp(e * log_abs[k]);
}

// log|cos|, log|sin| and their signs over the grid's angles (built once).
struct SurfaceGrid {
  std::vector<double> log_cos_eta, log_sin_eta, sign_sin_eta, ones_eta;
  std::vector<double> log_cos_omega, log_sin_omega, sign_cos_omega, sign_sin_omega;
  SurfaceGrid() {
    for (int i = 0; i < kViolationEta; ++i) {
      const double eta = -kPi / 2 + kPi * (i + 0.5) / kViolationEta;
      log_cos_eta.push_back(std::log(std::cos(eta)));  // cos > 0 inside the open range
      log_sin_eta.push_back(std::log(std::abs(std::sin(eta))));
      sign_sin_eta.push_back(eta < 0 ? -1.0 : 1.0);
      ones_eta.push_back(1.0);
    }
    for (int j = 0; j < kViolationOmega; ++j) {
      const double omega = -kPi + 2 * kPi * (j + 0.5) / kViolationOmega;
      log_cos_omega.push_back(std::log(std::abs(std::cos(omega))));
      log_sin_omega.push_back(std::log(std::abs(std::sin(omega))));
      sign_cos_omega.push_back(std::cos(omega) < 0 ? -1.0 : 1.0);
      sign_sin_omega.push_back(std::sin(omega) < 0 ? -1.0 : 1.0);
    }
  }
};

}  // namespace

FreeSpaceImage::FreeSpaceImage(const std::vector<Eigen::Vector3d>& points,
                               const Eigen::Vector3d& origin)
    : origin_(origin) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  axis_ = (mean - origin).normalized();
  if (!axis_.allFinite()) axis_ = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d helper =
      std::abs(axis_.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  ex_ = axis_.cross(helper).normalized();
  ey_ = axis_.cross(ex_);
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  std::vector<Eigen::Vector3d> projected;
  projected.reserve(points.size());
  for (const auto& p : points) {
    const Eigen::Vector3d uvd = Project(p);
    if (!(uvd.z() > 0)) continue;
    projected.push_back(uvd);
    lo = lo.cwiseMin(uvd.head<2>());
    hi = hi.cwiseMax(uvd.head<2>());
  }
  if (projected.size() < 3) return;
  const double area = std::max((hi - lo).prod(), 1e-12);
  cell_ = 1.5 * std::sqrt(area / static_cast<double>(projected.size()));
  cell_ = std::max(cell_, std::sqrt(area) / 128.0);  // at most ~130 cells a side
  origin_uv_ = lo - Eigen::Vector2d::Constant(2 * cell_);
  width_ = static_cast<int>((hi.x() - lo.x()) / cell_) + 5;
  height_ = static_cast<int>((hi.y() - lo.y()) / cell_) + 5;
  std::vector<double> depth(static_cast<size_t>(width_) * height_, kEmpty);
  for (const auto& uvd : projected) {
    const int i = Col(uvd.x()), j = Row(uvd.y());
    double& d = depth[static_cast<size_t>(j) * width_ + i];
    d = std::min(d, uvd.z());
  }
  depth_.assign(depth.size(), kEmpty);
  for (int j = 1; j + 1 < height_; ++j)
    for (int i = 1; i + 1 < width_; ++i) {
      double d = kEmpty;
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di)
          d = std::min(d, depth[static_cast<size_t>(j + dj) * width_ + i + di]);
      depth_[static_cast<size_t>(j) * width_ + i] = d;
    }
}

bool FreeSpaceImage::SawFreeSpaceAt(const Eigen::Vector3d& p, double tolerance) const {
  if (depth_.empty()) return false;
  const Eigen::Vector3d uvd = Project(p);
  if (!(uvd.z() > 0)) return false;
  const double fi = (uvd.x() - origin_uv_.x()) / cell_, fj = (uvd.y() - origin_uv_.y()) / cell_;
  if (fi < 0 || fj < 0 || fi >= width_ || fj >= height_) return true;
  const double observed = depth_[static_cast<size_t>(fj) * width_ + static_cast<size_t>(fi)];
  if (observed == kEmpty) return true;
  return uvd.z() < observed - tolerance;
}

Eigen::Vector3d FreeSpaceImage::Project(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d d = p - origin_;
  const double depth = d.dot(axis_);
  return Eigen::Vector3d(d.dot(ex_) / depth, d.dot(ey_) / depth, depth);
}

int FreeSpaceImage::Col(double u) const {
  return std::clamp(static_cast<int>((u - origin_uv_.x()) / cell_), 0, width_ - 1);
}

int FreeSpaceImage::Row(double v) const {
  return std::clamp(static_cast<int>((v - origin_uv_.y()) / cell_), 0, height_ - 1);
}

// The grid is separable: 8 rows of powers instead of a pow per sample.
double SurfaceViolation(const FitModel& m, const FreeSpaceImage& image,
                        const Eigen::Vector3d& sensor_origin, const Plane* table) {
  static const SurfaceGrid grid;
  const double a1 = m.shape[0], a2 = m.shape[1], a3 = m.shape[2], e1 = m.shape[3], e2 = m.shape[4];
  std::vector<double> ce, se, cn, sn, cw, sw, cwn, swn;
  GridPowers(grid.log_cos_eta, grid.ones_eta, e1, &ce);
  GridPowers(grid.log_sin_eta, grid.sign_sin_eta, e1, &se);
  GridPowers(grid.log_cos_eta, grid.ones_eta, 2.0 - e1, &cn);
  GridPowers(grid.log_sin_eta, grid.sign_sin_eta, 2.0 - e1, &sn);
  GridPowers(grid.log_cos_omega, grid.sign_cos_omega, e2, &cw);
  GridPowers(grid.log_sin_omega, grid.sign_sin_omega, e2, &sw);
  GridPowers(grid.log_cos_omega, grid.sign_cos_omega, 2.0 - e2, &cwn);
  GridPowers(grid.log_sin_omega, grid.sign_sin_omega, 2.0 - e2, &swn);
  int facing = 0, violating = 0;
  for (int i = 0; i < kViolationEta; ++i) {
    for (int j = 0; j < kViolationOmega; ++j) {
      const Eigen::Vector3d p_W =
          m.R_WO * Eigen::Vector3d(a1 * ce[i] * cw[j], a2 * ce[i] * sw[j], a3 * se[i]) + m.p_WO;
      const Eigen::Vector3d n_W =
          m.R_WO * Eigen::Vector3d(cn[i] * cwn[j] / a1, cn[i] * swn[j] / a2, sn[i] / a3);
      if (n_W.dot(sensor_origin - p_W) <= 0) continue;
      if (table && table->SignedDistance(p_W) < 0.005) continue;
      ++facing;
      violating += image.SawFreeSpaceAt(p_W, kFreeSpaceDepthTolerance);
    }
  }
  return facing > 0 ? static_cast<double>(violating) / facing : 0.0;
}

WeightedCloud MirroredCloud(const std::vector<Eigen::Vector3d>& points,
                            const Eigen::Vector3d* center, const FreeSpaceImage& image,
                            const Plane* table, bool check_free_space) {
  WeightedCloud cloud;
  cloud.points_W = points;
  cloud.weights.assign(points.size(), 1.0);
  if (!center) return cloud;
  for (const auto& p : points) {
    const Eigen::Vector3d q = 2.0 * *center - p;
    if (table && table->SignedDistance(q) < -0.005) continue;
    if (check_free_space && image.SawFreeSpaceAt(q, kFreeSpaceDepthTolerance)) continue;
    cloud.points_W.push_back(q);
    cloud.weights.push_back(1.0);
  }
  return cloud;
}

WeightedCloud Subsample(const WeightedCloud& cloud, size_t size, std::mt19937& rng) {
  if (size >= cloud.points_W.size()) return cloud;
  std::vector<size_t> order(cloud.points_W.size());
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), rng);
  WeightedCloud out;
  out.points_W.reserve(size);
  out.weights.reserve(size);
  for (size_t i = 0; i < size; ++i) {
    out.points_W.push_back(cloud.points_W[order[i]]);
    out.weights.push_back(cloud.weights[order[i]]);
  }
  return out;
}

}  // namespace sqgrasp::internal
