#include "sqgrasp/robot/robot_model.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/robot/panda_kinematics.h"
#include "sqgrasp/robot/ur_kinematics.h"
#include "sqgrasp/testing/reach_checks.h"

namespace sqgrasp {
namespace {

using ::testing::HasSubstr;

Eigen::VectorXd RandomInLimits(const RobotModel& robot, std::mt19937_64* rng) {
  Eigen::VectorXd q(robot.dof());
  for (int j = 0; j < robot.dof(); ++j) {
    q[j] = std::uniform_real_distribution<double>(robot.lower()[j], robot.upper()[j])(*rng);
  }
  return q;
}

double PoseError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff();
}

// A bundled YAML with one text replaced (which must be there).
std::string EditedYaml(const std::string& robot, const std::string& from, const std::string& to) {
  std::string yaml = RobotModel::BundledRobotFiles(robot).first;
  const std::size_t at = yaml.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) yaml.replace(at, from.size(), to);
  return yaml;
}

RobotModel FromEditedYaml(const std::string& robot, const std::string& from,
                          const std::string& to) {
  const std::string urdf = RobotModel::BundledRobotFiles(robot).second;
  return RobotModel::FromYaml(EditedYaml(robot, from, to), "edited.yaml",
                              [&](const std::string&) { return urdf; });
}

std::string LoadError(const std::string& robot, const std::string& from, const std::string& to) {
  try {
    FromEditedYaml(robot, from, to);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(RobotModel, BundledRobotsLoadWithTheirSolvers) {
  EXPECT_EQ(RobotModel::BundledRobotNames(), (std::vector<std::string>{"ur5", "ur5e", "panda"}));
  const RobotModel ur5 = RobotModel::Load("ur5");
  EXPECT_EQ(ur5.name(), "ur5");
  EXPECT_EQ(ur5.dof(), 6);
  EXPECT_EQ(ur5.ik_solver(), IkSolverKind::kUr);
  EXPECT_EQ(ur5.capsules().size(), 8u);
  ASSERT_TRUE(ur5.floor().has_value());
  const RobotModel panda = RobotModel::Load("panda");
  EXPECT_EQ(panda.dof(), 7);
  EXPECT_EQ(panda.ik_solver(), IkSolverKind::kPanda);
  EXPECT_NEAR(panda.lower()[3], -3.0718, 1e-12);
  EXPECT_NEAR(panda.upper()[5], 3.7525, 1e-12);
  EXPECT_EQ(RobotModel::Load("ur5e").ik_solver(), IkSolverKind::kUr);
}

TEST(RobotModel, ToolPoseIsTheDhFlange) {
  const RobotModel ur5 = RobotModel::Load("ur5");
  const RobotModel panda = RobotModel::Load("panda");
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::VectorXd q = RandomInLimits(ur5, &rng);
    EXPECT_LT(PoseError(ur5.ToolPose(q), UrForwardKinematics(Ur5Parameters(), JointVector6(q))),
              1e-12);
    const Eigen::VectorXd p = RandomInLimits(panda, &rng);
    EXPECT_LT(PoseError(panda.ToolPose(p),
                        PandaForwardKinematics(PandaDefaultParameters(), JointVector7(p))),
              1e-12);
  }
}

TEST(RobotModel, UrCapsulesAreTheHousingsAroundTheDhFrames) {
  // The UR5 capsules, posed, against the same housings built in the DH frames
  // (shoulder offset 0.13585 and elbow offset 0.1197 along the joint axes).
  const RobotModel ur5 = RobotModel::Load("ur5");
  const UrParameters ur = Ur5Parameters();
  const double so = 0.13585, fo = 0.13585 - 0.1197;
  struct DhCapsule {
    int frame;
    Eigen::Vector3d a, b;
  };
  const std::vector<DhCapsule> dh = {
      {0, {0, 0, 0}, {0, 0, ur.d1}},    {1, {0, 0, 0}, {0, 0, so}},
      {2, {-ur.a2, 0, so}, {0, 0, so}}, {2, {0, 0, so}, {0, 0, fo}},
      {3, {-ur.a3, 0, fo}, {0, 0, fo}}, {3, {0, 0, fo}, {0, 0, ur.d4}},
      {4, {0, 0, 0}, {0, 0, ur.d5}},    {5, {0, 0, 0}, {0, 0, ur.d6}}};
  ASSERT_EQ(ur5.capsules().size(), dh.size());
  std::mt19937_64 rng(12);
  std::vector<Eigen::Isometry3d> X_BL;
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::VectorXd q = RandomInLimits(ur5, &rng);
    const std::array<Eigen::Isometry3d, 7> X_Bi = UrFramePoses(ur, JointVector6(q));
    ur5.chain().LinkPoses(q, &X_BL);
    for (std::size_t c = 0; c < dh.size(); ++c) {
      const RobotCapsule& capsule = ur5.capsules()[c];
      const Eigen::Isometry3d& X_L = X_BL[capsule.link];
      EXPECT_LT((X_L * capsule.capsule.a - X_Bi[dh[c].frame] * dh[c].a).norm(), 1e-9)
          << capsule.name;
      EXPECT_LT((X_L * capsule.capsule.b - X_Bi[dh[c].frame] * dh[c].b).norm(), 1e-9)
          << capsule.name;
    }
  }
}

TEST(RobotModel, InverseKinematicsReproducesThePose) {
  for (const char* name : {"ur5", "ur5e", "panda"}) {
    const RobotModel robot = RobotModel::Load(name);
    std::mt19937_64 rng(13);
    int solved = 0;
    for (int trial = 0; trial < 300; ++trial) {
      const Eigen::VectorXd q = RandomInLimits(robot, &rng);
      const Eigen::Isometry3d X_BT = robot.ToolPose(q);
      const std::vector<Eigen::VectorXd> solutions = robot.InverseKinematics(X_BT);
      solved += !solutions.empty();
      for (const Eigen::VectorXd& s : solutions) {
        ASSERT_EQ(s.size(), robot.dof());
        EXPECT_LT(PoseError(robot.ToolPose(s), X_BT), 1e-9) << name;
        EXPECT_TRUE((s.array() >= robot.lower().array() - 1e-12).all() &&
                    (s.array() <= robot.upper().array() + 1e-12).all())
            << name;
      }
    }
    // Every UR pose is solved; the Panda's q7 sweep misses a configuration
    // only when no sampled q7 reaches it (near the limits of the others).
    EXPECT_GE(solved, std::string(name) == "panda" ? 285 : 300) << name;
  }
}

TEST(RobotModel, ToolOffsetIsComposedOnTheTip) {
  const RobotModel flange = RobotModel::Load("ur5");
  const RobotModel tool =
      FromEditedYaml("ur5", "tcp_offset: {xyz_m: [0, 0, 0], rpy_rad: [0, 0, 0]}",
                     "tcp_offset: {xyz_m: [0, 0, 0.1], rpy_rad: [0, 0, 0.5]}");
  const Eigen::VectorXd q = (Eigen::VectorXd(6) << 0.1, -1.0, 1.2, -0.3, 0.7, 0.2).finished();
  Eigen::Isometry3d X_6T = Eigen::Isometry3d::Identity();
  X_6T.translation() = Eigen::Vector3d(0, 0, 0.1);
  X_6T.linear() = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_LT(PoseError(tool.ToolPose(q), flange.ToolPose(q) * X_6T), 1e-12);
  EXPECT_NEAR(tool.max_reach_m(), flange.max_reach_m() + 0.1, 1e-12);
  bool found = false;
  for (const Eigen::VectorXd& s : tool.InverseKinematics(tool.ToolPose(q))) {
    found = found || (s - q).cwiseAbs().maxCoeff() < 1e-9;
  }
  EXPECT_TRUE(found);
}

TEST(RobotModel, StretchedArmIsFreeFoldedArmsCollide) {
  const RobotModel ur5 = RobotModel::Load("ur5");
  Eigen::VectorXd zero = Eigen::VectorXd::Zero(6), upright(6), folded(6), wrist_on_base(6);
  upright << 0, -kPi / 2, 0, -kPi / 2, 0, 0;
  folded << 0, 0, 0.97 * kPi, 0, 0, 0;               // forearm back onto the upper arm
  wrist_on_base << 0, -kPi / 2, 0.9 * kPi, 0, 0, 0;  // forearm down along the base
  EXPECT_FALSE(ur5.InSelfCollision(zero));
  EXPECT_FALSE(ur5.InSelfCollision(upright));
  EXPECT_TRUE(ur5.InSelfCollision(folded));
  EXPECT_TRUE(ur5.InSelfCollision(wrist_on_base));
  // Checked pairs are never on the same or adjacent bodies, and the base and
  // upper arm (always touching at the shoulder) are allowed.
  EXPECT_GE(ur5.checked_pairs().size(), 10u);
  for (const auto& [i, j] : ur5.checked_pairs()) {
    EXPECT_FALSE(ur5.capsules()[i].name == "base" && ur5.capsules()[j].name == "upper_arm");
    EXPECT_NE(ur5.capsules()[i].link, ur5.capsules()[j].link);
  }
  const RobotModel panda = RobotModel::Load("panda");
  EXPECT_FALSE(panda.InSelfCollision(
      (Eigen::VectorXd(7) << 0, -0.785, 0, -2.356, 0, 1.571, 0.785).finished()));  // "ready"
}

TEST(RobotModel, FloorAndTablePlanesBlockTheLinks) {
  const RobotModel ur5 = RobotModel::Load("ur5");
  // The base is fixed: never checked against planes.
  for (const int c : ur5.plane_checked_capsules()) EXPECT_NE(ur5.capsules()[c].name, "base");
  // Reaching down to 5 cm under the mounting surface, 0.4 m out: IK solves
  // it, the floor forbids it.
  Eigen::Isometry3d low = Eigen::Isometry3d::Identity();
  low.linear() = Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()).toRotationMatrix();  // down
  low.translation() = Eigen::Vector3d(0.4, 0.1, -0.05);
  EXPECT_FALSE(ur5.InverseKinematics(low).empty());
  EXPECT_FALSE(ur5.CollisionFreeSolution(low).has_value());
  const RobotModel no_floor = FromEditedYaml("ur5", "floor_z_m: 0.0", "floor_z_m: null");
  EXPECT_FALSE(no_floor.floor().has_value());
  EXPECT_TRUE(no_floor.CollisionFreeSolution(low).has_value());
  // Above the floor, a table plane higher than the target blocks it.
  low.translation().z() = 0.2;
  ASSERT_TRUE(ur5.CollisionFreeSolution(low).has_value());
  const std::vector<Plane> table = {Plane(Eigen::Vector3d::UnitZ(), -0.3)};
  EXPECT_FALSE(ur5.CollisionFreeSolution(low, table).has_value());
  // A free solution is free: no self-collision, every checked link above.
  std::mt19937_64 rng(14);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Isometry3d X_BT = ur5.ToolPose(RandomInLimits(ur5, &rng));
    const std::optional<Eigen::VectorXd> q = ur5.CollisionFreeSolution(X_BT);
    if (!q) continue;
    EXPECT_FALSE(ur5.InSelfCollision(*q));
    EXPECT_FALSE(ur5.InPlaneCollision(*q, {}));
  }
}

TEST(RobotModel, KdlSolverWorksOnTheSameChain) {
  const RobotModel kdl = FromEditedYaml(
      "ur5",
      "  solver: ur  # closed form, all 8 solutions\n"
      "  dh: {d1: 0.089159, a2: -0.425, a3: -0.39225, d4: 0.10915, d5: 0.09465, d6: 0.0823}",
      "  solver: kdl\n  restarts: 20");
  EXPECT_EQ(kdl.ik_solver(), IkSolverKind::kKdl);
  std::mt19937_64 rng(15);
  int solved = 0;
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Isometry3d X_BT = kdl.ToolPose(RandomInLimits(kdl, &rng));
    const std::vector<Eigen::VectorXd> solutions = kdl.InverseKinematics(X_BT);
    solved += !solutions.empty();
    for (const Eigen::VectorXd& s : solutions) EXPECT_LT(PoseError(kdl.ToolPose(s), X_BT), 1e-6);
  }
  EXPECT_GE(solved, 95);
}

TEST(RobotModel, YamlErrorsNameTheKeyAndTheFix) {
  EXPECT_THAT(LoadError("ur5", "name: ur5", "name: ur5\ncolour: blue"),
              HasSubstr("unknown key 'colour'"));
  EXPECT_THAT(LoadError("ur5", "tip_link: flange", "tip_link: hand"), HasSubstr("hand"));
  EXPECT_THAT(LoadError("ur5", "solver: ur ", "solver: magic "),
              HasSubstr("'ik.solver' is 'magic'; use ur, panda or kdl"));
  // A closed form that does not match the URDF is refused.
  EXPECT_THAT(LoadError("ur5", "d1: 0.089159", "d1: 0.1"),
              HasSubstr("disagrees with the URDF chain"));
  EXPECT_THAT(LoadError("ur5", "link: forearm_link", "link: elbow_link"),
              HasSubstr("'collision.capsules[4].link' is 'elbow_link', not a link of the chain"));
  EXPECT_THAT(LoadError("ur5", "radius: 0.075", "radius: -1"),
              HasSubstr("'collision.capsules[0].radius' is -1"));
  EXPECT_THAT(LoadError("ur5", "  solver: ur ", "  q7_samples: 5\n  solver: ur "),
              HasSubstr("'ik.q7_samples' does not apply to solver ur"));
  EXPECT_THAT(LoadError("panda", "q7_samples: 36", "q7_samples: 1"),
              HasSubstr("'ik.q7_samples' is 1"));
  EXPECT_THAT(LoadError("panda",
                        "solver: panda  # closed form for a given q7 (He & Liu 2021), "
                        "q7 swept\n  q7_samples: 36",
                        "solver: kdl\n  restarts: 0"),
              HasSubstr("robot edited.yaml: 'ik.restarts' is 0; it must be a whole number in [1, "
                        "10000]."));
  try {
    RobotModel::Load("no-such-robot.yaml");
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("neither a bundled robot (ur5, ur5e, panda)"));
  }
}

// Each capsule pair costs up to 2,000 distance tests at load: a 10 kB YAML of
// a thousand aliased capsules (`- *base`) took 4 s to load (Release), so the
// count is capped.
TEST(RobotModel, RefusesMoreCapsulesThanTheCollisionMatrixAffords) {
  const std::string base =
      "{name: base, link: base_link, a: [0, 0, 0], b: [0, 0, 0.089159], radius: 0.075}\n";
  auto with_copies = [&](int copies) {
    std::string capsules = "    - &base " + base;
    for (int i = 0; i < copies; ++i) capsules += "    - *base\n";
    return capsules;
  };
  // The UR5's 8 capsules and 56 copies of one: 64, the most allowed.
  EXPECT_EQ(FromEditedYaml("ur5", "    - " + base, with_copies(56)).capsules().size(), 64u);
  EXPECT_THAT(LoadError("ur5", "    - " + base, with_copies(57)),
              HasSubstr("robot edited.yaml: 'collision.capsules' has 65 capsules; at most 64 are "
                        "allowed: merge some (a few per link are enough)."));
}

TEST(RobotModel, LoadsAYamlFileWithItsUrdfBesideIt) {
  const std::string dir = ::testing::TempDir();
  const auto [yaml, urdf] = RobotModel::BundledRobotFiles("ur5e");
  std::ofstream(dir + "/ur5e.urdf") << urdf;
  std::ofstream(dir + "/my_arm.yaml") << yaml;
  const RobotModel robot = RobotModel::Load(dir + "/my_arm.yaml");
  EXPECT_EQ(robot.name(), "ur5e");
  EXPECT_EQ(robot.dof(), 6);
  std::ofstream(dir + "/broken.yaml") << EditedYaml("ur5e", "urdf: ur5e.urdf", "urdf: gone.urdf");
  try {
    RobotModel::Load(dir + "/broken.yaml");
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("gone.urdf: cannot be opened"));
  }
}

// Soundness of a map built with collision checks: tool poses of random
// collision-free configurations point at voxels with RI > 0 — all but those
// on the boundary of the collision-free workspace, where the configuration
// reaches its own pose while every sampled pose around that voxel's centre
// is out of reach or in collision; each such voxel borders a reachable one.
void CheckSoundness(const RobotModel& robot, const ReachMapOptions& options, int samples,
                    double floor_share) {
  const ReachabilityMap map = ReachabilityMap::Build(robot.MapArm(true), options);
  EXPECT_TRUE(map.self_collision_checked());
  std::mt19937_64 rng(6);
  int landed = 0, total = 0;
  while (total < samples) {
    const Eigen::VectorXd q = RandomInLimits(robot, &rng);
    if (robot.InSelfCollision(q) || robot.InPlaneCollision(q, {})) continue;
    const Eigen::Isometry3d X = robot.ToolPose(q);
    const Eigen::Vector3d target = X.translation() + 0.5 * options.resolution_m * X.linear().col(2);
    if (target.cwiseAbs().maxCoeff() >= options.radius_m) continue;
    ++total;
    if (map.Reachability(target) > 0.0) {
      ++landed;
      continue;
    }
    EXPECT_GT(test::MaxReachabilityAround(map, target), 0.0) << target.transpose();
  }
  EXPECT_GE(landed, floor_share * total) << robot.name() << ": " << landed << " of " << total;
  std::printf("[ soundness ] %s: %d of %d collision-free configurations in RI > 0 voxels\n",
              robot.name().c_str(), landed, total);
  // Nothing beyond the reach bound is reachable.
  const int n = map.cells_per_axis();
  for (int k = 0; k < n; ++k) {
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector3d c = map.VoxelCenter(i, j, k);
        if ((c - robot.reach_center_B()).norm() > robot.max_reach_m() + options.resolution_m) {
          EXPECT_EQ(map.Reachability(c), 0.0) << c.transpose();
        }
      }
    }
  }
}

TEST(RobotModel, Ur5MapIsSoundWithCollisions) {
  CheckSoundness(RobotModel::Load("ur5"), ReachMapOptions(), 3000, 0.98);
}

TEST(RobotModel, PandaMapIsSoundWithCollisions) {
  ReachMapOptions coarse;  // coarse for CI; the benchmark builds the 0.08 m map
  coarse.resolution_m = 0.16;
  CheckSoundness(RobotModel::Load("panda"), coarse, 1000, 0.95);
}

}  // namespace
}  // namespace sqgrasp
