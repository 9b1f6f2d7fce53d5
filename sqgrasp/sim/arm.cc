#include "sqgrasp/sim/arm.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/geometry/pose.h"
#include "sqgrasp/grasp/gripper.h"

namespace sqgrasp::sim {
namespace {

// The home configuration: the hand pointing down, 0.45 m above the table
// and 0.25 m from the base towards the workspace (outside its 0.3 m square
// and above the pile's 0.15 m walls when the base is the default).
const Eigen::Vector3d kHomeHand_B(0.25, 0.0, 0.45);

// Height of a configuration's links: the sum of the link origins' z in B.
// Of the IK solutions for home, the highest (elbow up) is taken.
double LinkHeight(const RobotModel& robot, const Eigen::VectorXd& q) {
  std::vector<Eigen::Isometry3d> X_BL;
  robot.chain().LinkPoses(q, &X_BL);
  double sum = 0.0;
  for (const Eigen::Isometry3d& X : X_BL) sum += X.translation().z();
  return sum;
}

double MaxAbs(const Eigen::VectorXd& v) { return v.cwiseAbs().maxCoeff(); }

// Joints with more than a full turn of range: the equivalent angle nearest
// the reference, within the limits.
void WrapNear(const Eigen::VectorXd& q_ref, const Eigen::VectorXd& lower,
              const Eigen::VectorXd& upper, Eigen::VectorXd* q) {
  for (int j = 0; j < q->size(); ++j) {
    double& v = (*q)[j];
    while (v - q_ref[j] > kPi && v - 2.0 * kPi >= lower[j]) v -= 2.0 * kPi;
    while (q_ref[j] - v > kPi && v + 2.0 * kPi <= upper[j]) v += 2.0 * kPi;
  }
}

}  // namespace

// ---------------------------------------------------------------------------
// ObstaclePoints

ObstaclePoints::ObstaclePoints(const std::vector<Eigen::Vector3d>& points_W, double min_height_m,
                               double voxel_m) {
  std::unordered_map<Key, int> voxels;
  for (const Eigen::Vector3d& p : points_W) {
    if (!p.allFinite() || p.z() <= min_height_m) continue;
    const Eigen::Vector3d v = (p / voxel_m).array().floor();
    const Key key =
        KeyOf(static_cast<int>(v.x()), static_cast<int>(v.y()), static_cast<int>(v.z()));
    if (!voxels.emplace(key, 0).second) continue;
    points_.push_back(p);
  }
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const Eigen::Vector3d c = (points_[i] / cell_m_).array().floor();
    cells_[KeyOf(static_cast<int>(c.x()), static_cast<int>(c.y()), static_cast<int>(c.z()))]
        .push_back(static_cast<int>(i));
  }
}

ObstaclePoints::Key ObstaclePoints::KeyOf(int i, int j, int k) const {
  constexpr Key kBias = 1 << 20;
  const auto clamp = [](int v) { return std::clamp<Key>(v + kBias, 0, 2 * kBias - 1); };
  return (clamp(i) << 42) | (clamp(j) << 21) | clamp(k);
}

template <typename Visit>
bool ObstaclePoints::AnyIn(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                           const Visit& visit) const {
  if (points_.empty()) return false;
  const Eigen::Vector3d a = (lo / cell_m_).array().floor();
  const Eigen::Vector3d b = (hi / cell_m_).array().floor();
  // A query box far larger than the cloud: scan the points instead.
  if ((b - a).prod() > static_cast<double>(cells_.size()) * 4.0) {
    for (const Eigen::Vector3d& p : points_) {
      if ((p.array() >= lo.array()).all() && (p.array() <= hi.array()).all() && visit(p)) {
        return true;
      }
    }
    return false;
  }
  for (int i = static_cast<int>(a.x()); i <= static_cast<int>(b.x()); ++i) {
    for (int j = static_cast<int>(a.y()); j <= static_cast<int>(b.y()); ++j) {
      for (int k = static_cast<int>(a.z()); k <= static_cast<int>(b.z()); ++k) {
        const auto cell = cells_.find(KeyOf(i, j, k));
        if (cell == cells_.end()) continue;
        for (const int index : cell->second) {
          if (visit(points_[index])) return true;
        }
      }
    }
  }
  return false;
}

bool ObstaclePoints::NearCapsule(const Eigen::Vector3d& a_W, const Eigen::Vector3d& b_W,
                                 double radius, double margin_m) const {
  const double reach = radius + margin_m;
  const Eigen::Vector3d lo = a_W.cwiseMin(b_W).array() - reach;
  const Eigen::Vector3d hi = a_W.cwiseMax(b_W).array() + reach;
  const Eigen::Vector3d d = b_W - a_W;
  const double length2 = d.squaredNorm();
  return AnyIn(lo, hi, [&](const Eigen::Vector3d& p) {
    const double t = length2 > 0.0 ? std::clamp((p - a_W).dot(d) / length2, 0.0, 1.0) : 0.0;
    return (a_W + t * d - p).squaredNorm() < reach * reach;
  });
}

bool ObstaclePoints::InBox(const Eigen::Isometry3d& X_W_box, const Eigen::Vector3d& half,
                           double margin_m) const {
  const Eigen::Vector3d grown = half.array() + margin_m;
  const Eigen::Vector3d extent = X_W_box.linear().cwiseAbs() * grown;
  const Eigen::Vector3d c = X_W_box.translation();
  const Eigen::Isometry3d X_box_W = X_W_box.inverse();
  return AnyIn(c - extent, c + extent, [&](const Eigen::Vector3d& p) {
    return ((X_box_W * p).cwiseAbs().array() <= grown.array()).all();
  });
}

// ---------------------------------------------------------------------------
// SimArm

HandBoxes HandBoxesOf(const PhysicsOptions& options) {
  HandBoxes hand;
  hand.palm_half = 0.5 * options.palm_size_m;
  hand.palm_center_G = Eigen::Vector3d(
      0.0, 0.0, options.tcp_from_fingertip_m - options.finger_depth_m - hand.palm_half.z());
  hand.finger_depth_m = options.finger_depth_m;
  hand.finger_width_m = options.finger_width_m;
  hand.finger_thickness_m = options.finger_thickness_m;
  hand.tcp_from_fingertip_m = options.tcp_from_fingertip_m;
  hand.max_opening_m = options.max_opening_m;
  return hand;
}

Eigen::Isometry3d SimArm::DefaultBase() {
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.translation() = Eigen::Vector3d(-0.5, 0.0, 0.0);
  return X_WB;
}

std::shared_ptr<const SimArm> SimArm::Load(const std::string& robot,
                                           const std::optional<Eigen::Isometry3d>& X_WB,
                                           const HandBoxes& hand) {
  std::shared_ptr<SimArm> arm(new SimArm(RobotModel::Load(robot)));
  arm->spec_ = robot;
  arm->X_WB_ = X_WB ? *X_WB : DefaultBase();
  arm->hand_ = hand;
  if (!IsRigidTransform(arm->X_WB_)) {
    throw std::invalid_argument("sim arm: the base pose of " + robot +
                                " is not a finite rigid transform; give X Y Z QW QX QY QZ with "
                                "a unit quaternion.");
  }
  if (arm->X_WB_.translation().z() < -0.02) {
    throw std::invalid_argument("sim arm: the base of " + robot + " stands " +
                                std::to_string(-arm->X_WB_.translation().z()) +
                                " m below the table's plane; the arm stands on it (z >= 0).");
  }
  // The simulator's hand is the Franka hand: its TCP offset mounts it.
  arm->X_TG_ = GripperPreset("franka").X_FG;
  const Plane table_W(Eigen::Vector3d::UnitZ(), 0.0);
  arm->table_B_ = {TransformPlane(arm->X_WB_.inverse(), table_W)};

  // The capsules in the frames of the bodies: a link follows the last joint
  // whose motion moves it.
  const RobotModel& model = arm->robot_;
  const int dof = model.dof();
  std::vector<Eigen::Isometry3d> X_BL0, X_BL1;
  model.chain().LinkPoses(Eigen::VectorXd::Zero(dof), &X_BL0);
  std::vector<int> link_joint(X_BL0.size(), -1);
  for (int j = 0; j < dof; ++j) {
    Eigen::VectorXd q = Eigen::VectorXd::Zero(dof);
    q[j] = 0.5;
    model.chain().LinkPoses(q, &X_BL1);
    for (std::size_t l = 0; l < X_BL0.size(); ++l) {
      if (!X_BL0[l].isApprox(X_BL1[l], 1e-9)) link_joint[l] = std::max(link_joint[l], j);
    }
  }
  std::vector<Eigen::Isometry3d> X_BJ(dof);  // the bodies at q = 0
  for (int j = 0; j < dof; ++j) {
    X_BJ[j] =
        (j == 0 ? Eigen::Isometry3d::Identity() : X_BJ[j - 1]) * model.chain().joints()[j].X_PJ;
  }
  std::vector<char> plane_checked(model.capsules().size(), 0);
  for (const int c : model.plane_checked_capsules()) plane_checked[c] = 1;
  for (std::size_t c = 0; c < model.capsules().size(); ++c) {
    const RobotCapsule& capsule = model.capsules()[c];
    BodyCapsule body;
    body.joint = link_joint[capsule.link];
    const Eigen::Isometry3d X_JL =
        body.joint < 0 ? X_BL0[capsule.link] : X_BJ[body.joint].inverse() * X_BL0[capsule.link];
    body.a = X_JL * capsule.capsule.a;
    body.b = X_JL * capsule.capsule.b;
    body.radius = capsule.capsule.radius;
    body.plane_checked = plane_checked[c] != 0;
    arm->body_capsules_.push_back(body);
  }

  // Home: the hand pointing down (closing along y of B) above kHomeHand_B.
  Eigen::Isometry3d X_BG = Eigen::Isometry3d::Identity();
  X_BG.linear() << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  X_BG.translation() = kHomeHand_B;
  const Eigen::Isometry3d X_BT = X_BG * arm->X_TG_.inverse();
  const Eigen::VectorXd mid = 0.5 * (arm->robot_.lower() + arm->robot_.upper());
  double best = -std::numeric_limits<double>::infinity();
  for (const Eigen::VectorXd& q : arm->robot_.InverseKinematics(X_BT, &mid)) {
    if (arm->InCollision(q)) continue;
    const double height = LinkHeight(arm->robot_, q) - 1e-3 * (q - mid).norm();
    if (height > best) {
      best = height;
      arm->home_ = q;
    }
  }
  if (arm->home_.size() == 0) {
    throw std::invalid_argument("sim arm: " + robot +
                                " has no collision-free configuration with the hand pointing "
                                "down 0.45 m above the table, 0.25 m in front of the base; it "
                                "cannot serve the workspace from there.");
  }
  return arm;
}

Eigen::Isometry3d SimArm::HandPose(const Eigen::VectorXd& q) const {
  return X_WB_ * robot_.ToolPose(q) * X_TG_;
}

std::vector<Eigen::VectorXd> SimArm::FreeIk(const Eigen::Isometry3d& X_WG,
                                            const Eigen::VectorXd& q_ref) const {
  const Eigen::Isometry3d X_BT = X_WB_.inverse() * X_WG * X_TG_.inverse();
  std::vector<std::pair<double, Eigen::VectorXd>> found;
  for (Eigen::VectorXd q : robot_.InverseKinematics(X_BT, &q_ref)) {
    WrapNear(q_ref, robot_.lower(), robot_.upper(), &q);
    if (InCollision(q)) continue;
    found.emplace_back((q - q_ref).cwiseAbs().sum(), std::move(q));
  }
  std::stable_sort(found.begin(), found.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<Eigen::VectorXd> solutions;
  for (auto& [distance, q] : found) {
    // The Panda's q7 sweep gives near-copies: keep solutions apart.
    bool copy = false;
    for (const Eigen::VectorXd& kept : solutions) copy = copy || MaxAbs(kept - q) < 0.05;
    if (!copy) solutions.push_back(std::move(q));
  }
  return solutions;
}

// FreeIk() without sorting, de-duplicating, or collision-checking solutions
// farther than the best so far: it runs at every step of the Cartesian
// lines, FreeIk() once per attempt.
std::optional<Eigen::VectorXd> SimArm::NearestIk(const Eigen::Isometry3d& X_WG,
                                                 const Eigen::VectorXd& q_ref) const {
  const Eigen::Isometry3d X_BT = X_WB_.inverse() * X_WG * X_TG_.inverse();
  std::optional<Eigen::VectorXd> best;
  double best_distance = std::numeric_limits<double>::infinity();
  for (Eigen::VectorXd q : robot_.InverseKinematics(X_BT, &q_ref)) {
    WrapNear(q_ref, robot_.lower(), robot_.upper(), &q);
    const double distance = (q - q_ref).cwiseAbs().sum();
    if (distance >= best_distance || InCollision(q)) continue;
    best_distance = distance;
    best = std::move(q);
  }
  return best;
}

bool SimArm::LinksHitPoints(const Eigen::VectorXd& q, const ObstaclePoints& points,
                            double margin_m) const {
  if (points.empty()) return false;
  std::vector<Eigen::Isometry3d> X_BL;
  robot_.chain().LinkPoses(q, &X_BL);
  const std::vector<RobotCapsule>& capsules = robot_.capsules();
  for (const int c : robot_.plane_checked_capsules()) {
    const Eigen::Isometry3d X_WL = X_WB_ * X_BL[capsules[c].link];
    const Capsule& capsule = capsules[c].capsule;
    if (points.NearCapsule(X_WL * capsule.a, X_WL * capsule.b, capsule.radius, margin_m)) {
      return true;
    }
  }
  return false;
}

bool SimArm::HandHitsPoints(const Eigen::VectorXd& q, double opening_m,
                            const ObstaclePoints& points, double margin_m) const {
  const Eigen::Isometry3d X_WG = HandPose(q);
  const Eigen::Vector3d finger_half(0.5 * hand_.finger_width_m, 0.5 * hand_.finger_thickness_m,
                                    0.5 * hand_.finger_depth_m);
  std::array<std::pair<Eigen::Isometry3d, Eigen::Vector3d>, 3> boxes;
  boxes[0] = {X_WG * Eigen::Translation3d(hand_.palm_center_G), hand_.palm_half};
  for (int side = 0; side < 2; ++side) {
    const Eigen::Vector3d center((0.0),
                                 (side == 0 ? 1.0 : -1.0) * (0.5 * opening_m + finger_half.y()),
                                 hand_.tcp_from_fingertip_m - finger_half.z());
    boxes[1 + side] = {X_WG * Eigen::Translation3d(center), finger_half};
  }
  for (const auto& [X_W_box, half] : boxes) {
    // The table: the box's lowest point (its centre less its extent in z).
    const double lowest = X_W_box.translation().z() - X_W_box.linear().row(2).cwiseAbs().dot(half);
    if (lowest < margin_m) return true;
    if (points.InBox(X_W_box, half, margin_m)) return true;
  }
  return false;
}

// ---------------------------------------------------------------------------
// Planning

const char* ArmPlanFailureName(ArmPlanFailure failure) {
  switch (failure) {
    case ArmPlanFailure::kNone:
      return "none";
    case ArmPlanFailure::kNoIkPregrasp:
      return "no_ik_pregrasp";
    case ArmPlanFailure::kNoPath:
      return "no_path";
    case ArmPlanFailure::kNoIkApproach:
      return "approach_blocked";
    case ArmPlanFailure::kNoIkLift:
      return "lift_blocked";
  }
  return "unknown";
}

std::vector<Eigen::VectorXd> JointMove(const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                                       const ArmMotionOptions& options) {
  const double step = options.joint_speed_rad_s * options.timestep_s;
  const int n = std::max(1, static_cast<int>(std::ceil(MaxAbs(b - a) / step)));
  std::vector<Eigen::VectorXd> targets;
  targets.reserve(n);
  for (int k = 1; k <= n; ++k) targets.push_back(a + (b - a) * (static_cast<double>(k) / n));
  return targets;
}

namespace {

// A straight joint move a → b free of self-, table and observed-point
// collision (links within link_margin_m; the hand on a point, but for the
// final configuration, which the grasp planner checked with its own model).
bool JointMoveIsFree(const SimArm& arm, const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                     double opening_m, const ObstaclePoints& points,
                     const ArmMotionOptions& options) {
  const int n = std::max(1, static_cast<int>(std::ceil(MaxAbs(b - a) / options.check_step_rad)));
  for (int k = 1; k <= n; ++k) {
    const Eigen::VectorXd q = a + (b - a) * (static_cast<double>(k) / n);
    if (arm.InCollision(q) || arm.LinksHitPoints(q, points, options.link_margin_m)) return false;
    if (k < n && arm.HandHitsPoints(q, opening_m, points, 0.0)) return false;
  }
  return true;
}

}  // namespace

bool PlanArmLine(const SimArm& arm, const Eigen::VectorXd& q_start, const Eigen::Isometry3d& X_WA,
                 const Eigen::Vector3d& d_W, const ObstaclePoints& points,
                 const ArmMotionOptions& options, std::vector<Eigen::VectorXd>* targets) {
  const int n = std::max(1, static_cast<int>(std::ceil(d_W.norm() / options.line_step_m)));
  const double segment_m = d_W.norm() / n;
  const int per_segment = std::max(
      1, static_cast<int>(std::ceil(segment_m / (options.hand_speed_m_s * options.timestep_s))));
  Eigen::VectorXd q = q_start;
  for (int k = 1; k <= n; ++k) {
    Eigen::Isometry3d X = X_WA;
    X.translation() += d_W * (static_cast<double>(k) / n);
    const std::optional<Eigen::VectorXd> next = arm.NearestIk(X, q);
    if (!next || MaxAbs(*next - q) > options.max_line_jump_rad ||
        arm.LinksHitPoints(*next, points, options.link_margin_m)) {
      return false;
    }
    for (int s = 1; s <= per_segment; ++s) {
      targets->push_back(q + (*next - q) * (static_cast<double>(s) / per_segment));
    }
    q = *next;
  }
  return true;
}

namespace {

// The move from q_now to q_pre (the hand at X_WP): a straight joint move if
// it is free, else through a waypoint — the hand backed off along the
// approach (then in along it), or raised above the pre-grasp, or both.
bool PlanTransfer(const SimArm& arm, const Eigen::VectorXd& q_now, const Eigen::VectorXd& q_pre,
                  const Eigen::Isometry3d& X_WP, const Eigen::Vector3d& approach_W,
                  double opening_m, const ObstaclePoints& points, const ArmMotionOptions& options,
                  ArmPlan* plan) {
  if (JointMoveIsFree(arm, q_now, q_pre, opening_m, points, options)) {
    plan->transfer = JointMove(q_now, q_pre, options);
    return true;
  }
  const Eigen::Vector3d back = -options.detour_back_m * approach_W;
  const Eigen::Vector3d up(0.0, 0.0,
                           std::max(0.0, options.detour_height_m - X_WP.translation().z()));
  for (const Eigen::Vector3d& offset : {back, up, Eigen::Vector3d(back + up)}) {
    Eigen::Isometry3d X_WV = X_WP;
    X_WV.translation() += offset;
    if (X_WV.translation().z() < 0.0) continue;
    const std::optional<Eigen::VectorXd> q_via = arm.NearestIk(X_WV, q_pre);
    if (!q_via || !JointMoveIsFree(arm, q_now, *q_via, opening_m, points, options)) continue;
    // From the waypoint to the pre-grasp in a straight line, the hand
    // checked on the way.
    std::vector<Eigen::VectorXd> in;
    if (!PlanArmLine(arm, *q_via, X_WV, -offset, points, options, &in) || in.empty()) continue;
    bool hand_free = true;
    for (std::size_t k = 0; hand_free && k + 1 < in.size(); k += 10) {
      hand_free = !arm.HandHitsPoints(in[k], opening_m, points, 0.0);
    }
    if (!hand_free) continue;
    plan->detour = true;
    plan->transfer = JointMove(q_now, *q_via, options);
    // The line ends at the IK nearest its last step; the approach starts at
    // q_pre, which is the same pose: join them.
    in.back() = q_pre;
    plan->transfer.insert(plan->transfer.end(), in.begin(), in.end());
    return true;
  }
  return false;
}

}  // namespace

ArmPlan PlanArmAttempt(const SimArm& arm, const Eigen::VectorXd& q_now,
                       const Eigen::Isometry3d& X_WP, const Eigen::Isometry3d& X_WG,
                       const Eigen::Vector3d& lift_W, double opening_m,
                       const ObstaclePoints& points, const ArmMotionOptions& options) {
  const Eigen::Vector3d approach_W = X_WG.linear().col(2);
  // The pre-grasp's IK solutions nearest first; the first that works
  // end to end is taken. The failure reported is the nearest solution's.
  const std::vector<Eigen::VectorXd> candidates = arm.FreeIk(X_WP, q_now);
  ArmPlan first;
  first.failure = ArmPlanFailure::kNoIkPregrasp;
  for (std::size_t c = 0; c < candidates.size() && c < options.max_pregrasp_solutions; ++c) {
    const Eigen::VectorXd& q_pre = candidates[c];
    ArmPlan plan;
    if (arm.LinksHitPoints(q_pre, points, options.link_margin_m)) {
      plan.failure = ArmPlanFailure::kNoIkPregrasp;
    } else if (!PlanArmLine(arm, q_pre, X_WP, X_WG.translation() - X_WP.translation(), points,
                            options, &plan.approach)) {
      plan.failure = ArmPlanFailure::kNoIkApproach;
    } else if (!PlanArmLine(arm, plan.approach.empty() ? q_pre : plan.approach.back(), X_WG, lift_W,
                            ObstaclePoints(), options, &plan.lift)) {
      plan.failure = ArmPlanFailure::kNoIkLift;
    } else if (!PlanTransfer(arm, q_now, q_pre, X_WP, approach_W, opening_m, points, options,
                             &plan)) {
      plan.failure = ArmPlanFailure::kNoPath;
    } else {
      return plan;
    }
    if (c == 0) first.failure = plan.failure;
  }
  return first;
}

std::vector<Eigen::VectorXd> PlanArmReturn(const SimArm& arm, const Eigen::VectorXd& q_now,
                                           double retreat_m, const ArmMotionOptions& options) {
  std::vector<Eigen::VectorXd> targets;
  const Eigen::Isometry3d X_WG = arm.HandPose(q_now);
  // Up as far as the IK allows (a line step at a time, at the hand speed).
  const int n = std::max(1, static_cast<int>(std::ceil(retreat_m / options.line_step_m)));
  const int per_segment = std::max(
      1,
      static_cast<int>(std::ceil(retreat_m / n / (options.hand_speed_m_s * options.timestep_s))));
  Eigen::VectorXd q = q_now;
  for (int k = 1; k <= n; ++k) {
    Eigen::Isometry3d X = X_WG;
    X.translation().z() += retreat_m * k / n;
    const std::optional<Eigen::VectorXd> next = arm.NearestIk(X, q);
    if (!next || MaxAbs(*next - q) > options.max_line_jump_rad) break;
    for (int s = 1; s <= per_segment; ++s) {
      targets.push_back(q + (*next - q) * (static_cast<double>(s) / per_segment));
    }
    q = *next;
  }
  const std::vector<Eigen::VectorXd> home = JointMove(q, arm.home(), options);
  targets.insert(targets.end(), home.begin(), home.end());
  return targets;
}

}  // namespace sqgrasp::sim
