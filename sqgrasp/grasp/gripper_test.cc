#include "sqgrasp/grasp/gripper.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/testing/scratch_dir.h"

namespace sqgrasp {
namespace {

using ::testing::HasSubstr;

constexpr const char* kValidYaml = R"(name: test-hand
max_opening_m: 0.07
min_opening_m: 0.005
finger_depth_m: 0.045
finger_width_m: 0.018
finger_thickness_m: 0.01
palm_size_m: [0.06, 0.15, 0.05]
tcp_from_fingertip_m: 0.008
tcp_offset: {xyz_m: [0, 0, 0.12], rpy_rad: [0, 0, 1.5707963267948966]}
)";

std::string ErrorOf(const std::string& text) {
  try {
    ParseGripperYaml(text, "hand.yaml");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

TEST(GripperPreset, BuiltInGrippersAreValidWithTheirOpenings) {
  ASSERT_EQ(GripperPresetNames().size(), 3u);
  for (const std::string& name : GripperPresetNames()) {
    const GripperSpec g = GripperPreset(name);
    EXPECT_EQ(g.name, name);
    EXPECT_NO_THROW(g.Validate());
  }
  EXPECT_DOUBLE_EQ(GripperPreset("franka").max_opening_m, 0.08);
  EXPECT_NEAR(GripperPreset("franka").finger_depth_m, 0.05, 0.005);
  EXPECT_NEAR(GripperPreset("franka").X_FG.translation().z(), 0.1034, 1e-12);
  EXPECT_DOUBLE_EQ(GripperPreset("robotiq-2f85").max_opening_m, 0.085);
}

TEST(GripperPreset, UnknownNameListsTheKnownOnes) {
  try {
    GripperPreset("barrett");
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("barrett"));
    EXPECT_THAT(e.what(), HasSubstr("franka, robotiq-2f85, pr2"));
  }
}

TEST(ParseGripperYaml, ReadsEveryField) {
  const GripperSpec g = ParseGripperYaml(kValidYaml, "hand.yaml");
  EXPECT_EQ(g.name, "test-hand");
  EXPECT_DOUBLE_EQ(g.max_opening_m, 0.07);
  EXPECT_DOUBLE_EQ(g.min_opening_m, 0.005);
  EXPECT_DOUBLE_EQ(g.finger_depth_m, 0.045);
  EXPECT_DOUBLE_EQ(g.finger_width_m, 0.018);
  EXPECT_DOUBLE_EQ(g.finger_thickness_m, 0.01);
  EXPECT_TRUE(g.palm_size_m.isApprox(Eigen::Vector3d(0.06, 0.15, 0.05)));
  EXPECT_DOUBLE_EQ(g.tcp_from_fingertip_m, 0.008);
  EXPECT_NEAR(g.X_FG.translation().z(), 0.12, 1e-12);
  // Yaw of pi/2: the TCP's x axis is the flange's y.
  EXPECT_TRUE(
      (g.X_FG.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
}

TEST(ParseGripperYaml, BadDescriptionsNameTheKeyAndTheRule) {
  EXPECT_THAT(ErrorOf(Replace(kValidYaml, "finger_width_m", "finger_widht_m")),
              HasSubstr("unknown key 'finger_widht_m'"));
  EXPECT_THAT(ErrorOf(Replace(kValidYaml, "finger_depth_m: 0.045\n", "")),
              HasSubstr("missing key 'finger_depth_m'"));
  EXPECT_THAT(ErrorOf(Replace(kValidYaml, "0.07", "wide")), HasSubstr("'wide', not a number"));
  EXPECT_THAT(ErrorOf(Replace(kValidYaml, "0.07", "-0.07")), HasSubstr("max_opening_m is -0.07"));
  EXPECT_THAT(ErrorOf(Replace(kValidYaml, "min_opening_m: 0.005", "min_opening_m: 0.09")),
              HasSubstr("is not below max_opening_m"));
  EXPECT_THAT(ErrorOf(Replace(kValidYaml, "[0.06, 0.15, 0.05]", "[0.06, 0.15]")),
              HasSubstr("'palm_size_m' must be a list of 3 numbers"));
  EXPECT_THAT(
      ErrorOf(Replace(kValidYaml, "tcp_from_fingertip_m: 0.008", "tcp_from_fingertip_m: 0.05")),
      HasSubstr("between the fingertips and the palm"));
  EXPECT_THAT(ErrorOf("max_opening_m: [0.08"), HasSubstr("not valid YAML"));
  EXPECT_THAT(ErrorOf("- 1\n- 2\n"), HasSubstr("expected a map"));
  EXPECT_THAT(ErrorOf(Replace(kValidYaml, "rpy_rad", "rpy")), HasSubstr("tcp_offset.rpy"));
  EXPECT_THAT(ErrorOf(Replace(kValidYaml, "name: test-hand", "name: [1, 2]")),
              HasSubstr("'name' must be a single word"));
  EXPECT_THAT(ErrorOf(std::string(kValidYaml) + "finger_depth_m: 0.05\n"),
              HasSubstr("'finger_depth_m' appears twice"));
}

class LoadGripperTest : public test::ScratchDirTest {};

TEST_F(LoadGripperTest, ReadsPresetsAndFiles) {
  EXPECT_EQ(LoadGripper("pr2").name, "pr2");
  const std::string path = WriteText("hand.yaml", kValidYaml);
  EXPECT_DOUBLE_EQ(LoadGripper(path).max_opening_m, 0.07);
  try {
    LoadGripper(PathOf("missing.yaml"));
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("neither a built-in gripper"));
    EXPECT_THAT(e.what(), HasSubstr("missing.yaml"));
  }
}

TEST(GripperBodies, FingersFlankTheOpeningAndThePalmSitsBehind) {
  const GripperSpec g = GripperPreset("franka");
  const double opening = 0.05, sweep = 0.05;
  const auto bodies = GripperBodies(g, opening, sweep);
  for (int side : {kLeftFinger, kRightFinger}) {
    const GripperBox& f = bodies[side];
    // Inner face on the pad plane, tip at the fingertips, root swept back.
    EXPECT_NEAR(std::abs(f.center_G.y()) - f.half_extents_m.y(), 0.5 * opening, 1e-12);
    EXPECT_NEAR(f.center_G.z() + f.half_extents_m.z(), g.tcp_from_fingertip_m, 1e-12);
    EXPECT_NEAR(f.center_G.z() - f.half_extents_m.z(),
                g.tcp_from_fingertip_m - g.finger_depth_m - sweep, 1e-12);
  }
  EXPECT_GT(bodies[kLeftFinger].center_G.y(), 0.0);
  EXPECT_LT(bodies[kRightFinger].center_G.y(), 0.0);
  const GripperBox& palm = bodies[kPalm];
  EXPECT_NEAR(palm.center_G.z() + palm.half_extents_m.z(),
              g.tcp_from_fingertip_m - g.finger_depth_m, 1e-12);
  EXPECT_NEAR(2.0 * palm.half_extents_m.z(), g.palm_size_m.z() + sweep, 1e-12);
}

}  // namespace
}  // namespace sqgrasp
