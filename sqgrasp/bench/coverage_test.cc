#include "sqgrasp/bench/coverage.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/testing/scratch_dir.h"

namespace sqgrasp::bench {
namespace {

const Plane kTable(Eigen::Vector3d::UnitZ(), 0.0);

TEST(NarrowestHorizontalWidth, IsTheNarrowerSideOfAnUprightBoxWhateverItsHeading) {
  for (const double yaw_deg : {0.0, 30.0, 77.0}) {
    Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
    X_WO.linear() =
        Eigen::AngleAxisd(DegreesToRadians(yaw_deg), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    X_WO.translation() = Eigen::Vector3d(0.2, -0.1, 0.05);
    // Nearly a box (exponents 0.1): 6 x 10 x 10 cm.
    const Superquadric box(Eigen::Vector3d(0.03, 0.05, 0.05), 0.1, 0.1, X_WO);
    EXPECT_NEAR(NarrowestHorizontalWidth(box, kTable), 0.06, 5e-4) << yaw_deg;
  }
}

TEST(NarrowestHorizontalWidth, SeesALyingCylinderFromAbove) {
  // A cylinder (e2 = 1 round section in x-y of O, e1 = 0.1 flat ends) of
  // radius 2 cm and half-length 8 cm lying along the world's x axis: 4 cm
  // across from above, 16 cm along.
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  X_WO.linear() = Eigen::AngleAxisd(kHalfPi, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Superquadric cylinder(Eigen::Vector3d(0.02, 0.02, 0.08), 0.1, 1.0, X_WO);
  EXPECT_NEAR(NarrowestHorizontalWidth(cylinder, kTable), 0.04, 5e-4);
}

class CoverageTest : public test::ScratchDirTest {};

TEST_F(CoverageTest, ScoresTheScansAndExplainsEveryObjectWithoutAGrasp) {
  const std::string scans = std::string(SQGRASP_SHARED_DATA_DIR) + "/scans";
  if (!std::filesystem::is_directory(scans)) GTEST_SKIP() << "no shared data at " << scans;
  CoverageArgs args;
  args.dir = scans;
  args.output = PathOf("coverage.json");
  args.repeats = 1;
  ASSERT_EQ(RunCoverage(args), 0);
  std::ifstream in(args.output);
  const nlohmann::json doc = nlohmann::json::parse(in);
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(scans)) {
    files += entry.path().extension() == ".pcd" || entry.path().extension() == ".ply";
  }
  EXPECT_EQ(doc.at("scenes").get<int>(), files);
  int objects = 0, hand_sized = 0, covered = 0;
  for (const auto& scene : doc.at("per_scene")) {
    for (const auto& object : scene.at("objects")) {
      ++objects;
      const bool hand = object.at("hand_sized").get<bool>();
      hand_sized += hand;
      covered += hand && object.at("num_grasps").get<int>() > 0;
      if (hand) {
        const double width = object.at("narrowest_width_m").get<double>();
        EXPECT_GE(width, 0.015);
        EXPECT_LE(width, 0.075);
        EXPECT_GE(object.at("num_points").get<int>(), 500);
      }
      if (object.at("num_grasps").get<int>() == 0) {
        EXPECT_TRUE(object.contains("rejected"));
        EXPECT_TRUE(object.contains("last_stage"));
      }
    }
  }
  EXPECT_GT(hand_sized, 0);
  EXPECT_EQ(doc.at("objects").get<int>(), objects);
  EXPECT_EQ(doc.at("hand_sized").get<int>(), hand_sized);
  EXPECT_EQ(doc.at("hand_sized_with_grasp").get<int>(), covered);
  EXPECT_LE(doc.at("plan_ms").at("median").get<double>(),
            doc.at("plan_ms").at("p90").get<double>());
  EXPECT_LE(doc.at("plan_ms").at("p90").get<double>(), doc.at("plan_ms").at("max").get<double>());
}

TEST_F(CoverageTest, RefusesAMissingOrEmptyDirectory) {
  CoverageArgs args;
  args.dir = PathOf("missing");
  EXPECT_EQ(RunCoverage(args), 2);
  args.dir = dir_.string();
  EXPECT_EQ(RunCoverage(args), 2);
  args.repeats = 0;
  EXPECT_EQ(RunCoverage(args), 2);
  // The label clouds sqgrasp-sim --views-dir writes beside its views are not
  // scenes: a directory of them alone holds none.
  std::ofstream(PathOf("round_0_view_0_labels.pcd")) << "not a scene\n";
  args.repeats = 1;
  testing::internal::CaptureStderr();
  EXPECT_EQ(RunCoverage(args), 2);
  EXPECT_THAT(testing::internal::GetCapturedStderr(),
              testing::HasSubstr("holds no .pcd or .ply scene"));
}

TEST_F(CoverageTest, RefusesABadSetBeforeReadingAnyScene) {
  // A scene the planner would read, so that only the option can fail.
  std::ofstream(PathOf("one.pcd")) << "not a cloud\n";
  for (const auto& [key, value] : std::vector<std::pair<std::string, std::string>>{
           {"bogus", "1"},                // unknown option
           {"extra_heights", "abc"},      // not a number
           {"extra_heights", "2.5"},      // not whole
           {"sampled_headings", "1e12"},  // would overflow an int
           {"extra_heights", "-1"},       // out of the planner's range
           {"grasp_budget_ms", "-5"}}) {
    CoverageArgs args;
    args.dir = dir_.string();
    args.output = PathOf("out.json");
    args.set = {{key, value}};
    ::testing::internal::CaptureStderr();
    EXPECT_EQ(RunCoverage(args), 2) << key << "=" << value;
    const std::string err = ::testing::internal::GetCapturedStderr();
    // Refused for the option (the unreadable scene would fail later, differently).
    EXPECT_NE(err.find("--set"), std::string::npos) << key << "=" << value << ": " << err;
    EXPECT_NE(err.find(key), std::string::npos) << err;
    EXPECT_FALSE(std::filesystem::exists(args.output)) << key << "=" << value;
  }
}

}  // namespace
}  // namespace sqgrasp::bench
