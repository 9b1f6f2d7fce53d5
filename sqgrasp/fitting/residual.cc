#include "sqgrasp/fitting/residual.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sqgrasp/geometry/log_space.h"

namespace sqgrasp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Above this log-magnitude the direct sums could overflow; use log-sum-exp.
constexpr double kDirectLogLimit = 600.0;

// Per-shape constants, hoisted out of the per-point loop.
struct ShapeConstants {
  explicit ShapeConstants(const ShapeVector& shape)
      : a1(shape[0]),
        a2(shape[1]),
        a3(shape[2]),
        e1(shape[3]),
        e2(shape[4]),
        log_a1(std::log(a1)),
        log_a2(std::log(a2)),
        log_a3(std::log(a3)),
        two_over_e1(2.0 / e1),
        two_over_e2(2.0 / e2),
        ratio(e2 / e1),
        scale(std::sqrt(a1 * a2 * a3)) {}
  double a1, a2, a3, e1, e2, log_a1, log_a2, log_a3, two_over_e1, two_over_e2, ratio, scale;
};

inline PointResidual Evaluate(ResidualKind kind, const ShapeConstants& k,
                              const Eigen::Vector3d& p_O) {
  PointResidual out;
  const double a1 = k.a1, a2 = k.a2, a3 = k.a3, e1 = k.e1, e2 = k.e2;
  const double x = p_O.x(), y = p_O.y(), z = p_O.z();
  const double norm = p_O.norm();
  if (!(norm > 0.0)) return out;

  const double lx = k.two_over_e2 * (std::log(std::abs(x)) - k.log_a1);  // log |x/a1|^(2/e2)
  const double ly = k.two_over_e2 * (std::log(std::abs(y)) - k.log_a2);
  const double lz = k.two_over_e1 * (std::log(std::abs(z)) - k.log_a3);  // log |z/a3|^(2/e1)

  // Share of each term in S = ux + uy and F = S^(e2/e1) + uz.
  double lxy, L, wx, wy, w1, wz;
  if (std::max({lx, ly, lz}) < kDirectLogLimit) {
    const double ux = std::exp(lx), uy = std::exp(ly), uz = std::exp(lz);
    const double s = ux + uy;
    lxy = s > 0.0 ? std::log(s) : -kInf;
    const double t1 = s > 0.0 ? std::exp(k.ratio * lxy) : 0.0;
    const double f = t1 + uz;
    L = std::log(f);
    wx = s > 0.0 ? ux / s : 0.0;
    wy = s > 0.0 ? uy / s : 0.0;
    w1 = t1 / f;
    wz = uz / f;
  } else {
    lxy = LogSumExp(lx, ly);
    const double t1 = lxy == -kInf ? -kInf : (e2 / e1) * lxy;
    L = LogSumExp(t1, lz);
    wx = lx == -kInf ? 0.0 : std::exp(lx - lxy);
    wy = ly == -kInf ? 0.0 : std::exp(ly - lxy);
    w1 = t1 == -kInf ? 0.0 : std::exp(t1 - L);
    wz = lz == -kInf ? 0.0 : std::exp(lz - L);
  }
  const double t1 = lxy == -kInf ? 0.0 : (e2 / e1) * lxy;  // finite stand-in, multiplied by w1 = 0

  // Derivatives of L = log F. A zero coordinate contributes nothing (its
  // power term and all of its derivatives vanish for exponents below 2).
  Eigen::RowVector3d dL_dp(x != 0.0 ? w1 * wx * (2.0 / e1) / x : 0.0,
                           y != 0.0 ? w1 * wy * (2.0 / e1) / y : 0.0,
                           z != 0.0 ? wz * (2.0 / e1) / z : 0.0);
  const double wlx = x != 0.0 ? wx * lx : 0.0;
  const double wly = y != 0.0 ? wy * ly : 0.0;
  const double wlz = z != 0.0 ? wz * lz : 0.0;
  Eigen::Matrix<double, 1, 5> dL_ds;
  dL_ds << -w1 * wx * (2.0 / e1) / a1, -w1 * wy * (2.0 / e1) / a2, -wz * (2.0 / e1) / a3,
      -(w1 * t1 + wlz) / e1, (w1 / e1) * ((lxy == -kInf ? 0.0 : lxy) - wlx - wly);

  if (kind == ResidualKind::kRadial) {
    // r = |p| − |p| g with g = F^(−e1/2) = exp(−(e1/2) L).
    const double surface_norm = norm * std::exp(-0.5 * e1 * L);  // |p| g
    out.r = norm - surface_norm;
    out.J_r_pO = p_O.transpose() / norm - (surface_norm / norm) * p_O.transpose() / norm +
                 surface_norm * 0.5 * e1 * dL_dp;
    out.J_r_shape = surface_norm * 0.5 * e1 * dL_ds;
    out.J_r_shape[3] += surface_norm * 0.5 * L;
  } else {
    // r = sqrt(a1 a2 a3) (F^e1 − 1).
    const double scale = k.scale;
    const double fe = std::exp(e1 * L);
    out.r = scale * (fe - 1.0);
    out.J_r_pO = scale * e1 * fe * dL_dp;
    out.J_r_shape = scale * e1 * fe * dL_ds;
    out.J_r_shape[0] += 0.5 * out.r / a1;
    out.J_r_shape[1] += 0.5 * out.r / a2;
    out.J_r_shape[2] += 0.5 * out.r / a3;
    out.J_r_shape[3] += scale * fe * L;
  }
  out.valid = std::isfinite(out.r) && out.J_r_pO.allFinite() && out.J_r_shape.allFinite();
  return out;
}

}  // namespace

PointResidual EvaluateResidual(ResidualKind kind, const ShapeVector& shape,
                               const Eigen::Vector3d& p_O) {
  return Evaluate(kind, ShapeConstants(shape), p_O);
}

namespace {

// Jacobian row over [shape | p_WO | w] from the canonical-frame derivatives.
inline void PoseRow(const PointResidual& res, const Eigen::Matrix3d& R_WO, const Eigen::Vector3d& q,
                    double* row) {
  const Eigen::RowVector3d& J = res.J_r_pO;
  for (int i = 0; i < 5; ++i) row[i] = res.J_r_shape[i];
  const Eigen::RowVector3d J_t = -J * R_WO.transpose();
  row[5] = J_t.x();
  row[6] = J_t.y();
  row[7] = J_t.z();
  // q(w) = Exp(w)^T q ≈ q + q × w, so d q / d w = [q]x and the row is J [q]x.
  row[8] = J.y() * q.z() - J.z() * q.y();
  row[9] = J.z() * q.x() - J.x() * q.z();
  row[10] = J.x() * q.y() - J.y() * q.x();
}

}  // namespace

PointResidual EvaluateResidualWithPose(ResidualKind kind, const ShapeVector& shape,
                                       const Eigen::Matrix3d& R_WO, const Eigen::Vector3d& p_WO,
                                       const Eigen::Vector3d& p_W,
                                       Eigen::Matrix<double, 1, 11>* J_r_params) {
  const Eigen::Vector3d q = R_WO.transpose() * (p_W - p_WO);
  const PointResidual res = Evaluate(kind, ShapeConstants(shape), q);
  if (res.valid && J_r_params != nullptr) PoseRow(res, R_WO, q, J_r_params->data());
  return res;
}

// glibc's scalar log/exp (FMA variants picked at run time) beat Eigen's SSE2
// packet versions here (measured 2.8 vs 5.3 ns per log), so arrays map them.
Eigen::ArrayXd Log(const Eigen::ArrayXd& a) {
  return a.unaryExpr([](double v) { return std::log(v); });
}
Eigen::ArrayXd Exp(const Eigen::ArrayXd& a) {
  return a.unaryExpr([](double v) { return std::exp(v); });
}

// Points [row0, row0 + n) of the batch. Chunks keep the ~40 temporaries small
// (a few kB), so the allocator reuses them instead of returning pages to the
// kernel and faulting them in again on every call (measured: 3–6 ms against
// 0.1–0.2 ms per 1500-point call in a fresh process).
int EvaluateChunk(ResidualKind kind, const ShapeConstants& k, const Eigen::Matrix3d& R_WO,
                  const Eigen::Vector3d& p_WO, const Eigen::Vector3d* pts, Eigen::Index n,
                  Eigen::Index row0, double* r_out, ResidualJacobian* J) {
  using Eigen::ArrayXd;
  ArrayXd x(n), y(n), z(n);
  const Eigen::Matrix3d R_OW = R_WO.transpose();
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d q = R_OW * (pts[i] - p_WO);
    x[i] = q.x();
    y[i] = q.y();
    z[i] = q.z();
  }
  const ArrayXd lx = k.two_over_e2 * (Log(x.abs()) - k.log_a1);
  const ArrayXd ly = k.two_over_e2 * (Log(y.abs()) - k.log_a2);
  const ArrayXd lz = k.two_over_e1 * (Log(z.abs()) - k.log_a3);
  if (std::max({lx.maxCoeff(), ly.maxCoeff(), lz.maxCoeff()}) >= kDirectLogLimit) {
    // Points so far out that the direct sums could overflow: the scalar path
    // switches to log-sum-exp per point.
    int num_valid = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Vector3d q(x[i], y[i], z[i]);
      const PointResidual res = Evaluate(kind, k, q);
      r_out[i] = res.valid ? res.r : std::numeric_limits<double>::quiet_NaN();
      num_valid += res.valid;
      if (!J) continue;
      Eigen::Matrix<double, 1, 11> row = Eigen::Matrix<double, 1, 11>::Zero();
      if (res.valid) PoseRow(res, R_WO, q, row.data());
      J->row(row0 + i) = row;
    }
    return num_valid;
  }
  // The same formulas as the scalar Evaluate(), on arrays.
  const ArrayXd ux = Exp(lx), uy = Exp(ly), uz = Exp(lz);
  const ArrayXd s = ux + uy;
  const ArrayXd lxy = (s > 0).select(Log(s), 0.0);
  const ArrayXd t1 = (s > 0).select(Exp(k.ratio * lxy), 0.0);
  const ArrayXd f = t1 + uz;
  const ArrayXd L = Log(f);
  const ArrayXd norm = (x.square() + y.square() + z.square()).sqrt();
  if (!J) {  // residuals only: skip every derivative
    ArrayXd res;
    if (kind == ResidualKind::kRadial) {
      res = norm * (1.0 - Exp(-0.5 * k.e1 * L));
    } else {
      res = k.scale * (Exp(k.e1 * L) - 1.0);
    }
    const auto ok = (norm > 0) && res.isFinite();
    Eigen::Map<ArrayXd>(r_out, n) = ok.select(res, std::numeric_limits<double>::quiet_NaN());
    return static_cast<int>(ok.count());
  }
  const ArrayXd wx = (s > 0).select(ux / s, 0.0), wy = (s > 0).select(uy / s, 0.0);
  const ArrayXd w1 = t1 / f, wz = uz / f;
  const ArrayXd dLdx = (x != 0).select(w1 * wx * k.two_over_e1 / x, 0.0);
  const ArrayXd dLdy = (y != 0).select(w1 * wy * k.two_over_e1 / y, 0.0);
  const ArrayXd dLdz = (z != 0).select(wz * k.two_over_e1 / z, 0.0);
  const ArrayXd wlx = (x != 0).select(wx * lx, 0.0);
  const ArrayXd wly = (y != 0).select(wy * ly, 0.0);
  const ArrayXd wlz = (z != 0).select(wz * lz, 0.0);
  ArrayXd dL[5] = {-w1 * wx * (k.two_over_e1 / k.a1), -w1 * wy * (k.two_over_e1 / k.a2),
                   -wz * (k.two_over_e1 / k.a3), -(w1 * (k.ratio * lxy) + wlz) / k.e1,
                   (w1 / k.e1) * (lxy - wlx - wly)};
  ArrayXd res, Jpx, Jpy, Jpz, Js[5];
  if (kind == ResidualKind::kRadial) {
    const ArrayXd g = Exp(-0.5 * k.e1 * L);
    const ArrayXd sn = norm * g;
    res = norm - sn;
    const ArrayXd radial = (1.0 - g) / norm, c = 0.5 * k.e1 * sn;
    Jpx = x * radial + c * dLdx;
    Jpy = y * radial + c * dLdy;
    Jpz = z * radial + c * dLdz;
    for (int j = 0; j < 5; ++j) Js[j] = c * dL[j];
    Js[3] += 0.5 * sn * L;
  } else {
    const ArrayXd fe = Exp(k.e1 * L);
    res = k.scale * (fe - 1.0);
    const ArrayXd c = k.scale * k.e1 * fe;
    Jpx = c * dLdx;
    Jpy = c * dLdy;
    Jpz = c * dLdz;
    for (int j = 0; j < 5; ++j) Js[j] = c * dL[j];
    Js[0] += 0.5 * res / k.a1;
    Js[1] += 0.5 * res / k.a2;
    Js[2] += 0.5 * res / k.a3;
    Js[3] += k.scale * fe * L;
  }
  // Invalid: the centre (no direction) or anything non-finite.
  ArrayXd bad = (norm > 0).select(ArrayXd::Zero(n), 1.0);
  bad += (!res.isFinite()).cast<double>() + (!Jpx.isFinite()).cast<double>() +
         (!Jpy.isFinite()).cast<double>() + (!Jpz.isFinite()).cast<double>();
  for (int j = 0; j < 5; ++j) bad += (!Js[j].isFinite()).cast<double>();
  const int num_valid = static_cast<int>((bad == 0).count());
  Eigen::Map<ArrayXd>(r_out, n) = (bad == 0).select(res, std::numeric_limits<double>::quiet_NaN());
  if (J) {
    auto keep = [&](const ArrayXd& a) { return (bad == 0).select(a, 0.0); };
    for (int j = 0; j < 5; ++j) J->col(j).segment(row0, n) = keep(Js[j]).matrix();
    const ArrayXd jx = keep(Jpx), jy = keep(Jpy), jz = keep(Jpz);
    // d r / d p_WO = −J_p R_OW, and d r / d w = J_p [q]x.
    for (int j = 0; j < 3; ++j)
      J->col(5 + j).segment(row0, n) =
          (-(jx * R_WO(j, 0) + jy * R_WO(j, 1) + jz * R_WO(j, 2))).matrix();
    J->col(8).segment(row0, n) = (jy * z - jz * y).matrix();
    J->col(9).segment(row0, n) = (jz * x - jx * z).matrix();
    J->col(10).segment(row0, n) = (jx * y - jy * x).matrix();
  }
  return num_valid;
}

int EvaluateResidualsWithPose(ResidualKind kind, const ShapeVector& shape,
                              const Eigen::Matrix3d& R_WO, const Eigen::Vector3d& p_WO,
                              const std::vector<Eigen::Vector3d>& points_W, Eigen::VectorXd* r,
                              ResidualJacobian* J) {
  constexpr Eigen::Index kChunk = 256;
  const ShapeConstants k(shape);
  const Eigen::Index n = static_cast<Eigen::Index>(points_W.size());
  r->resize(n);
  if (J) J->resize(n, 11);
  int num_valid = 0;
  for (Eigen::Index begin = 0; begin < n; begin += kChunk) {
    const Eigen::Index count = std::min(kChunk, n - begin);
    num_valid += EvaluateChunk(kind, k, R_WO, p_WO, points_W.data() + begin, count, begin,
                               r->data() + begin, J);
  }
  return num_valid;
}

}  // namespace sqgrasp
