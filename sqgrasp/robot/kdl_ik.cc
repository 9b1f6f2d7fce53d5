#include "sqgrasp/robot/kdl_ik.h"

#include <cmath>
#include <kdl/chain.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/joint.hpp>
#include <kdl/segment.hpp>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/common/hash.h"
#include "sqgrasp/common/option_checks.h"
#include "sqgrasp/robot/internal/joint_axis_frame.h"

namespace sqgrasp {
namespace {

// Two solutions closer than this in every joint (revolute angles modulo 2π)
// are the same one.
constexpr double kDistinct = 1e-6;
// KDL's stop on joint increments (its default).
constexpr double kEpsJoints = 1e-15;
// Slack of the reach-sphere test against rounding.
constexpr double kReachSlack = 1e-9;

KDL::Frame ToKdl(const Eigen::Isometry3d& X) {
  const Eigen::Matrix3d& R = X.linear();
  const Eigen::Vector3d& p = X.translation();
  return KDL::Frame(KDL::Rotation(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0),
                                  R(2, 1), R(2, 2)),
                    KDL::Vector(p.x(), p.y(), p.z()));
}

// Q_aᵀ · X · Q_b for rotations Q_a, Q_b.
Eigen::Isometry3d Reorient(const Eigen::Matrix3d& Q_a, const Eigen::Isometry3d& X,
                           const Eigen::Matrix3d& Q_b) {
  Eigen::Isometry3d Y = Eigen::Isometry3d::Identity();
  Y.linear() = Q_a.transpose() * X.linear() * Q_b;
  Y.translation() = Q_a.transpose() * X.translation();
  return Y;
}

// SplitMix64 (Steele, Lea & Flood 2014; MixSeed is its output function): a
// tiny generator whose stream is the same on every platform, unlike
// std::uniform_real_distribution's.
class Random {
 public:
  explicit Random(std::uint64_t seed) : state_(seed) {}
  double Uniform() {  // [0, 1)
    const std::uint64_t z = MixSeed(state_);
    state_ += 0x9e3779b97f4a7c15ULL;
    return static_cast<double>(z >> 11) * 0x1.0p-53;
  }

 private:
  std::uint64_t state_;
};

bool IsRotation(JointType type) { return type != JointType::kPrismatic; }

// Moves each revolute angle by the multiple of 2π that brings it into its
// limits, as near to its value as possible; false when a joint cannot be.
bool MoveIntoLimits(const KinematicChain& chain, Eigen::VectorXd* q) {
  for (int j = 0; j < chain.dof(); ++j) {
    const double lower = chain.lower()[j], upper = chain.upper()[j];
    double& angle = (*q)[j];
    if (angle >= lower && angle <= upper) continue;
    if (!IsRotation(chain.joints()[j].type)) return false;
    if (angle < lower) {
      angle += 2.0 * kPi * std::ceil((lower - angle) / (2.0 * kPi));
    } else {
      angle -= 2.0 * kPi * std::ceil((angle - upper) / (2.0 * kPi));
    }
    if (!(angle >= lower && angle <= upper)) return false;
  }
  return true;
}

bool SameSolution(const KinematicChain& chain, const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  for (int j = 0; j < chain.dof(); ++j) {
    double d = a[j] - b[j];
    if (IsRotation(chain.joints()[j].type)) d = std::remainder(d, 2.0 * kPi);
    if (std::abs(d) > kDistinct) return false;
  }
  return true;
}

}  // namespace

struct KdlIkSolver::Kdl {
  KDL::Chain chain;
};

void KdlIkOptions::Validate() const {
  auto fail = [](const std::string& field, double value, const std::string& rule) {
    CheckOption(false, "KdlIkOptions", field, value, "it must be " + rule);
  };
  if (restarts < 1) fail("restarts", restarts, "at least 1");
  if (max_iterations < 1) fail("max_iterations", max_iterations, "at least 1");
  if (!(eps > 0.0) || !std::isfinite(eps)) fail("eps", eps, "positive and finite");
  if (!(position_tolerance_m > 0.0) || !std::isfinite(position_tolerance_m)) {
    fail("position_tolerance_m", position_tolerance_m, "positive and finite");
  }
  if (!(orientation_tolerance_rad > 0.0) || !std::isfinite(orientation_tolerance_rad)) {
    fail("orientation_tolerance_rad", orientation_tolerance_rad, "positive and finite");
  }
  if (max_solutions < 1) fail("max_solutions", max_solutions, "at least 1");
}

std::string KdlIkSummary::Message() const {
  std::ostringstream out;
  switch (termination) {
    case KdlIkTermination::kSolved:
      out << "solved";
      break;
    case KdlIkTermination::kStartsExhausted:
      out << "starts exhausted";
      break;
    case KdlIkTermination::kOutsideReachSphere:
      out << "target outside the reach sphere";
      break;
  }
  out << ": " << solutions << " solution(s) from " << starts << " start(s), " << iterations
      << " iterations; " << not_converged << " not converged, " << outside_limits
      << " outside the limits, " << duplicates << " duplicate(s), " << rejected
      << " rejected by the caller";
  return out.str();
}

// The KDL chain: a fixed segment to the first joint's frame, then one
// segment per moving joint, each joint re-oriented so that it moves along or
// about its own z (KDL RotZ / TransZ) and its segment ending at the next
// joint's re-oriented frame (or the tip).
KdlIkSolver::KdlIkSolver(KinematicChain chain, KdlIkOptions options)
    : chain_(std::move(chain)), options_(options) {
  options_.Validate();
  auto kdl = std::make_shared<Kdl>();
  const std::vector<ChainJoint>& joints = chain_.joints();
  const int n = chain_.dof();
  std::vector<Eigen::Matrix3d> Q(n);
  for (int i = 0; i < n; ++i) Q[i] = internal::AxisToZFrame(joints[i].axis_J);
  kdl->chain.addSegment(
      KDL::Segment("base", KDL::Joint("base_fixed", KDL::Joint::Fixed),
                   ToKdl(Reorient(Eigen::Matrix3d::Identity(), joints[0].X_PJ, Q[0]))));
  for (int i = 0; i < n; ++i) {
    const Eigen::Isometry3d X_JN =
        i + 1 < n ? Reorient(Q[i], joints[i + 1].X_PJ, Q[i + 1])
                  : Reorient(Q[i], chain_.tip_offset(), Eigen::Matrix3d::Identity());
    const KDL::Joint::JointType type =
        joints[i].type == JointType::kPrismatic ? KDL::Joint::TransZ : KDL::Joint::RotZ;
    kdl->chain.addSegment(
        KDL::Segment(joints[i].name, KDL::Joint(joints[i].name, type), ToKdl(X_JN)));
  }
  kdl_ = std::move(kdl);
}

std::vector<Eigen::VectorXd> KdlIkSolver::Solve(
    const Eigen::Isometry3d& X_BT, const Eigen::VectorXd* seed, KdlIkSummary* summary,
    const std::function<bool(const Eigen::VectorXd&)>& accept) const {
  const int n = chain_.dof();
  if (!X_BT.matrix().allFinite()) {
    throw std::invalid_argument("KdlIkSolver::Solve(): the target pose X_BT is not finite.");
  }
  if (seed != nullptr && (seed->size() != n || !seed->allFinite())) {
    throw std::invalid_argument(
        "KdlIkSolver::Solve(): the seed has " + std::to_string(seed->size()) +
        " entries (or a non-finite one); the chain has " + std::to_string(n) + " joints.");
  }
  KdlIkSummary local;
  KdlIkSummary& s = summary != nullptr ? *summary : local;
  s = KdlIkSummary();
  std::vector<Eigen::VectorXd> solutions;
  if ((X_BT.translation() - chain_.ReachCenter()).norm() > chain_.MaxReach() + kReachSlack) {
    s.termination = KdlIkTermination::kOutsideReachSphere;
    return solutions;
  }

  // The LMA solver keeps its workspace inside: one per call.
  KDL::ChainIkSolverPos_LMA lma(kdl_->chain, Eigen::Matrix<double, 6, 1>::Ones(), options_.eps,
                                options_.max_iterations, kEpsJoints);
  const KDL::Frame target = ToKdl(X_BT);
  KDL::JntArray q_start(n), q_end(n);
  Random random(options_.seed);
  const int starts = (seed != nullptr ? 1 : 0) + options_.restarts;
  for (int start = 0; start < starts; ++start) {
    if (start == 0 && seed != nullptr) {
      q_start.data = *seed;
    } else {
      for (int j = 0; j < n; ++j) {
        const double lower = chain_.lower()[j], upper = chain_.upper()[j];
        q_start(j) = lower + (upper - lower) * random.Uniform();
      }
    }
    lma.CartToJnt(q_start, target, q_end);
    ++s.starts;
    s.iterations += lma.lastNrOfIter;
    Eigen::VectorXd q = q_end.data;
    if (!q.allFinite()) {
      ++s.not_converged;
      continue;
    }
    const bool in_limits = MoveIntoLimits(chain_, &q);
    const Eigen::Isometry3d X_BQ = chain_.TipPose(q);
    const double position_error = (X_BQ.translation() - X_BT.translation()).norm();
    const double angle_error = Eigen::AngleAxisd(X_BT.linear().transpose() * X_BQ.linear()).angle();
    if (!(position_error < options_.position_tolerance_m) ||
        !(angle_error < options_.orientation_tolerance_rad)) {
      ++s.not_converged;
      continue;
    }
    if (!in_limits) {
      ++s.outside_limits;
      continue;
    }
    bool repeated = false;
    for (const Eigen::VectorXd& other : solutions)
      repeated = repeated || SameSolution(chain_, q, other);
    if (repeated) {
      ++s.duplicates;
      continue;
    }
    if (accept && !accept(q)) {
      ++s.rejected;
      continue;
    }
    solutions.push_back(std::move(q));
    if (static_cast<int>(solutions.size()) == options_.max_solutions) {
      s.termination = KdlIkTermination::kSolved;
      break;
    }
  }
  s.solutions = static_cast<int>(solutions.size());
  return solutions;
}

}  // namespace sqgrasp
