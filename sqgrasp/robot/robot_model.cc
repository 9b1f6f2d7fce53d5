#include "sqgrasp/robot/robot_model.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>

#include "sqgrasp/common/format.h"
#include "sqgrasp/robot/internal/bundled_robots.h"
#include "sqgrasp/robot/kdl_ik.h"
#include "sqgrasp/robot/panda_kinematics.h"
#include "sqgrasp/robot/ur_kinematics.h"

namespace sqgrasp {

struct RobotModel::Solvers {
  UrParameters ur;
  PandaParameters panda;
  int q7_samples = 36;
  std::unique_ptr<KdlIkSolver> kdl;
};

namespace {

// The allowed-collision matrix tests every candidate pair in each of 2,000
// configurations: at most kMaxCapsules capsules keep that well under a second.
constexpr std::size_t kMaxCapsules = 64;

// Strict YAML reading: every message names the source and the key.
class YamlReader {
 public:
  explicit YamlReader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void Fail(const std::string& problem) const {
    throw std::invalid_argument("robot " + source_ + ": " + problem);
  }

  // The map `node` (called `key`) may only hold `allowed` keys, each once,
  // and must hold `required`.
  void CheckKeys(const YAML::Node& node, const std::string& key,
                 const std::set<std::string>& allowed,
                 const std::set<std::string>& required) const {
    if (!node.IsMap()) Fail("'" + key + "' must be a map.");
    std::set<std::string> seen;
    for (const auto& entry : node) {
      const std::string name = entry.first.Scalar();
      if (!allowed.count(name)) {
        std::string list;
        for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
        Fail("unknown key '" + Path(key, name) + "'; the keys are " + list + ".");
      }
      if (!seen.insert(name).second) Fail("key '" + Path(key, name) + "' appears twice.");
    }
    for (const std::string& name : required) {
      if (!seen.count(name)) Fail("missing key '" + Path(key, name) + "'.");
    }
  }

  std::string Text(const YAML::Node& node, const std::string& key) const {
    if (!node || !node.IsScalar() || node.Scalar().empty()) {
      Fail("'" + key + "' must be a non-empty word or string.");
    }
    return node.Scalar();
  }

  double Number(const YAML::Node& node, const std::string& key) const {
    if (!node || !node.IsScalar()) Fail("'" + key + "' must be a number.");
    double value;
    try {
      value = node.as<double>();
    } catch (const YAML::Exception&) {
      Fail("'" + key + "' is '" + node.Scalar() + "', not a number.");
    }
    if (!std::isfinite(value)) Fail("'" + key + "' is " + node.Scalar() + "; it must be finite.");
    return value;
  }

  int Integer(const YAML::Node& node, const std::string& key, int lo, int hi) const {
    const double value = Number(node, key);
    if (value != std::floor(value) || value < lo || value > hi) {
      Fail("'" + key + "' is " + FormatNumber(value) + "; it must be a whole number in [" +
           std::to_string(lo) + ", " + std::to_string(hi) + "].");
    }
    return static_cast<int>(value);
  }

  Eigen::Vector3d Triple(const YAML::Node& node, const std::string& key) const {
    if (!node || !node.IsSequence() || node.size() != 3) {
      Fail("'" + key + "' must be a list of 3 numbers, e.g. [0, 0, 0.1].");
    }
    Eigen::Vector3d value;
    for (int i = 0; i < 3; ++i) value[i] = Number(node[i], key);
    return value;
  }

 private:
  static std::string Path(const std::string& key, const std::string& name) {
    return key.empty() ? name : key + "." + name;
  }
  std::string source_;
};

Eigen::Isometry3d PoseFromXyzRpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  X.translation() = xyz;
  return X;
}

double PoseDifference(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff();
}

// Height of a capsule's lowest point above a plane (negative: below).
double PlaneClearance(const Capsule& c, const Plane& plane) {
  return std::min(plane.SignedDistance(c.a), plane.SignedDistance(c.b)) - c.radius;
}

std::string ReadFile(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(what + " " + path + ": cannot be opened; check the path.");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw std::invalid_argument(what + " " + path + ": cannot be read.");
  return text.str();
}

}  // namespace

std::vector<std::string> RobotModel::BundledRobotNames() {
  std::vector<std::string> names;
  for (const internal::BundledRobot& robot : internal::BundledRobots()) names.push_back(robot.name);
  return names;
}

std::pair<std::string, std::string> RobotModel::BundledRobotFiles(const std::string& name) {
  for (const internal::BundledRobot& robot : internal::BundledRobots()) {
    if (name == robot.name) return {robot.yaml, robot.urdf};
  }
  std::string known;
  for (const std::string& n : BundledRobotNames()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("robot '" + name + "' is not bundled; the bundled robots are " +
                              known + ".");
}

RobotModel RobotModel::Load(const std::string& name_or_path) {
  for (const internal::BundledRobot& robot : internal::BundledRobots()) {
    if (name_or_path == robot.name) {
      const std::string urdf = robot.urdf;
      const std::string urdf_name = robot.name + std::string(".urdf");
      return FromYaml(robot.yaml, robot.name, [&](const std::string& path) {
        if (path != urdf_name) {
          throw std::invalid_argument("bundled robot " + std::string(robot.name) + " names URDF '" +
                                      path + "', expected " + urdf_name + ".");
        }
        return urdf;
      });
    }
  }
  std::ifstream probe(name_or_path);
  if (!probe) {
    std::string known;
    for (const std::string& n : BundledRobotNames()) known += (known.empty() ? "" : ", ") + n;
    throw std::invalid_argument("robot '" + name_or_path + "' is neither a bundled robot (" +
                                known + ") nor a readable robot YAML file (docs/robots.md).");
  }
  const std::string yaml = ReadFile(name_or_path, "robot");
  const std::size_t slash = name_or_path.find_last_of('/');
  const std::string folder = slash == std::string::npos ? "" : name_or_path.substr(0, slash + 1);
  return FromYaml(yaml, name_or_path, [&](const std::string& path) {
    return ReadFile(!path.empty() && path[0] == '/' ? path : folder + path, "URDF");
  });
}

RobotModel RobotModel::FromYaml(const std::string& yaml, const std::string& source,
                                const std::function<std::string(const std::string&)>& read_urdf) {
  const YamlReader in(source);
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    in.Fail(std::string("not valid YAML (") + e.what() + ").");
  }
  in.CheckKeys(root, "", {"name", "urdf", "base_link", "tip_link", "tcp_offset", "ik", "collision"},
               {"name", "urdf", "base_link", "tip_link", "ik"});
  RobotModel robot;
  robot.name_ = in.Text(root["name"], "name");
  if (robot.name_.size() > 64) in.Fail("'name' has more than 64 characters.");
  const std::string urdf_path = in.Text(root["urdf"], "urdf");
  robot.chain_ = std::make_shared<const KinematicChain>(KinematicChain::FromUrdf(
      read_urdf(urdf_path), urdf_path, in.Text(root["base_link"], "base_link"),
      in.Text(root["tip_link"], "tip_link")));
  const KinematicChain& chain = *robot.chain_;
  robot.lower_ = chain.lower();
  robot.upper_ = chain.upper();
  if (chain.dof() < 1)
    in.Fail("the chain " + root["base_link"].Scalar() + " → " + root["tip_link"].Scalar() +
            " has no moving joint.");

  if (const YAML::Node offset = root["tcp_offset"]) {
    in.CheckKeys(offset, "tcp_offset", {"xyz_m", "rpy_rad"}, {});
    const Eigen::Vector3d xyz =
        offset["xyz_m"] ? in.Triple(offset["xyz_m"], "tcp_offset.xyz_m") : Eigen::Vector3d::Zero();
    const Eigen::Vector3d rpy = offset["rpy_rad"]
                                    ? in.Triple(offset["rpy_rad"], "tcp_offset.rpy_rad")
                                    : Eigen::Vector3d::Zero();
    if (xyz.norm() > 2.0) in.Fail("'tcp_offset.xyz_m' is over 2 m from the tip.");
    robot.X_tip_tool_ = PoseFromXyzRpy(xyz, rpy);
  }
  robot.max_reach_m_ = chain.MaxReach() + robot.X_tip_tool_.translation().norm();

  // The IK solver; a closed form must agree with the URDF chain.
  auto solvers = std::make_shared<Solvers>();
  const YAML::Node ik = root["ik"];
  in.CheckKeys(ik, "ik", {"solver", "dh", "q7_samples", "restarts", "max_iterations", "seed"},
               {"solver"});
  const std::string kind = in.Text(ik["solver"], "ik.solver");
  auto forbid = [&](std::initializer_list<const char*> keys) {
    for (const char* key : keys) {
      if (ik[key]) in.Fail("'ik." + std::string(key) + "' does not apply to solver " + kind + ".");
    }
  };
  std::function<Eigen::Isometry3d(const Eigen::VectorXd&)> closed_form_fk;
  if (kind == "ur") {
    forbid({"q7_samples", "restarts", "max_iterations", "seed"});
    robot.solver_ = IkSolverKind::kUr;
    if (chain.dof() != 6)
      in.Fail("ik solver ur needs 6 joints; the chain has " + std::to_string(chain.dof()) + ".");
    const YAML::Node dh = ik["dh"];
    if (!dh) in.Fail("missing key 'ik.dh' (d1, a2, a3, d4, d5, d6 of the standard DH table).");
    in.CheckKeys(dh, "ik.dh", {"d1", "a2", "a3", "d4", "d5", "d6"},
                 {"d1", "a2", "a3", "d4", "d5", "d6"});
    UrParameters& ur = solvers->ur;
    ur.name = robot.name_;
    ur.d1 = in.Number(dh["d1"], "ik.dh.d1");
    ur.a2 = in.Number(dh["a2"], "ik.dh.a2");
    ur.a3 = in.Number(dh["a3"], "ik.dh.a3");
    ur.d4 = in.Number(dh["d4"], "ik.dh.d4");
    ur.d5 = in.Number(dh["d5"], "ik.dh.d5");
    ur.d6 = in.Number(dh["d6"], "ik.dh.d6");
    ur.lower = robot.lower_;
    ur.upper = robot.upper_;
    try {
      ur.Validate();
    } catch (const std::invalid_argument& e) {
      in.Fail(std::string("ik.dh: ") + e.what());
    }
    closed_form_fk = [&ur](const Eigen::VectorXd& q) {
      return UrForwardKinematics(ur, JointVector6(q));
    };
  } else if (kind == "panda") {
    forbid({"dh", "restarts", "max_iterations", "seed"});
    robot.solver_ = IkSolverKind::kPanda;
    if (chain.dof() != 7)
      in.Fail("ik solver panda needs 7 joints; the chain has " + std::to_string(chain.dof()) + ".");
    solvers->panda = PandaDefaultParameters();
    solvers->panda.lower = robot.lower_;
    solvers->panda.upper = robot.upper_;
    solvers->q7_samples =
        ik["q7_samples"] ? in.Integer(ik["q7_samples"], "ik.q7_samples", 2, 3600) : 36;
    const PandaParameters& panda = solvers->panda;
    closed_form_fk = [&panda](const Eigen::VectorXd& q) {
      return PandaForwardKinematics(panda, JointVector7(q));
    };
  } else if (kind == "kdl") {
    forbid({"dh", "q7_samples"});
    robot.solver_ = IkSolverKind::kKdl;
    KdlIkOptions options;
    if (ik["restarts"]) options.restarts = in.Integer(ik["restarts"], "ik.restarts", 1, 10000);
    if (ik["max_iterations"]) {
      options.max_iterations = in.Integer(ik["max_iterations"], "ik.max_iterations", 1, 100000);
    }
    if (ik["seed"])
      options.seed = static_cast<unsigned>(in.Integer(ik["seed"], "ik.seed", 0, 1 << 30));
    solvers->kdl = std::make_unique<KdlIkSolver>(chain, options);
  } else {
    in.Fail("'ik.solver' is '" + kind + "'; use ur, panda or kdl.");
  }
  if (closed_form_fk) {
    // The closed form is only valid for the chain it was derived for.
    std::mt19937_64 rng(7);
    Eigen::VectorXd q(chain.dof());
    for (int trial = 0; trial < 64; ++trial) {
      for (int j = 0; j < chain.dof(); ++j) {
        q[j] = std::uniform_real_distribution<double>(robot.lower_[j], robot.upper_[j])(rng);
      }
      const double error = PoseDifference(closed_form_fk(q), chain.TipPose(q));
      if (!(error < 1e-9)) {
        in.Fail("the closed-form IK of solver " + kind + " disagrees with the URDF chain " +
                root["base_link"].Scalar() + " → " + root["tip_link"].Scalar() + " by " +
                FormatNumber(error) +
                " (pose matrix entry); fix the parameters, the links, or use ik.solver: kdl.");
      }
    }
  }
  robot.solvers_ = solvers;

  // The capsule model.
  const YAML::Node collision = root["collision"];
  std::vector<int> body;  // per link: the moving joints it follows
  {
    // A link follows joint j when moving j moves it (serial chain).
    std::vector<Eigen::Isometry3d> X0, X1;
    Eigen::VectorXd q = 0.5 * (robot.lower_ + robot.upper_);
    chain.LinkPoses(q, &X0);
    body.assign(X0.size(), 0);
    for (int j = 0; j < chain.dof(); ++j) {
      Eigen::VectorXd moved = q;
      moved[j] += 0.1;
      chain.LinkPoses(moved, &X1);
      for (std::size_t l = 0; l < X0.size(); ++l) {
        if (PoseDifference(X0[l], X1[l]) > 1e-12) body[l] = std::max(body[l], j + 1);
      }
    }
  }
  if (collision) {
    in.CheckKeys(collision, "collision", {"margin_m", "floor_z_m", "capsules"}, {"capsules"});
    if (collision["margin_m"]) {
      robot.margin_m_ = in.Number(collision["margin_m"], "collision.margin_m");
      if (robot.margin_m_ < 0.0 || robot.margin_m_ > 0.2) {
        in.Fail("'collision.margin_m' is " + FormatNumber(robot.margin_m_) + "; use 0-0.2 m.");
      }
    }
    if (const YAML::Node floor = collision["floor_z_m"]; floor && !floor.IsNull()) {
      robot.floor_ = Plane(Eigen::Vector3d::UnitZ(), -in.Number(floor, "collision.floor_z_m"));
    }
    const YAML::Node capsules = collision["capsules"];
    if (!capsules.IsSequence()) in.Fail("'collision.capsules' must be a list.");
    if (capsules.size() > kMaxCapsules) {
      in.Fail("'collision.capsules' has " + std::to_string(capsules.size()) +
              " capsules; at most " + std::to_string(kMaxCapsules) +
              " are allowed: merge some (a few per link are enough).");
    }
    for (std::size_t i = 0; i < capsules.size(); ++i) {
      const std::string key = "collision.capsules[" + std::to_string(i) + "]";
      const YAML::Node c = capsules[i];
      in.CheckKeys(c, key, {"name", "link", "a", "b", "radius"}, {"link", "a", "b", "radius"});
      RobotCapsule capsule;
      capsule.name = c["name"] ? in.Text(c["name"], key + ".name") : "capsule " + std::to_string(i);
      const std::string link = in.Text(c["link"], key + ".link");
      capsule.link = chain.LinkIndex(link);
      if (capsule.link < 0) {
        std::string links;
        for (const std::string& l : chain.link_names()) links += (links.empty() ? "" : ", ") + l;
        in.Fail("'" + key + ".link' is '" + link + "', not a link of the chain (" + links + ").");
      }
      capsule.capsule.a = in.Triple(c["a"], key + ".a");
      capsule.capsule.b = in.Triple(c["b"], key + ".b");
      capsule.capsule.radius = in.Number(c["radius"], key + ".radius");
      if (!(capsule.capsule.radius > 0.0 && capsule.capsule.radius < 1.0)) {
        in.Fail("'" + key + ".radius' is " + FormatNumber(capsule.capsule.radius) +
                "; it must be in (0, 1) m.");
      }
      robot.capsules_.push_back(capsule);
    }
  }

  // Allowed collisions from 2,000 seeded random configurations: a pair is
  // checked when the capsules are on bodies more than one joint apart and
  // seen apart at least once; a capsule is checked against planes when it
  // moves and is seen clear of the floor at least once.
  const int n = static_cast<int>(robot.capsules_.size());
  std::vector<std::pair<int, int>> candidates;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      if (std::abs(body[robot.capsules_[i].link] - body[robot.capsules_[j].link]) > 1) {
        candidates.push_back({i, j});
      }
    }
  }
  std::vector<bool> pair_apart(candidates.size(), false), clear_of_floor(n, !robot.floor_);
  std::mt19937_64 rng(1);
  std::vector<Capsule> posed;
  Eigen::VectorXd q(chain.dof());
  for (int s = 0; s < 2000; ++s) {
    for (int j = 0; j < chain.dof(); ++j) {
      q[j] = std::uniform_real_distribution<double>(robot.lower_[j], robot.upper_[j])(rng);
    }
    robot.PosedCapsules(q, &posed);
    for (std::size_t c = 0; c < candidates.size(); ++c) {
      pair_apart[c] = pair_apart[c] ||
                      CapsuleDistance(posed[candidates[c].first], posed[candidates[c].second]) >
                          robot.margin_m_;
    }
    if (robot.floor_) {
      for (int c = 0; c < n; ++c) {
        clear_of_floor[c] =
            clear_of_floor[c] || PlaneClearance(posed[c], *robot.floor_) > robot.margin_m_;
      }
    }
  }
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    if (pair_apart[c]) robot.checked_pairs_.push_back(candidates[c]);
  }
  for (int c = 0; c < n; ++c) {
    if (body[robot.capsules_[c].link] > 0 && clear_of_floor[c]) robot.plane_checked_.push_back(c);
  }
  return robot;
}

Eigen::Isometry3d RobotModel::ToolPose(const Eigen::VectorXd& q) const {
  return chain_->TipPose(q) * X_tip_tool_;
}

std::vector<Eigen::VectorXd> RobotModel::InverseKinematics(const Eigen::Isometry3d& X_BT,
                                                           const Eigen::VectorXd* seed) const {
  const Eigen::Isometry3d X_B_tip = X_BT * X_tip_tool_.inverse();
  std::vector<Eigen::VectorXd> solutions;
  switch (solver_) {
    case IkSolverKind::kUr:
      for (const JointVector6& q : UrInverseKinematics(solvers_->ur, X_B_tip)) {
        solutions.push_back(q);
      }
      break;
    case IkSolverKind::kPanda:
      for (const JointVector7& q :
           PandaInverseKinematicsSweep(solvers_->panda, X_B_tip, solvers_->q7_samples)) {
        solutions.push_back(q);
      }
      break;
    case IkSolverKind::kKdl:
      solutions = solvers_->kdl->Solve(X_B_tip, seed);
      break;
  }
  return solutions;
}

std::optional<Eigen::VectorXd> RobotModel::CollisionFreeSolution(
    const Eigen::Isometry3d& X_BT, const std::vector<Plane>& obstacles,
    const Eigen::VectorXd* seed) const {
  if (solver_ == IkSolverKind::kPanda) {
    // q7 by q7, stopping at the first free solution: most reachable poses
    // have one at the first q7 that has any.
    const Eigen::Isometry3d X_B_tip = X_BT * X_tip_tool_.inverse();
    const PandaParameters& panda = solvers_->panda;
    for (int k = 0; k < solvers_->q7_samples; ++k) {
      const double q7 = PandaSweepQ7(panda, solvers_->q7_samples, k);
      for (const JointVector7& q : PandaInverseKinematics(panda, X_B_tip, q7)) {
        const Eigen::VectorXd qx = q;
        if (!InCollision(qx, obstacles)) return qx;
      }
    }
    return std::nullopt;
  }
  if (solver_ == IkSolverKind::kKdl) {
    // The search goes on past solutions in collision.
    std::vector<Eigen::VectorXd> free =
        solvers_->kdl->Solve(X_BT * X_tip_tool_.inverse(), seed, nullptr,
                             [&](const Eigen::VectorXd& q) { return !InCollision(q, obstacles); });
    if (free.empty()) return std::nullopt;
    return std::move(free.front());
  }
  for (Eigen::VectorXd& q : InverseKinematics(X_BT, seed)) {
    if (!InCollision(q, obstacles)) return std::move(q);
  }
  return std::nullopt;
}

void RobotModel::PosedCapsules(const Eigen::VectorXd& q, std::vector<Capsule>* posed) const {
  thread_local std::vector<Eigen::Isometry3d> X_BL;
  chain_->LinkPoses(q, &X_BL);
  posed->resize(capsules_.size());
  for (std::size_t c = 0; c < capsules_.size(); ++c) {
    const Eigen::Isometry3d& X = X_BL[capsules_[c].link];
    (*posed)[c] = {X * capsules_[c].capsule.a, X * capsules_[c].capsule.b,
                   capsules_[c].capsule.radius};
  }
}

bool RobotModel::SelfCollides(const std::vector<Capsule>& posed) const {
  for (const auto& [i, j] : checked_pairs_) {
    if (CapsuleDistance(posed[i], posed[j]) < margin_m_) return true;
  }
  return false;
}

bool RobotModel::PlaneCollides(const std::vector<Capsule>& posed,
                               const std::vector<Plane>& obstacles) const {
  for (const int c : plane_checked_) {
    if (floor_ && PlaneClearance(posed[c], *floor_) < margin_m_) return true;
    for (const Plane& h : obstacles) {
      if (PlaneClearance(posed[c], h) < margin_m_) return true;
    }
  }
  return false;
}

bool RobotModel::InSelfCollision(const Eigen::VectorXd& q) const {
  if (checked_pairs_.empty()) return false;
  thread_local std::vector<Capsule> posed;
  PosedCapsules(q, &posed);
  return SelfCollides(posed);
}

bool RobotModel::InPlaneCollision(const Eigen::VectorXd& q,
                                  const std::vector<Plane>& obstacles) const {
  if (plane_checked_.empty() || (!floor_ && obstacles.empty())) return false;
  thread_local std::vector<Capsule> posed;
  PosedCapsules(q, &posed);
  return PlaneCollides(posed, obstacles);
}

bool RobotModel::InCollision(const Eigen::VectorXd& q, const std::vector<Plane>& obstacles) const {
  if (capsules_.empty()) return false;
  // One forward kinematics for both checks (the map build's inner loop).
  thread_local std::vector<Capsule> posed;
  PosedCapsules(q, &posed);
  return SelfCollides(posed) || PlaneCollides(posed, obstacles);
}

ReachabilityMap::Arm RobotModel::MapArm(bool check_collision) const {
  ReachabilityMap::Arm arm;
  arm.name = name_;
  arm.dof = dof();
  arm.reach_center_B = reach_center_B();
  arm.max_reach_m = max_reach_m_;
  arm.collision_checked = check_collision;
  arm.solve = [this, check_collision](const Eigen::Isometry3d& X_BT, Eigen::VectorXd* q) {
    if (check_collision) {
      std::optional<Eigen::VectorXd> free = CollisionFreeSolution(X_BT);
      if (!free) return false;
      *q = std::move(*free);
      return true;
    }
    std::vector<Eigen::VectorXd> solutions = InverseKinematics(X_BT);
    if (solutions.empty()) return false;
    *q = std::move(solutions.front());
    return true;
  };
  return arm;
}

}  // namespace sqgrasp
