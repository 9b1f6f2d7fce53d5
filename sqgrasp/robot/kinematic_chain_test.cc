#include "sqgrasp/robot/kinematic_chain.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sstream>
#include <string>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/robot/ur_kinematics.h"
#include "sqgrasp/testing/random_joints.h"

namespace sqgrasp {
namespace {

using ::testing::HasSubstr;

const std::string kRobots = SQGRASP_ROBOTS_DIR;

double PoseError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff();
}

Eigen::VectorXd RandomInLimits(const KinematicChain& chain, std::mt19937_64* rng) {
  return test::RandomInLimits(chain.lower(), chain.upper(), rng);
}

// The bundled UR URDFs reproduce the standard-DH forward kinematics of
// ur_kinematics.h: base_link is DH frame 0 and flange DH frame 6.
void CheckUrChain(const std::string& file, const UrParameters& ur, unsigned seed) {
  const KinematicChain chain =
      KinematicChain::LoadUrdf(kRobots + "/" + file, "base_link", "flange");
  ASSERT_EQ(chain.dof(), 6);
  EXPECT_EQ(chain.joint_names(),
            (std::vector<std::string>{"shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
                                      "wrist_1_joint", "wrist_2_joint", "wrist_3_joint"}));
  EXPECT_EQ(chain.link_names(), (std::vector<std::string>{
                                    "base_link", "shoulder_link", "upper_arm_link", "forearm_link",
                                    "wrist_1_link", "wrist_2_link", "wrist_3_link", "flange"}));
  for (int j = 0; j < 6; ++j) {
    EXPECT_EQ(chain.lower()[j], ur.lower[j]);
    EXPECT_EQ(chain.upper()[j], ur.upper[j]);
  }
  std::mt19937_64 rng(seed);
  std::vector<Eigen::Isometry3d> X_BL;
  double worst = 0.0;
  for (int trial = 0; trial < 1000; ++trial) {
    const Eigen::VectorXd q = RandomInLimits(chain, &rng);
    const JointVector6 q6 = q;
    worst = std::max(worst, PoseError(chain.TipPose(q), UrForwardKinematics(ur, q6)));
    // Link i (after joint i) is DH frame i − 1 turned by q_i about its z.
    chain.LinkPoses(q, &X_BL);
    const std::array<Eigen::Isometry3d, 7> X_Bi = UrFramePoses(ur, q6);
    for (int i = 1; i <= 6; ++i) {
      const Eigen::Isometry3d expected =
          X_Bi[i - 1] * Eigen::AngleAxisd(q[i - 1], Eigen::Vector3d::UnitZ());
      worst = std::max(worst, PoseError(X_BL[i], expected));
    }
    worst = std::max(worst, PoseError(X_BL[7], X_Bi[6]));
  }
  EXPECT_LT(worst, 1e-12);
}

TEST(KinematicChain, Ur5UrdfMatchesTheDhForwardKinematics) {
  CheckUrChain("ur5.urdf", Ur5Parameters(), 11);
}

TEST(KinematicChain, Ur5eUrdfMatchesTheDhForwardKinematics) {
  CheckUrChain("ur5e.urdf", Ur5eParameters(), 12);
}

// Craig's modified DH: frame i = frame i−1 · RotX(α) · TransX(a) · RotZ(q) · TransZ(d).
Eigen::Isometry3d ModifiedDh(double a, double d, double alpha, double q) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.rotate(Eigen::AngleAxisd(alpha, Eigen::Vector3d::UnitX()));
  X.translate(Eigen::Vector3d(a, 0.0, 0.0));
  X.rotate(Eigen::AngleAxisd(q, Eigen::Vector3d::UnitZ()));
  X.translate(Eigen::Vector3d(0.0, 0.0, d));
  return X;
}

std::vector<Eigen::Isometry3d> PandaFrames(const Eigen::VectorXd& q) {
  const double rows[7][3] = {{0, 0.333, 0},        {0, 0, -kPi / 2},           {0, 0.316, kPi / 2},
                             {0.0825, 0, kPi / 2}, {-0.0825, 0.384, -kPi / 2}, {0, 0, kPi / 2},
                             {0.088, 0, kPi / 2}};
  std::vector<Eigen::Isometry3d> X(9, Eigen::Isometry3d::Identity());
  for (int i = 0; i < 7; ++i)
    X[i + 1] = X[i] * ModifiedDh(rows[i][0], rows[i][1], rows[i][2], q[i]);
  X[8] = X[7] * ModifiedDh(0.0, 0.107, 0.0, 0.0);
  return X;
}

KinematicChain Panda() {
  return KinematicChain::LoadUrdf(kRobots + "/panda.urdf", "panda_link0", "panda_link8");
}

TEST(KinematicChain, PandaUrdfMatchesTheModifiedDhProduct) {
  const KinematicChain chain = Panda();
  ASSERT_EQ(chain.dof(), 7);
  ASSERT_EQ(chain.link_names().size(), 9u);
  EXPECT_EQ(chain.link_names()[8], "panda_link8");
  Eigen::VectorXd lower(7), upper(7);
  lower << -2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973;
  upper << 2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973;
  EXPECT_EQ(chain.lower(), lower);
  EXPECT_EQ(chain.upper(), upper);

  std::mt19937_64 rng(13);
  std::vector<Eigen::Isometry3d> X_BL;
  double worst = 0.0;
  for (int trial = 0; trial < 1000; ++trial) {
    const Eigen::VectorXd q = RandomInLimits(chain, &rng);
    const std::vector<Eigen::Isometry3d> expected = PandaFrames(q);
    worst = std::max(worst, PoseError(chain.TipPose(q), expected[8]));
    chain.LinkPoses(q, &X_BL);
    for (int i = 0; i < 9; ++i) worst = std::max(worst, PoseError(X_BL[i], expected[i]));
  }
  EXPECT_LT(worst, 1e-12);
}

TEST(KinematicChain, PandaFlangeAtZeroIsAboveTheBasePointingDown) {
  // d1 + d3 + d5 − d_flange = 0.333 + 0.316 + 0.384 − 0.107 (joint 7's z
  // points down at q = 0); x = a3 + a4 + a6 = 0.0825 − 0.0825 + 0.088.
  const Eigen::Isometry3d X = Panda().TipPose(Eigen::VectorXd::Zero(7));
  EXPECT_NEAR(X.translation().x(), 0.088, 1e-12);
  EXPECT_NEAR(X.translation().y(), 0.0, 1e-12);
  EXPECT_NEAR(X.translation().z(), 0.926, 1e-12);
  EXPECT_NEAR(X.linear().col(2).z(), -1.0, 1e-12);
}

TEST(KinematicChain, LinkPosesEndWithTheTipPoseAndDoNotReallocate) {
  const KinematicChain chain = Panda();
  std::mt19937_64 rng(14);
  std::vector<Eigen::Isometry3d> X_BL;
  chain.LinkPoses(RandomInLimits(chain, &rng), &X_BL);
  const Eigen::Isometry3d* data = X_BL.data();
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::VectorXd q = RandomInLimits(chain, &rng);
    chain.LinkPoses(q, &X_BL);
    EXPECT_EQ(X_BL.data(), data);
    EXPECT_EQ(X_BL.back().matrix(), chain.TipPose(q).matrix());
    EXPECT_EQ(X_BL.front().matrix(), Eigen::Matrix4d::Identity());
  }
  EXPECT_EQ(chain.LinkIndex("panda_link0"), 0);
  EXPECT_EQ(chain.LinkIndex("panda_link8"), 8);
  EXPECT_EQ(chain.LinkIndex("panda_hand"), -1);
}

TEST(KinematicChain, MaxReachBoundsTheTipDistance) {
  for (const char* file : {"ur5.urdf", "panda.urdf"}) {
    const bool ur = std::string(file) == "ur5.urdf";
    const KinematicChain chain = KinematicChain::LoadUrdf(
        kRobots + "/" + file, ur ? "base_link" : "panda_link0", ur ? "flange" : "panda_link8");
    std::mt19937_64 rng(15);
    double farthest = 0.0;
    for (int trial = 0; trial < 10000; ++trial) {
      const Eigen::Vector3d p = chain.TipPose(RandomInLimits(chain, &rng)).translation();
      farthest = std::max(farthest, (p - chain.ReachCenter()).norm());
    }
    EXPECT_LE(farthest, chain.MaxReach()) << file;
    // A bound, but not a loose one: these arms reach about 85 % of it.
    EXPECT_GT(farthest, 0.75 * chain.MaxReach()) << file;
  }
  const KinematicChain ur5 = KinematicChain::LoadUrdf(kRobots + "/ur5.urdf", "base_link", "flange");
  EXPECT_NEAR(ur5.MaxReach(), 0.089159 + 0.425 + 0.39225 + 0.10915 + 0.09465 + 0.0823, 1e-12);
  EXPECT_EQ(ur5.ReachCenter(), Eigen::Vector3d::Zero());
  EXPECT_NEAR(Panda().ReachCenter().z(), 0.333, 1e-15);
}

TEST(KinematicChain, TipPoseRejectsAWrongJointCount) {
  try {
    Panda().TipPose(Eigen::VectorXd::Zero(6));
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("TipPose(): q has 6 entries but the chain has 7 joints"));
  }
  std::vector<Eigen::Isometry3d> X_BL;
  EXPECT_THROW(Panda().LinkPoses(Eigen::VectorXd::Zero(8), &X_BL), std::invalid_argument);
}

// A two-link test robot: a -(j1)-> b -(fixed)-> c -(j2)-> d, j1 described by
// `joint1` (its <joint> element's inside and type).
std::string TestRobot(const std::string& type1, const std::string& joint1) {
  return "<robot name='test'><link name='a'/><link name='b'/><link name='c'/><link name='d'/>"
         "<joint name='j1' type='" +
         type1 + "'><parent link='a'/><child link='b'/>" + joint1 +
         "</joint>"
         "<joint name='f' type='fixed'><parent link='b'/><child link='c'/>"
         "<origin xyz='0 0 0.5' rpy='0.3 0 0'/></joint>"
         "<joint name='j2' type='prismatic'><parent link='c'/><child link='d'/>"
         "<axis xyz='0 -1 0'/><limit lower='-0.1' upper='0.2' effort='1' velocity='1'/>"
         "</joint></robot>";
}

std::string ErrorOf(const std::string& xml, const std::string& base = "a",
                    const std::string& tip = "d") {
  try {
    KinematicChain::FromUrdf(xml, "test.urdf", base, tip);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no exception";
}

const char kLimits[] = "<limit lower='-1' upper='1' effort='1' velocity='1'/>";

TEST(KinematicChain, ReadsRevoluteContinuousPrismaticAndFixedJoints) {
  const KinematicChain chain = KinematicChain::FromUrdf(
      TestRobot("continuous", "<origin xyz='1 0 0'/><axis xyz='0 2 0'/>"), "test.urdf", "a", "d");
  ASSERT_EQ(chain.dof(), 2);
  EXPECT_EQ(chain.joints()[0].type, JointType::kContinuous);
  EXPECT_EQ(chain.joints()[1].type, JointType::kPrismatic);
  EXPECT_EQ(chain.lower()[0], -kPi);
  EXPECT_EQ(chain.upper()[0], kPi);
  EXPECT_EQ(chain.joints()[0].axis_J, Eigen::Vector3d::UnitY());  // normalised
  EXPECT_EQ(chain.link_names(), (std::vector<std::string>{"a", "b", "c", "d"}));
  // The fixed joint is folded into the prismatic joint's origin.
  EXPECT_NEAR(chain.joints()[1].X_PJ.translation().z(), 0.5, 1e-15);

  // Independent product: Trans(1,0,0) RotY(q1) Trans(0,0,0.5) RotX(0.3) Trans(−q2 ŷ).
  const double q1 = 0.7, q2 = 0.15;
  Eigen::Isometry3d expected = Eigen::Isometry3d::Identity();
  expected.translate(Eigen::Vector3d(1, 0, 0));
  expected.rotate(Eigen::AngleAxisd(q1, Eigen::Vector3d::UnitY()));
  expected.translate(Eigen::Vector3d(0, 0, 0.5));
  expected.rotate(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()));
  expected.translate(Eigen::Vector3d(0, -q2, 0));
  Eigen::VectorXd q(2);
  q << q1, q2;
  EXPECT_LT(PoseError(chain.TipPose(q), expected), 1e-14);
  EXPECT_NEAR(chain.MaxReach(), 0.5 + 0.2, 1e-15);
}

TEST(KinematicChain, ObliqueAxesMatchAnIndependentProduct) {
  // Each joint: Trans(xyz) · Rz(yaw) Ry(pitch) Rx(roll) · Rot(axis, q), URDF's
  // definition, against the chain's re-oriented fast product.
  struct Row {
    Eigen::Vector3d xyz, rpy, axis;
  };
  const Row rows[3] = {{{0.1, 0.0, 0.2}, {0.1, 0.2, 0.3}, {1.0, 1.0, 1.0}},
                       {{0.25, 0.0, 0.05}, {-0.4, 0.0, 0.2}, {0.0, 0.6, -0.8}},
                       {{0.0, 0.1, 0.0}, {1.0, -0.5, 0.0}, {0.0, -1.0, 1.0}}};
  std::string xml =
      "<robot name='oblique'><link name='l0'/><link name='l1'/><link name='l2'/>"
      "<link name='l3'/>";
  for (int i = 0; i < 3; ++i) {
    std::ostringstream joint;
    joint << "<joint name='j" << i + 1 << "' type='revolute'><parent link='l" << i
          << "'/><child link='l" << i + 1 << "'/><origin xyz='" << rows[i].xyz.transpose()
          << "' rpy='" << rows[i].rpy.transpose() << "'/><axis xyz='" << rows[i].axis.transpose()
          << "'/>" << kLimits << "</joint>";
    xml += joint.str();
  }
  xml += "</robot>";
  const KinematicChain chain = KinematicChain::FromUrdf(xml, "<string>", "l0", "l3");
  std::mt19937_64 rng(16);
  double worst = 0.0;
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::VectorXd q = RandomInLimits(chain, &rng);
    Eigen::Isometry3d expected = Eigen::Isometry3d::Identity();
    for (int i = 0; i < 3; ++i) {
      expected.translate(rows[i].xyz);
      expected.rotate(Eigen::AngleAxisd(rows[i].rpy.z(), Eigen::Vector3d::UnitZ()) *
                      Eigen::AngleAxisd(rows[i].rpy.y(), Eigen::Vector3d::UnitY()) *
                      Eigen::AngleAxisd(rows[i].rpy.x(), Eigen::Vector3d::UnitX()));
      expected.rotate(Eigen::AngleAxisd(q[i], rows[i].axis.normalized()));
    }
    worst = std::max(worst, PoseError(chain.TipPose(q), expected));
  }
  EXPECT_LT(worst, 1e-14);
}

TEST(KinematicChain, RejectsMalformedXml) {
  EXPECT_THAT(ErrorOf("<robot name='x'><link name='a'></robot>"),
              HasSubstr("KinematicChain::FromUrdf(): test.urdf: not well-formed XML ("));
  EXPECT_THAT(ErrorOf(""), HasSubstr("test.urdf: not well-formed XML"));
  EXPECT_THAT(ErrorOf("<model/>"), HasSubstr("no <robot> element; is this a URDF file?"));
}

TEST(KinematicChain, RejectsADescriptionUrdfdomRefuses) {
  // A joint naming a missing child link.
  EXPECT_THAT(ErrorOf("<robot name='x'><link name='a'/><joint name='j' type='fixed'>"
                      "<parent link='a'/><child link='zz'/></joint></robot>"),
              HasSubstr("test.urdf: urdfdom rejected the robot description"));
}

// Fuzzing (fuzz/robot_yaml_fuzzer.cc) found a UR5 URDF whose wrist_2_joint
// had wrist_2_link as parent and child: urdfdom accepts such a loop, and the
// walk from the tip up to the base never ended (memory grew without bound).
TEST(KinematicChain, RejectsJointsThatAreNotATree) {
  const std::string links = "<robot name='x'><link name='a'/><link name='b'/><link name='c'/>";
  const std::string a_b =
      "<joint name='ab' type='fixed'><parent link='a'/><child link='b'/></joint>";
  auto revolute = [](const std::string& name, const std::string& parent, const std::string& child) {
    return "<joint name='" + name + "' type='revolute'><parent link='" + parent +
           "'/><child link='" + child + "'/>" + kLimits + "</joint>";
  };
  EXPECT_THAT(ErrorOf(links + a_b + revolute("cc", "c", "c") + "</robot>", "a", "c"),
              HasSubstr("test.urdf: link 'c' is its own ancestor (through joint 'cc'); a URDF "
                        "is a tree: fix the joints' <parent> and <child> links."));
  EXPECT_THAT(
      ErrorOf(links + revolute("bc", "b", "c") + revolute("cb", "c", "b") + "</robot>", "a", "c"),
      HasSubstr("is its own ancestor (through joint 'c"));
  EXPECT_THAT(
      ErrorOf(links + revolute("ab", "a", "b") + revolute("cb", "c", "b") + "</robot>", "a", "b"),
      HasSubstr("test.urdf: link 'b' is the child of joints 'ab' and 'cb'; a URDF is a tree: "
                "give each link at most one parent joint."));
}

TEST(KinematicChain, RejectsMissingLinks) {
  const std::string xml = TestRobot("revolute", kLimits);
  EXPECT_THAT(ErrorOf(xml, "a", "hand"),
              HasSubstr("test.urdf: no link 'hand' in robot 'test'; its links are: a, b, c, d."));
  EXPECT_THAT(ErrorOf(xml, "world", "d"), HasSubstr("no link 'world'"));
}

TEST(KinematicChain, RejectsATipThatIsNotBelowTheBase) {
  EXPECT_THAT(ErrorOf(TestRobot("revolute", kLimits), "d", "a"),
              HasSubstr("test.urdf: link 'a' is not below link 'd' (the root is 'a'); pick a tip "
                        "in the base's subtree, or swap them."));
  EXPECT_THAT(ErrorOf(TestRobot("revolute", kLimits), "b", "b"),
              HasSubstr("base and tip are both 'b'; a chain needs at least one moving joint"));
  EXPECT_THAT(ErrorOf(TestRobot("revolute", kLimits), "b", "c"),
              HasSubstr("the chain b -> c has only fixed joints"));
}

TEST(KinematicChain, RejectsUnsupportedJointTypes) {
  EXPECT_THAT(ErrorOf(TestRobot("floating", "")),
              HasSubstr("test.urdf: joint 'j1' (on the chain a -> d) is floating; only revolute, "
                        "continuous, prismatic and fixed joints are supported."));
  EXPECT_THAT(ErrorOf(TestRobot("planar", "")),
              HasSubstr("joint 'j1' (on the chain a -> d) is planar"));
  EXPECT_THAT(ErrorOf(TestRobot("revolute", std::string(kLimits) + "<mimic joint='j2'/>")),
              HasSubstr("joint 'j1' (on the chain a -> d) mimics 'j2'; mimic joints are not "
                        "supported"));
}

TEST(KinematicChain, RejectsARevoluteJointWithoutLimits) {
  EXPECT_THAT(ErrorOf(TestRobot("revolute", "<axis xyz='0 0 1'/>")),
              HasSubstr("test.urdf: joint 'j1' is revolute but has no <limit>; add <limit "
                        "lower=\"...\" upper=\"...\" effort=\"...\" velocity=\"...\"/> or make it "
                        "continuous."));
}

TEST(KinematicChain, RejectsLowerAboveUpper) {
  EXPECT_THAT(
      ErrorOf(TestRobot("revolute", "<limit lower='1' upper='-1' effort='1' velocity='1'/>")),
      HasSubstr("test.urdf: joint 'j1' (on the chain a -> d) has lower limit 1 and upper "
                "limit -1; both must be finite and lower <= upper; fix the <limit>."));
}

TEST(KinematicChain, RejectsAZeroAxis) {
  EXPECT_THAT(ErrorOf(TestRobot("continuous", "<axis xyz='0 0 0'/>")),
              HasSubstr("joint 'j1' (on the chain a -> d) has axis (0 0 0), not a direction"));
}

TEST(KinematicChain, LoadUrdfNamesAMissingFile) {
  try {
    KinematicChain::LoadUrdf("/nonexistent/robot.urdf", "a", "b");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "KinematicChain::LoadUrdf(): cannot read '/nonexistent/robot.urdf'; check the "
                 "path.");
  }
}

}  // namespace
}  // namespace sqgrasp
