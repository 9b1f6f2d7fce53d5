#include "sqgrasp/robot/panda_kinematics.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/common/format.h"

namespace sqgrasp {
namespace {

// Arguments of acos/asin this far beyond ±1 are taken as ±1 (rounding at the
// workspace boundary, a pose error below 1e-10 m); farther, no solution.
constexpr double kDomainTolerance = 1e-10;
// hypot(z3.x, z3.y) = |sin q2| below this is the shoulder singularity.
constexpr double kShoulderSingular = 1e-10;
// A computed angle this far outside its limits (rounding) is clamped in.
constexpr double kLimitTolerance = 1e-12;
// 2 (q4) × 2 (q6) × 2 (shoulder); see the derivation below.
constexpr int kMaxSolutions = 8;

using SolutionBuffer = std::array<JointVector7, kMaxSolutions>;

// cos α(i−1), sin α(i−1) of joint i's row (α is 0 or ±π/2, taken exactly).
constexpr double kCosAlpha[7] = {1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
constexpr double kSinAlpha[7] = {0.0, -1.0, 1.0, 1.0, -1.0, 1.0, 1.0};

// RotX(α) TransX(a) RotZ(θ) TransZ(d): one modified (Craig) DH link.
Eigen::Isometry3d ModifiedDhLink(double cos_alpha, double sin_alpha, double a, double theta,
                                 double d) {
  const double ct = std::cos(theta), st = std::sin(theta);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() << ct, -st, 0.0, cos_alpha * st, cos_alpha * ct, -sin_alpha, sin_alpha * st,
      sin_alpha * ct, cos_alpha;
  X.translation() = Eigen::Vector3d(a, -sin_alpha * d, cos_alpha * d);
  return X;
}

bool ClampedAcos(double x, double* out) {
  if (!(std::abs(x) <= 1.0 + kDomainTolerance)) return false;
  *out = std::acos(std::max(-1.0, std::min(1.0, x)));
  return true;
}

// The representative of `angle` (mod 2π) nearest the middle of [lower, upper],
// clamped into the limits when rounding left it within kLimitTolerance
// outside; false when it is outside them.
bool IntoLimits(double angle, double lower, double upper, double* out) {
  const double middle = 0.5 * (lower + upper);
  const double a = middle + std::remainder(angle - middle, 2.0 * kPi);
  if (!(a >= lower - kLimitTolerance && a <= upper + kLimitTolerance)) return false;
  *out = std::max(lower, std::min(upper, a));
  return true;
}

// Derivation (our own, from the geometry of He & Liu 2021, "Analytical
// Inverse Kinematics for Franka Emika Panda – a Geometrical Solver for 7-DOF
// Manipulators with Unconventional Design", ICCMA 2021). Notation: O_i, x_i,
// y_i, z_i are frame i's origin and axes in B; joint i turns about z_i;
// s_i = sin q_i, c_i = cos q_i.
//
// 1. With q7 fixed, frame 6 is known: X_B6 = X_BF (T_67(q7) TransZ(d_f))⁻¹.
//    Its origin is the wrist centre W = O5 = O6 (a5 = d6 = 0).
// 2. The axes of joints 1, 2, 3 meet at the shoulder S = (0, 0, d1) (O1 = O2
//    = S and O3 = S + d3 z3), and RotX(−π/2) RotZ(q2) RotX(π/2) = RotY(q2), so
//    R_B3 = RotZ(q1) RotY(q2) RotZ(q3) and z3 = (c1 s2, s1 s2, c2).
// 3. Elbow. In frame 3, S = (0, 0, −d3), O4 = (a3, 0, 0) and
//    W = O4 + RotX(π/2) RotZ(q4) (a4, d5, 0): the whole chain from S to W
//    lies in frame 3's x–z plane (normal z4 = −y3). In its (x, z)
//    coordinates SW = P + Rot(q4) Q with P = (a3, d3), Q = (a4, d5), so
//    |SW|² = |P|² + |Q|² + 2|P||Q| cos(q4 + φQ − φP) (φ the polar angles):
//    q4 = (φP − φQ) ± β with cos β known from |SW| alone — two roots. For
//    the Panda φP − φQ = −0.4670 rad (full extension, |SW| = |P| + |Q|) and
//    both roots −0.4670 ± β lie in [−3.0718, −0.0698] whenever β ≤ 0.3972,
//    i.e. for q4 in [−0.8642, −0.0698] (the partner of q4 is −0.9340 − q4).
//    So q4 is unique within the limits only away from full extension; a
//    count of "up to 4 solutions per q7", which takes q4 as unique, misses
//    this second elbow branch (the round-trip test finds it in 26 % of
//    random configurations).
// 4. Wrist, q6. In frame 3, z5 = y4 = (−s4, 0, c4) and x4 = (c4, 0, s4), so
//      SW·z5 = d5 + d3 c4 − a3 s4 =: h,   SW·x4 = a4 + a3 c4 + d3 s4 =: w,
//    SW·z4 = 0. In frame 6, z5 = (s6, c6, 0) (R_56 = RotX(π/2) RotZ(q6)); with
//    v = R_B6ᵀ SW, v_x s6 + v_y c6 = h, i.e. ρ sin(q6 + ψ) = h with
//    ρ = hypot(v_x, v_y), ψ = atan2(v_y, v_x): q6 = asin(h/ρ) − ψ or
//    π − asin(h/ρ) − ψ — two roots, and q6's range (3.77 rad > π) lets both
//    be inside the limits.
// 5. With z5 known, x4 = (SW − h z5)/w and z4 = x4 × z5. y5 = −z6 and
//    y5 = −c5 z4 − s5 x4 give q5 = atan2(z6·x4, z6·z4), unique. Frame 3
//    follows from frame 4: z3 = s4 x4 + c4 z5, x3 = c4 x4 − s4 z5.
// 6. Shoulder: q2 = ±atan2(hypot(z3x, z3y), z3z), q1 = atan2(±z3y, ±z3x)
//    — the branches (q1, q2, q3) and (q1 + π, −q2, q3 + π) — and q3 from x3
//    seen in frame 2: RotY(−q2) RotZ(−q1) x3 = (cos q3, sin q3, 0).
// Count: 2 (q4) × 2 (q6) × 2 (shoulder) = 8 for a given q7, every step in
// closed form. Inside the Panda's limits all 8 occur when q4 is in the band
// above (and the other roots of q6, q1, q3 fall inside their limits), 4 at
// most outside it; the limits usually drop some (test: 1–8, mostly 2 or 4).
//
// Degenerate cases:
// - h ≥ d5 − hypot(a3, d3) > 0 for every q4 (Validate()), so ρ = 0 (SW along
//   z6) is out of reach, never a continuum of q6.
// - w ≠ 0 over q4's limits (Validate(); ≥ 0.022 m for the Panda), so SW is
//   never along z5 and x4 is always determined.
// - β = 0, full extension: the two q4 roots coincide; one is reported.
// - |h| = ρ: the two q6 roots coincide. The root is double where
//   d/dq6 (v_x s6 + v_y c6) = SW·x5 = 0, and SW·x5 = c5 w, so this is
//   q5 = ±π/2 (wrist); one is reported.
// - sin q2 = 0, the shoulder singularity: z1 and z3 coincide and only
//   q1 + q3 (q2 = 0) or q3 − q1 (q2 = π, outside the Panda's limits) is
//   determined; q1 is set to half of it, so q1 = q3 (or q1 = −q3), and the
//   two shoulder branches are the same family: one is reported.
// Arguments of acos/asin slightly beyond ±1 are clamped (kDomainTolerance).
int SolveForQ7(const PandaParameters& panda, const Eigen::Isometry3d& X_BF, double q7,
               SolutionBuffer* solutions) {
  if (!(q7 >= panda.lower[6] && q7 <= panda.upper[6]) || !X_BF.matrix().allFinite()) return 0;
  const JointVector7& lower = panda.lower;
  const JointVector7& upper = panda.upper;

  // Step 1: frame 6 and the shoulder–wrist vector SW.
  const Eigen::Matrix3d R_B7 = X_BF.linear();
  const Eigen::Matrix3d R_B6 =
      R_B7 * ModifiedDhLink(kCosAlpha[6], kSinAlpha[6], panda.a6, q7, 0.0).linear().transpose();
  const Eigen::Vector3d x6 = R_B6.col(0), y6 = R_B6.col(1), z6 = R_B6.col(2);
  const Eigen::Vector3d p_SW = X_BF.translation() - panda.d_flange * R_B7.col(2) - panda.a6 * x6 -
                               Eigen::Vector3d(0.0, 0.0, panda.d1);

  // Step 3: the two elbow roots q4 = (φP − φQ) ± β.
  const double length_p = std::hypot(panda.a3, panda.d3);
  const double length_q = std::hypot(panda.a4, panda.d5);
  const double cos_beta = (p_SW.squaredNorm() - length_p * length_p - length_q * length_q) /
                          (2.0 * length_p * length_q);
  double beta = 0.0;
  if (!ClampedAcos(cos_beta, &beta)) return 0;
  const double q4_extended = std::atan2(panda.d3, panda.a3) - std::atan2(panda.d5, panda.a4);
  const int num_q4 = std::abs(cos_beta) >= 1.0 ? 1 : 2;

  // Step 4 needs SW in frame 6.
  const Eigen::Vector3d v = R_B6.transpose() * p_SW;
  const double rho = std::hypot(v.x(), v.y());
  const double psi = std::atan2(v.y(), v.x());

  int count = 0;
  for (int i4 = 0; i4 < num_q4; ++i4) {
    double q4 = 0.0;
    if (!IntoLimits(q4_extended + (i4 == 0 ? -beta : beta), lower[3], upper[3], &q4)) continue;
    const double s4 = std::sin(q4), c4 = std::cos(q4);
    const double h = panda.d5 + panda.d3 * c4 - panda.a3 * s4;
    const double w = panda.a4 + panda.a3 * c4 + panda.d3 * s4;
    if (!(rho > 0.0)) continue;
    const double sin_arg = h / rho;
    if (!(std::abs(sin_arg) <= 1.0 + kDomainTolerance)) continue;
    const double gamma = std::asin(std::max(-1.0, std::min(1.0, sin_arg)));
    const int num_q6 = std::abs(sin_arg) >= 1.0 ? 1 : 2;

    for (int i6 = 0; i6 < num_q6; ++i6) {
      double q6 = 0.0;
      if (!IntoLimits(i6 == 0 ? gamma - psi : kPi - gamma - psi, lower[5], upper[5], &q6)) {
        continue;
      }
      // Step 5: frame 4, q5 and frame 3.
      const Eigen::Vector3d z5 = std::sin(q6) * x6 + std::cos(q6) * y6;
      Eigen::Vector3d x4 = p_SW - p_SW.dot(z5) * z5;
      const double across = x4.norm();
      if (!(across > 0.0)) continue;  // excluded by Validate()
      x4 *= std::copysign(1.0 / across, w);
      const Eigen::Vector3d z4 = x4.cross(z5);
      double q5 = 0.0;
      if (!IntoLimits(std::atan2(z6.dot(x4), z6.dot(z4)), lower[4], upper[4], &q5)) continue;
      const Eigen::Vector3d z3 = s4 * x4 + c4 * z5;
      const Eigen::Vector3d x3 = c4 * x4 - s4 * z5;

      // Step 6: the spherical shoulder, RotZ(q1) RotY(q2) RotZ(q3) = R_B3.
      double q1_branch[2], q2_branch[2];
      int num_shoulder = 2;
      const double sin_q2 = std::hypot(z3.x(), z3.y());
      if (sin_q2 < kShoulderSingular) {
        num_shoulder = 1;
        if (z3.z() > 0.0) {
          q2_branch[0] = 0.0;
          q1_branch[0] = 0.5 * std::atan2(x3.y(), x3.x());  // half of q1 + q3
        } else {
          q2_branch[0] = kPi;
          q1_branch[0] = -0.5 * std::atan2(x3.y(), -x3.x());  // half of q1 − q3
        }
      } else {
        q2_branch[0] = std::atan2(sin_q2, z3.z());
        q1_branch[0] = std::atan2(z3.y(), z3.x());
        q2_branch[1] = -q2_branch[0];
        q1_branch[1] = q1_branch[0] + kPi;
      }
      for (int b = 0; b < num_shoulder; ++b) {
        const double s1 = std::sin(q1_branch[b]), c1 = std::cos(q1_branch[b]);
        const double s2 = std::sin(q2_branch[b]), c2 = std::cos(q2_branch[b]);
        const double u = c1 * x3.x() + s1 * x3.y();
        const double q3 = std::atan2(-s1 * x3.x() + c1 * x3.y(), c2 * u - s2 * x3.z());
        JointVector7 q;
        q << q1_branch[b], q2_branch[b], q3, q4, q5, q6, q7;
        if (IntoLimits(q[0], lower[0], upper[0], &q[0]) &&
            IntoLimits(q[1], lower[1], upper[1], &q[1]) &&
            IntoLimits(q[2], lower[2], upper[2], &q[2])) {
          (*solutions)[count++] = q;
        }
      }
    }
  }
  return count;
}

}  // namespace

void PandaParameters::Validate() const {
  const std::string where = "PandaParameters::Validate() '" + name + "': ";
  auto fail = [&](const std::string& problem) { throw std::invalid_argument(where + problem); };
  const std::array<std::pair<const char*, double>, 7> lengths = {{{"d1", d1},
                                                                  {"d3", d3},
                                                                  {"a3", a3},
                                                                  {"a4", a4},
                                                                  {"d5", d5},
                                                                  {"a6", a6},
                                                                  {"d_flange", d_flange}}};
  for (const auto& [field, value] : lengths) {
    if (!std::isfinite(value))
      fail(std::string(field) + " is " + FormatNumber(value) + "; it must be finite.");
  }
  for (int j = 0; j < 7; ++j) {
    if (!(std::isfinite(lower[j]) && std::isfinite(upper[j]) && lower[j] <= upper[j])) {
      fail("joint " + std::to_string(j + 1) + " has limits [" + FormatNumber(lower[j]) + ", " +
           FormatNumber(upper[j]) + "]; they must be finite with lower <= upper.");
    }
  }
  const double length_p = std::hypot(a3, d3), length_q = std::hypot(a4, d5);
  if (!(length_p > 1e-9 && length_q > 1e-9)) {
    fail("hypot(a3, d3) = " + FormatNumber(length_p) + " and hypot(a4, d5) = " +
         FormatNumber(length_q) + "; both elbow links must have a non-zero length.");
  }
  if (!(d5 > length_p + 1e-9)) {
    fail("d5 = " + FormatNumber(d5) + " is not above hypot(a3, d3) = " + FormatNumber(length_p) +
         "; the closed-form IK needs it (the Panda has 0.384 > 0.327).");
  }
  // w(q4) = a4 + a3 cos q4 + d3 sin q4 = a4 + |P| cos(q4 − φP): its extremes
  // over the q4 range are at the ends or where q4 − φP is a multiple of π.
  const double phi_p = std::atan2(d3, a3);
  double w_min = std::min(a4 + length_p * std::cos(lower[3] - phi_p),
                          a4 + length_p * std::cos(upper[3] - phi_p));
  double w_max = std::max(a4 + length_p * std::cos(lower[3] - phi_p),
                          a4 + length_p * std::cos(upper[3] - phi_p));
  if (upper[3] - lower[3] >= 2.0 * kPi) {
    w_min = a4 - length_p;
    w_max = a4 + length_p;
  } else {
    for (double k = std::ceil((lower[3] - phi_p) / kPi); phi_p + k * kPi <= upper[3]; k += 1.0) {
      const double w = a4 + length_p * std::cos(k * kPi);
      w_min = std::min(w_min, w);
      w_max = std::max(w_max, w);
    }
  }
  if (!(w_min > 1e-6 || w_max < -1e-6)) {
    fail("a4 + a3 cos q4 + d3 sin q4 takes values in [" + FormatNumber(w_min) + ", " +
         FormatNumber(w_max) + "] m over q4's limits [" + FormatNumber(lower[3]) + ", " +
         FormatNumber(upper[3]) +
         "]; it must keep one sign (at least 1e-6 m from 0) for the closed-form IK; narrow q4's "
         "limits.");
  }
}

PandaParameters PandaDefaultParameters() {
  PandaParameters panda;
  panda.name = "panda";
  panda.d1 = 0.333;
  panda.d3 = 0.316;
  panda.a3 = 0.0825;
  panda.a4 = -0.0825;
  panda.d5 = 0.384;
  panda.a6 = 0.088;
  panda.d_flange = 0.107;
  panda.lower << -2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973;
  panda.upper << 2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973;
  return panda;
}

std::array<Eigen::Isometry3d, 9> PandaFramePoses(const PandaParameters& panda,
                                                 const JointVector7& q) {
  const double a[7] = {0.0, 0.0, 0.0, panda.a3, panda.a4, 0.0, panda.a6};
  const double d[7] = {panda.d1, 0.0, panda.d3, 0.0, panda.d5, 0.0, 0.0};
  std::array<Eigen::Isometry3d, 9> X;
  X[0] = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 7; ++i) {
    X[i + 1] = X[i] * ModifiedDhLink(kCosAlpha[i], kSinAlpha[i], a[i], q[i], d[i]);
  }
  X[8] = X[7] * Eigen::Translation3d(0.0, 0.0, panda.d_flange);
  return X;
}

Eigen::Isometry3d PandaForwardKinematics(const PandaParameters& panda, const JointVector7& q) {
  return PandaFramePoses(panda, q)[8];
}

std::vector<JointVector7> PandaInverseKinematics(const PandaParameters& panda,
                                                 const Eigen::Isometry3d& X_BF, double q7) {
  SolutionBuffer buffer;
  const int count = SolveForQ7(panda, X_BF, q7, &buffer);
  return std::vector<JointVector7>(buffer.begin(), buffer.begin() + count);
}

double PandaSweepQ7(const PandaParameters& panda, int q7_samples, int k) {
  const double lower = panda.lower[6], upper = panda.upper[6];
  // The last sample is the upper limit exactly, not a rounded sum.
  return k + 1 == q7_samples ? upper
                             : lower + (upper - lower) * static_cast<double>(k) / (q7_samples - 1);
}

std::vector<JointVector7> PandaInverseKinematicsSweep(const PandaParameters& panda,
                                                      const Eigen::Isometry3d& X_BF,
                                                      int q7_samples) {
  if (q7_samples < 2) {
    throw std::invalid_argument("PandaInverseKinematicsSweep(): q7_samples is " +
                                std::to_string(q7_samples) +
                                "; at least 2 are needed (both ends of q7's limits are sampled).");
  }
  std::vector<JointVector7> solutions;
  SolutionBuffer buffer;
  for (int i = 0; i < q7_samples; ++i) {
    const int count = SolveForQ7(panda, X_BF, PandaSweepQ7(panda, q7_samples, i), &buffer);
    solutions.insert(solutions.end(), buffer.begin(), buffer.begin() + count);
  }
  return solutions;
}

}  // namespace sqgrasp
