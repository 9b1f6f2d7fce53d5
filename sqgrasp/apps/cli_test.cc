// Runs the built `sqgrasp` binary (SQGRASP_CLI) in a scratch directory and
// checks the command-line contract of DESIGN.md §2: exit codes, one-line
// errors, no output file after a failure, JSON-only stdout, the sqgrasp/1
// document.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/grasp/gripper.h"
#include "sqgrasp/perception/cloud_io.h"
#include "sqgrasp/robot/robot_model.h"
#include "sqgrasp/synthetic/depth_camera.h"
#include "sqgrasp/synthetic/view.h"
#include "sqgrasp/testing/png_writer.h"
#include "sqgrasp/testing/read_file.h"

namespace sqgrasp {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using Json = nlohmann::json;
using test::ReadFile;

struct CliRun {
  int exit_code = -1;
  std::string out;
  std::string err;
};

std::string Quote(const std::string& arg) {
  std::string quoted = "'";
  for (const char c : arg) {
    if (c == '\'') {
      quoted += "'\\''";
    } else {
      quoted += c;
    }
  }
  return quoted + "'";
}

// One object resting on a tilted table, seen by a camera at the origin: the
// front-facing half of an ellipsoid (exact visibility for a convex shape above
// the table), in camera coordinates.
struct ObjectView {
  std::vector<Eigen::Vector3d> points;
  Eigen::Vector3d table_normal;
  double table_offset = 0.0;
  Eigen::Vector3d center;
};

ObjectView EllipsoidOnTable() {
  ObjectView view;
  view.table_normal = Eigen::Vector3d(0.0, -0.7, -0.71).normalized();
  const Eigen::Vector3d contact(0.02, 0.1, 0.7);
  view.table_offset = -view.table_normal.dot(contact);
  const Eigen::Vector3d semi_axes(0.03, 0.04, 0.05);
  view.center = contact + semi_axes.z() * view.table_normal;

  Eigen::Matrix3d R_CO;
  R_CO.col(2) = view.table_normal;
  R_CO.col(0) = view.table_normal.cross(Eigen::Vector3d::UnitX()).normalized();
  R_CO.col(1) = R_CO.col(2).cross(R_CO.col(0));

  constexpr int kLatitudes = 40;
  constexpr int kLongitudes = 80;
  for (int i = 0; i < kLatitudes; ++i) {
    const double eta = -kPi / 2 + kPi * (i + 0.5) / kLatitudes;
    for (int j = 0; j < kLongitudes; ++j) {
      const double omega = -kPi + 2 * kPi * (j + 0.5) / kLongitudes;
      const Eigen::Vector3d unit(std::cos(eta) * std::cos(omega), std::cos(eta) * std::sin(omega),
                                 std::sin(eta));
      const Eigen::Vector3d p_C = view.center + R_CO * unit.cwiseProduct(semi_axes);
      const Eigen::Vector3d n_C = R_CO * unit.cwiseQuotient(semi_axes);
      if (n_C.dot(-p_C) > 0.0) view.points.push_back(p_C);
    }
  }
  return view;
}

class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("sqgrasp_cli_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Runs `sqgrasp ARGS...` with dir_ as the working directory.
  CliRun Run(const std::vector<std::string>& args) const {
    std::string command = "cd " + Quote(dir_.string()) + " && " + Quote(SQGRASP_CLI);
    for (const std::string& arg : args) command += " " + Quote(arg);
    const fs::path out = dir_.parent_path() / (dir_.filename().string() + ".stdout");
    const fs::path err = dir_.parent_path() / (dir_.filename().string() + ".stderr");
    command += " >" + Quote(out.string()) + " 2>" + Quote(err.string()) + " </dev/null";
    const int status = std::system(command.c_str());
    CliRun run;
    run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    run.out = ReadFile(out);
    run.err = ReadFile(err);
    fs::remove(out);
    fs::remove(err);
    return run;
  }

  // An ascii PCD of the points; non-finite coordinates are written as nan.
  std::string WritePcd(const std::string& name, const std::vector<Eigen::Vector3d>& points) const {
    std::ofstream out(dir_ / name);
    out << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
        << "WIDTH " << points.size() << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
        << "POINTS " << points.size() << "\nDATA ascii\n"
        << std::setprecision(9);
    for (const Eigen::Vector3d& p : points) {
      for (int k = 0; k < 3; ++k) {
        out << (k ? " " : "");
        if (std::isfinite(p[k])) {
          out << p[k];
        } else {
          out << "nan";
        }
      }
      out << "\n";
    }
    return name;
  }

  std::set<std::string> Entries() const {
    std::set<std::string> names;
    for (const auto& entry : fs::directory_iterator(dir_)) {
      names.insert(entry.path().filename().string());
    }
    return names;
  }

  // Expects exit code 2, one line on stderr naming `problem`, nothing on
  // stdout and no new file (neither the output nor a temporary).
  void ExpectUsageError(const std::vector<std::string>& args, const std::string& problem) const {
    const std::set<std::string> before = Entries();
    const CliRun run = Run(args);
    EXPECT_EQ(run.exit_code, 2) << run.err;
    EXPECT_THAT(run.err, HasSubstr(problem));
    EXPECT_THAT(run.err, ::testing::StartsWith("sqgrasp"));
    EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
    EXPECT_EQ(run.out, "");
    EXPECT_EQ(Entries(), before);
  }

  std::vector<std::string> TableArgs(const ObjectView& view) const {
    std::vector<std::string> args = {"--table"};
    for (const double v :
         {view.table_normal.x(), view.table_normal.y(), view.table_normal.z(), view.table_offset}) {
      std::ostringstream number;
      number << std::setprecision(12) << v;
      args.push_back(number.str());
    }
    return args;
  }

  fs::path dir_;
};

// Checks the sqgrasp/1 document of a one-object run.
void ExpectSqgraspDocument(const Json& doc, int num_points, bool has_table) {
  EXPECT_EQ(doc.at("schema"), "sqgrasp/1");
  EXPECT_EQ(doc.at("frame"), "camera");
  EXPECT_EQ(doc.contains("table"), has_table);
  if (has_table) {
    const Json& table = doc.at("table");
    ASSERT_EQ(table.at("normal").size(), 3u);
    EXPECT_NEAR(std::hypot(table["normal"][0].get<double>(), table["normal"][1].get<double>(),
                           table["normal"][2].get<double>()),
                1.0, 1e-9);
    EXPECT_TRUE(table.at("offset_m").is_number());
    EXPECT_TRUE(table.at("hull_m").is_array());
  }
  ASSERT_EQ(doc.at("objects").size(), 1u);
  const Json& object = doc["objects"][0];
  EXPECT_EQ(object.at("id"), 1);
  EXPECT_EQ(object.at("num_points"), num_points);
  const Json& sq = object.at("superquadric");
  ASSERT_EQ(sq.at("semi_axes_m").size(), 3u);
  for (const Json& a : sq["semi_axes_m"]) {
    EXPECT_GT(a.get<double>(), 0.0);
    EXPECT_LT(a.get<double>(), 1.0);
  }
  ASSERT_EQ(sq.at("exponents").size(), 2u);
  for (const Json& e : sq["exponents"]) {
    EXPECT_GE(e.get<double>(), 0.1);
    EXPECT_LE(e.get<double>(), 2.0);
  }
  ASSERT_EQ(sq.at("position_m").size(), 3u);
  ASSERT_EQ(sq.at("orientation_wxyz").size(), 4u);
  double q_norm2 = 0.0;
  for (const Json& q : sq["orientation_wxyz"]) q_norm2 += q.get<double>() * q.get<double>();
  EXPECT_NEAR(q_norm2, 1.0, 1e-9);
  EXPECT_GE(sq["orientation_wxyz"][0].get<double>(), 0.0);
  const Json& fit = object.at("fit");
  EXPECT_GE(fit.at("rms_radial_m").get<double>(), 0.0);
  EXPECT_GE(fit.at("iterations").get<int>(), 0);
  EXPECT_GE(fit.at("time_ms").get<double>(), 0.0);
  EXPECT_TRUE(fit.at("termination").is_string());
  EXPECT_TRUE(fit.at("message").is_string());
  EXPECT_TRUE(fit.at("final_cost").is_number());
  EXPECT_TRUE(doc.at("grasps").is_array());
  EXPECT_TRUE(doc["grasps"].empty());
  for (const char* stage : {"perception", "fitting", "grasps", "total"}) {
    EXPECT_GE(doc.at("timing_ms").at(stage).get<double>(), 0.0) << stage;
  }
}

TEST_F(CliTest, MissingFileExitsTwoWithoutOutput) {
  ExpectUsageError({"fit", "no_such.pcd", "--object-only", "-o", "out.json"}, "no_such.pcd");
}

TEST_F(CliTest, GarbageFileExitsTwo) {
  std::ofstream(dir_ / "garbage.pcd") << "this is not a point cloud\n\x01\x02\n";
  // PCL prints its own diagnostics first; the last line is ours.
  const CliRun run = Run({"fit", "garbage.pcd", "--object-only", "-o", "out.json"});
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_THAT(run.err, HasSubstr("sqgrasp fit: ReadPointCloud(): 'garbage.pcd'"));
  EXPECT_EQ(run.out, "");
  EXPECT_FALSE(fs::exists(dir_ / "out.json"));
  EXPECT_EQ(Entries(), std::set<std::string>{"garbage.pcd"});
}

TEST_F(CliTest, ThreePointCloudExitsTwo) {
  const std::string input =
      WritePcd("three.pcd", {{0.0, 0.0, 0.5}, {0.01, 0.0, 0.5}, {0.0, 0.01, 0.51}});
  ExpectUsageError({"fit", input, "--object-only", "-o", "out.json"}, "3");
}

TEST_F(CliTest, CollinearCloudExitsTwo) {
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i < 50; ++i) line.emplace_back(0.001 * i, 0.002 * i, 0.5 + 0.001 * i);
  ExpectUsageError({"fit", WritePcd("line.pcd", line), "--object-only", "-o", "out.json"},
                   "collinear");
}

TEST_F(CliTest, ScenesOfTooFewOrCollinearPointsExitTwo) {
  // segment, fit SCENE and plan refuse what fit --object-only refuses.
  const std::string three =
      WritePcd("three.pcd", {{0.0, 0.0, 0.5}, {0.01, 0.0, 0.5}, {0.0, 0.01, 0.51}});
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i < 50; ++i) line.emplace_back(0.001 * i, 0.002 * i, 0.5 + 0.001 * i);
  const std::string collinear = WritePcd("line.pcd", line);
  for (const std::string command : {"segment", "fit", "plan"}) {
    SCOPED_TRACE(command);
    ExpectUsageError({command, three, "-o", "out.json"},
                     "'" + three + "' has 3 finite points, a scene needs at least 10");
    ExpectUsageError({command, collinear, "-o", "out.json"}, "50 points on a line");
  }
}

TEST_F(CliTest, NanOnlyCloudExitsTwo) {
  const double nan = std::nan("");
  const std::vector<Eigen::Vector3d> points(20, Eigen::Vector3d(nan, nan, nan));
  ExpectUsageError({"fit", WritePcd("nan.pcd", points), "--object-only", "-o", "out.json"},
                   "nan.pcd");
}

TEST_F(CliTest, ZeroTableNormalExitsTwo) {
  const std::string input = WritePcd("object.pcd", EllipsoidOnTable().points);
  ExpectUsageError(
      {"fit", input, "--object-only", "--table", "0", "0", "0", "-0.5", "-o", "out.json"},
      "--table");
}

TEST_F(CliTest, UnknownMirrorValueExitsTwo) {
  const std::string input = WritePcd("object.pcd", EllipsoidOnTable().points);
  ExpectUsageError({"fit", input, "--object-only", "--mirror", "sideways", "-o", "out.json"},
                   "--mirror must be none, bbox or estimated, got 'sideways'");
}

TEST_F(CliTest, UnknownModeAndResidualExitTwo) {
  const std::string input = WritePcd("object.pcd", EllipsoidOnTable().points);
  ExpectUsageError({"fit", input, "--object-only", "--mode", "fast"}, "--mode");
  ExpectUsageError({"fit", input, "--object-only", "--residual", "l1"}, "--residual");
}

TEST_F(CliTest, WrongNumberOfTableValuesExitsTwo) {
  const std::string input = WritePcd("object.pcd", EllipsoidOnTable().points);
  ExpectUsageError({"fit", input, "--object-only", "-o", "out.json", "--table", "0", "0", "1"},
                   "--table");
}

TEST_F(CliTest, SceneFitRejectsTableOption) {
  const std::string input = WritePcd("object.pcd", EllipsoidOnTable().points);
  ExpectUsageError({"fit", input, "--table", "0", "0", "1", "0", "-o", "out.json"},
                   "--object-only");
}

TEST_F(CliTest, ObjectOnlyRejectsSceneOptions) {
  const std::string input = WritePcd("object.pcd", EllipsoidOnTable().points);
  ExpectUsageError({"fit", input, "--object-only", "--crop", "-1", "-1", "0", "1", "1", "2"},
                   "drop --object-only");
  ExpectUsageError({"fit", input, "--object-only", "--segmentation", "euclidean"},
                   "drop --object-only");
  ExpectUsageError({"fit", input, "--object-only", "--min-object-points", "500"},
                   "drop --object-only");
}

TEST_F(CliTest, SegmentRejectsBadModeAndCrop) {
  const std::string input = WritePcd("object.pcd", EllipsoidOnTable().points);
  ExpectUsageError({"segment", input, "--mode", "lccp", "-o", "out.json"}, "lccp");
  ExpectUsageError({"segment", input, "--crop", "1", "1", "1", "0", "0", "0", "-o", "out.json"},
                   "--crop");
  ExpectUsageError({"segment", input, "--crop", "1", "2", "-o", "out.json"}, "--crop");
  ExpectUsageError({"segment", "absent.pcd", "-o", "out.json"}, "absent.pcd");
  ExpectUsageError({"segment", "depth.png", "-o", "out.json"}, "intrinsics");
}

// A real Kinect scene: one mug on a table (../shared/data/scans/table_mug.pcd).
std::string TableMugScan() { return std::string(SQGRASP_SHARED_DATA_DIR) + "/scans/table_mug.pcd"; }

TEST_F(CliTest, SegmentWritesJsonAndLabelledCloud) {
  const std::string scan = TableMugScan();
  if (!fs::exists(scan)) GTEST_SKIP() << "shared data not found: " << scan;
  // Negative crop corners parse as values; the box holds the whole scene.
  const CliRun run = Run({"segment", scan, "--crop", "-2", "-2", "-0", "2", "2", "3", "--mode",
                          "euclidean", "--labels-out", "labels.pcd", "-o", "out.json"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(run.out, "");
  EXPECT_EQ(Entries(), (std::set<std::string>{"labels.pcd", "out.json"}));
  const Json doc = Json::parse(ReadFile(dir_ / "out.json"));
  EXPECT_EQ(doc.at("mode"), "euclidean");
  ASSERT_TRUE(doc.at("table").is_object());
  EXPECT_GE(doc["table"]["hull_m"].size(), 3u);
  EXPECT_LT(doc["table"]["normal"][1].get<double>(), -0.5);  // up is -y in the camera frame
  ASSERT_EQ(doc.at("objects").size(), 1u);
  EXPECT_EQ(doc["objects"][0]["id"], 2);
  EXPECT_GT(doc["objects"][0]["num_points"].get<int>(), 10000);
  // The labels file is the input again, point for point, with labels that
  // agree with the JSON: the table's and the object's point counts.
  const PointCloud input = ReadPointCloud(scan);
  const PointCloud labelled = ReadPointCloud((dir_ / "labels.pcd").string());
  ASSERT_EQ(labelled.num_source_points, doc["num_file_points"].get<int>());
  ASSERT_EQ(labelled.points.size(), input.points.size());
  EXPECT_EQ(labelled.points.front(), input.points.front());
  EXPECT_EQ(labelled.points.back(), input.points.back());
  ASSERT_EQ(labelled.labels.size(), labelled.points.size());
  std::map<std::uint32_t, int> counts;
  for (std::uint32_t label : labelled.labels) ++counts[label];
  EXPECT_LE(counts.rbegin()->first, 2u);  // 0 (if any), 1 and 2 only
  EXPECT_EQ(counts[1], doc["table"]["num_points"].get<int>());
  EXPECT_EQ(counts[2], doc["objects"][0]["num_points"].get<int>());
}

TEST_F(CliTest, SegmentDepthPngWritesOrganisedLabels) {
  // 160 x 120 millimetre depth image: a table seen at 45 degrees from 1 m,
  // with a 6 cm high plateau (a disc of 8 cm radius) on it, cast per pixel.
  constexpr int kWidth = 160, kHeight = 120;
  constexpr double kF = 120.0, kCx = 79.5, kCy = 59.5;
  const Eigen::Vector3d up_C(0.0, -std::sqrt(0.5), -std::sqrt(0.5));
  const double table_offset = 0.7;  // up·p + d = 0 at 0.7 m from the camera
  std::vector<int> depth(kWidth * kHeight, 0);
  for (int v = 0; v < kHeight; ++v) {
    for (int u = 0; u < kWidth; ++u) {
      const Eigen::Vector3d ray((u - kCx) / kF, (v - kCy) / kF, 1.0);
      const double t = -table_offset / up_C.dot(ray);
      if (t <= 0.0 || t > 3.0) continue;
      const Eigen::Vector3d p = t * ray;
      // The plateau: rays that meet the table within 8 cm of the image
      // centre's table point meet it 6 cm higher instead.
      const Eigen::Vector3d center =
          (-table_offset / up_C.dot(Eigen::Vector3d(0, 0, 1))) * Eigen::Vector3d(0, 0, 1);
      const bool on_box = (p - center).norm() < 0.08;
      const double z = on_box ? (-(table_offset - 0.06) / up_C.dot(ray)) : t;
      depth[v * kWidth + u] = static_cast<int>(std::lround(z * 1000.0));
    }
  }
  const std::string png = (dir_ / "depth.png").string();
  test::WritePng(png, kWidth, kHeight, depth);
  std::ofstream(dir_ / "camera.yaml")
      << "width: 160\nheight: 120\nfx: 120\nfy: 120\ncx: 79.5\ncy: 59.5\ndepth_scale: 0.001\n";
  const CliRun run = Run({"segment", "depth.png", "--intrinsics", "camera.yaml", "--mode",
                          "euclidean", "--labels-out", "labels.pcd", "-o", "out.json"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const Json doc = Json::parse(ReadFile(dir_ / "out.json"));
  ASSERT_TRUE(doc.at("table").is_object());
  EXPECT_NEAR(doc["table"]["offset_m"].get<double>(), table_offset, 0.01);
  EXPECT_EQ(doc.at("objects").size(), 1u);
  const std::string labels = ReadFile(dir_ / "labels.pcd");
  EXPECT_THAT(labels, HasSubstr("WIDTH 160\nHEIGHT 120\n"));
  EXPECT_THAT(labels, HasSubstr("label"));
}

TEST_F(CliTest, SceneFitWritesTableAndObjects) {
  const std::string scan = TableMugScan();
  if (!fs::exists(scan)) GTEST_SKIP() << "shared data not found: " << scan;
  const CliRun run = Run({"fit", scan});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  Json doc;
  ASSERT_NO_THROW(doc = Json::parse(run.out)) << run.out;
  EXPECT_EQ(doc.at("schema"), "sqgrasp/1");
  EXPECT_GE(doc["table"]["hull_m"].size(), 3u);
  ASSERT_EQ(doc.at("objects").size(), 1u);
  const Json& sq = doc["objects"][0]["superquadric"];
  for (const Json& a : sq["semi_axes_m"]) {
    EXPECT_GT(a.get<double>(), 0.02);  // a mug: 2-8 cm semi-axes
    EXPECT_LT(a.get<double>(), 0.10);
  }
}

TEST_F(CliTest, MissingOutputDirectoryExitsTwo) {
  const std::string input = WritePcd("object.pcd", EllipsoidOnTable().points);
  ExpectUsageError({"fit", input, "--object-only", "-o", "no_dir/out.json"}, "no_dir");
}

TEST_F(CliTest, UnknownOptionExitsTwo) {
  ExpectUsageError({"fit", "x.pcd", "--object-only", "--bogus"}, "--bogus");
}

TEST_F(CliTest, NegativeTableNumbersParseAsValues) {
  // The file is missing on purpose: each run gets past option parsing (which
  // would reject "-0.7" as an unknown option, or take the file name as a fifth
  // number) and stops at reading the file.
  const std::vector<std::vector<std::string>> command_lines = {
      {"fit", "absent.pcd", "--object-only", "--table", "0", "-0.7", "0.71", "-0.52", "--viewpoint",
       "-0.1", "-0.2", "-0.3"},
      {"fit", "--table", "0", "-0.7", "0.71", "-0.52", "absent.pcd", "--object-only"},
      {"fit", "--viewpoint", "-1e-3", "-.5", "-0", "absent.pcd", "--object-only"},
      {"fit", "absent.pcd", "--object-only", "--table=0,-0.7,0.71,-0.52"},
  };
  for (const std::vector<std::string>& args : command_lines) {
    SCOPED_TRACE(::testing::PrintToString(args));
    const CliRun run = Run(args);
    EXPECT_EQ(run.exit_code, 2);
    EXPECT_THAT(run.err, HasSubstr("'absent.pcd' does not exist"));
  }
}

TEST_F(CliTest, ExistingOutputIsKeptWhenRunFails) {
  std::ofstream(dir_ / "out.json") << "previous result\n";
  const CliRun run = Run({"fit", "absent.pcd", "--object-only", "-o", "out.json"});
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_EQ(ReadFile(dir_ / "out.json"), "previous result\n");
}

TEST_F(CliTest, ValidObjectWritesSqgraspJson) {
  const ObjectView view = EllipsoidOnTable();
  const std::string input = WritePcd("object.pcd", view.points);
  std::vector<std::string> args = {"fit", input, "--object-only", "-o", "out.json"};
  const std::vector<std::string> table = TableArgs(view);
  args.insert(args.end(), table.begin(), table.end());
  ASSERT_LT(view.table_normal.y(), 0.0);  // The table values include negative numbers.

  const CliRun run = Run(args);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(run.out, "");
  EXPECT_EQ(Entries(), (std::set<std::string>{"object.pcd", "out.json"}));
  const Json doc = Json::parse(ReadFile(dir_ / "out.json"));
  ExpectSqgraspDocument(doc, static_cast<int>(view.points.size()), /*has_table=*/true);
  EXPECT_NEAR(doc["table"]["offset_m"].get<double>(), view.table_offset, 1e-9);
  EXPECT_NEAR(doc["table"]["normal"][1].get<double>(), view.table_normal.y(), 1e-9);
  // A 6-10 cm object: any sensible fit puts the centre within 3 cm.
  const Json& position = doc["objects"][0]["superquadric"]["position_m"];
  const Eigen::Vector3d center(position[0], position[1], position[2]);
  EXPECT_LT((center - view.center).norm(), 0.03);
}

TEST_F(CliTest, StdoutHoldsOnlyJsonWithoutOutputOption) {
  const ObjectView view = EllipsoidOnTable();
  const std::string input = WritePcd("object.pcd", view.points);
  const CliRun run = Run({"fit", input, "--object-only", "--mirror", "bbox", "--mode", "shape",
                          "--residual", "solina", "--viewpoint", "0", "0", "0"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  Json doc;
  ASSERT_NO_THROW(doc = Json::parse(run.out)) << run.out;
  ExpectSqgraspDocument(doc, static_cast<int>(view.points.size()), /*has_table=*/false);
  EXPECT_EQ(Entries(), std::set<std::string>{"object.pcd"});
}

TEST_F(CliTest, FitHelpMentionsEveryOption) {
  const CliRun run = Run({"fit", "--help"});
  EXPECT_EQ(run.exit_code, 0);
  for (const char* word :
       {"INPUT", "--object-only", "--table", "NX NY NZ D", "--segmentation", "--crop",
        "--intrinsics", "--mirror", "none|bbox|estimated", "--mode", "shape|full", "--residual",
        "radial|solina", "--viewpoint", "-o", "--output", "--help", "Exit codes"}) {
    EXPECT_THAT(run.out, HasSubstr(word));
  }
}

TEST_F(CliTest, TopLevelHelpListsCommandsAndVersion) {
  const CliRun help = Run({"--help"});
  EXPECT_EQ(help.exit_code, 0);
  for (const char* word : {"fit", "segment", "demo", "--version", "--help"}) {
    EXPECT_THAT(help.out, HasSubstr(word));
  }
  const CliRun demo_help = Run({"demo", "--help"});
  EXPECT_EQ(demo_help.exit_code, 0);
  EXPECT_THAT(demo_help.out, HasSubstr("--output"));

  const CliRun version = Run({"--version"});
  EXPECT_EQ(version.exit_code, 0);
  EXPECT_THAT(version.out, ::testing::StartsWith("sqgrasp "));
}

TEST_F(CliTest, NoCommandExitsTwo) { ExpectUsageError({}, "sqgrasp: "); }

// The grasps of a sqgrasp/1 plan document: consistent poses, ranks, widths.
void ExpectConsistentGrasps(const Json& doc, double max_opening_m) {
  const Json& grasps = doc.at("grasps");
  std::map<int, int> per_object;
  for (std::size_t r = 0; r < grasps.size(); ++r) {
    const Json& g = grasps[r];
    EXPECT_EQ(g.at("rank"), static_cast<int>(r) + 1);
    if (r > 0) {
      EXPECT_LE(g.at("score").get<double>(), grasps[r - 1].at("score").get<double>());
    }
    EXPECT_GT(g.at("width_m").get<double>(), 0.0);
    EXPECT_LE(g.at("width_m").get<double>(), max_opening_m + 1e-12);
    EXPECT_TRUE(g.at("reachability").is_null());
    const Json& q = g.at("orientation_wxyz");
    const Eigen::Quaterniond quat(q[0].get<double>(), q[1].get<double>(), q[2].get<double>(),
                                  q[3].get<double>());
    EXPECT_NEAR(quat.norm(), 1.0, 1e-9);
    // The approach is the pose's z axis; the pre-grasp is 5 cm back along it.
    const Eigen::Vector3d z = quat.toRotationMatrix().col(2);
    Eigen::Vector3d approach, position, pregrasp;
    for (int k = 0; k < 3; ++k) {
      approach[k] = g.at("approach")[k].get<double>();
      position[k] = g.at("position_m")[k].get<double>();
      pregrasp[k] = g.at("pregrasp_position_m")[k].get<double>();
    }
    EXPECT_LT((approach - z).norm(), 1e-9);
    EXPECT_LT((pregrasp - (position - 0.05 * approach)).norm(), 1e-9);
    ++per_object[g.at("object_id").get<int>()];
  }
  int listed = 0;
  for (const Json& object : doc.at("objects")) {
    const int id = object.at("id").get<int>();
    EXPECT_GE(object.at("num_grasps").get<int>(), per_object[id]);
    EXPECT_EQ(object.at("num_grasps").get<int>() == 0, object.at("no_grasp_reason").is_string());
    listed += per_object[id];
  }
  EXPECT_EQ(listed, static_cast<int>(grasps.size()));
}

TEST_F(CliTest, DemoWritesJsonAndViewerToCurrentDirectory) {
  const CliRun run = Run({"demo"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(run.out, "");
  EXPECT_THAT(run.err, HasSubstr("IoU"));
  EXPECT_THAT(run.err, HasSubstr("pick first"));
  EXPECT_THAT(run.err, HasSubstr("demo.json"));
  EXPECT_THAT(run.err, HasSubstr("demo.html"));
  ASSERT_TRUE(fs::exists(dir_ / "demo.json"));
  ASSERT_TRUE(fs::exists(dir_ / "demo.html"));
  const Json doc = Json::parse(ReadFile(dir_ / "demo.json"));
  EXPECT_EQ(doc.at("schema"), "sqgrasp/1");
  EXPECT_EQ(doc.at("frame"), "world");
  // The world frame is the table's: its normal is +z and it passes through z = 0.
  EXPECT_NEAR(doc["table"]["normal"][2].get<double>(), 1.0, 0.01);
  EXPECT_NEAR(doc["table"]["offset_m"].get<double>(), 0.0, 0.01);
  ASSERT_EQ(doc.at("objects").size(), 5u);
  for (const Json& object : doc["objects"]) {
    EXPECT_GT(object.at("num_grasps").get<int>(), 0) << object.dump();
  }
  ExpectConsistentGrasps(doc, 0.08);
  EXPECT_FALSE(doc.at("pick_first").is_null());
  for (const Json& g : doc["grasps"]) {
    EXPECT_GT(g.at("position_m")[2].get<double>(), 0.0);  // above the table
    EXPECT_LE(g.at("approach")[2].get<double>(), 1e-9);   // never from below
  }
  const std::string page = ReadFile(dir_ / "demo.html");
  EXPECT_THAT(page, HasSubstr("sqgrasp-status"));
  // Self-contained: no script, style or image is fetched.
  EXPECT_EQ(page.find("<script src"), std::string::npos);
  EXPECT_EQ(page.find("<link"), std::string::npos);
  EXPECT_EQ(page.find("<img"), std::string::npos);
}

TEST_F(CliTest, ReachBuildInfoAndQuery) {
  const CliRun build = Run({"reach", "build", "--robot", "ur5e", "--resolution", "0.2", "--threads",
                            "2", "-o", "ur5e.sqrm"});
  ASSERT_EQ(build.exit_code, 0) << build.err;
  EXPECT_EQ(build.out, "");
  EXPECT_THAT(build.err, HasSubstr("self-collision and floor checked"));
  const CliRun info = Run({"reach", "info", "ur5e.sqrm"});
  ASSERT_EQ(info.exit_code, 0) << info.err;
  const Json i = Json::parse(info.out);
  EXPECT_EQ(i.at("robot"), "ur5e");
  EXPECT_EQ(i.at("spheres"), 1000);
  EXPECT_EQ(i.at("poses_per_sphere"), 50);
  EXPECT_TRUE(i.at("self_collision_checked").get<bool>());
  std::size_t spheres = 0;
  for (const Json& bin : i.at("ri_histogram")) spheres += bin.at("spheres").get<std::size_t>();
  EXPECT_EQ(spheres, 1000u);
  // In front of the arm at table height (negative numbers as words), and far away.
  const CliRun near =
      Run({"reach", "query", "ur5e.sqrm", "0.4", "-0.2", "0.3", "0", "1", "0", "0"});
  ASSERT_EQ(near.exit_code, 0) << near.err;
  const Json n = Json::parse(near.out);
  EXPECT_GT(n.at("reachability").get<double>(), 0.0);
  EXPECT_LE(n.at("reachability").get<double>(), 100.0);
  const CliRun far = Run({"reach", "query", "ur5e.sqrm", "3", "0", "0", "1", "0", "0", "0"});
  ASSERT_EQ(far.exit_code, 0) << far.err;
  EXPECT_EQ(Json::parse(far.out).at("reachability").get<double>(), 0.0);
  EXPECT_TRUE(Json::parse(far.out).at("seed").is_null());
}

TEST_F(CliTest, ReachBuildTakesThePandaAndARobotYaml) {
  const CliRun panda =
      Run({"reach", "build", "--robot", "panda", "--resolution", "0.25", "-o", "panda.sqrm"});
  ASSERT_EQ(panda.exit_code, 0) << panda.err;
  const Json info = Json::parse(Run({"reach", "info", "panda.sqrm"}).out);
  EXPECT_EQ(info.at("robot"), "panda");
  EXPECT_EQ(info.at("joints"), 7);
  const Json seed =
      Json::parse(Run({"reach", "query", "panda.sqrm", "0.5", "0", "0.4", "0", "1", "0", "0"}).out);
  EXPECT_GT(seed.at("reachability").get<double>(), 0.0);
  ASSERT_FALSE(seed.at("seed").is_null());
  EXPECT_EQ(seed["seed"]["joints_rad"].size(), 7u);
  // Rolls multiply the poses per sphere.
  ASSERT_EQ(Run({"reach", "build", "--robot", "panda", "--resolution", "0.5", "--rolls", "4", "-o",
                 "rolls.sqrm"})
                .exit_code,
            0);
  EXPECT_EQ(Json::parse(Run({"reach", "info", "rolls.sqrm"}).out).at("poses_per_sphere"), 200);
  // A robot YAML with its URDF beside it: the bundled UR5e, renamed.
  const auto [yaml, urdf] = RobotModel::BundledRobotFiles("ur5e");
  std::ofstream(dir_ / "ur5e.urdf") << urdf;
  std::string renamed = yaml;
  renamed.replace(renamed.find("name: ur5e"), 10, "name: cell_arm");
  std::ofstream(dir_ / "arm.yaml") << renamed;
  const CliRun own = Run({"reach", "build", "--robot", (dir_ / "arm.yaml").string(), "--resolution",
                          "0.25", "-o", "arm.sqrm"});
  ASSERT_EQ(own.exit_code, 0) << own.err;
  EXPECT_EQ(Json::parse(Run({"reach", "info", "arm.sqrm"}).out).at("robot"), "cell_arm");
  std::ofstream(dir_ / "bad.yaml") << renamed << "colour: blue\n";
  ExpectUsageError({"reach", "build", "--robot", (dir_ / "bad.yaml").string(), "-o", "b.sqrm"},
                   "unknown key 'colour'");
}

TEST_F(CliTest, ReachBasePlacesTheArmWhereItReachesTheTasks) {
  ASSERT_EQ(
      Run({"reach", "build", "--robot", "ur5", "--resolution", "0.1", "-o", "ur5.sqrm"}).exit_code,
      0);
  // Three downward tool poses on a table 1 m away from the origin.
  Json tasks;
  tasks["poses"] = Json::array();
  for (const double y : {-0.1, 0.0, 0.15}) {
    tasks["poses"].push_back({{"position_m", {1.0, y, 0.2}}, {"orientation_wxyz", {0, 1, 0, 0}}});
  }
  std::ofstream(dir_ / "tasks.json") << tasks.dump();
  const CliRun run = Run({"reach", "base", "ur5.sqrm", "--tasks", "tasks.json", "--floor-z", "0",
                          "--resolution", "0.1", "--yaw-samples", "8", "--top", "3"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const Json doc = Json::parse(run.out);
  EXPECT_EQ(doc.at("schema"), "sqgrasp-reach-base/1");
  EXPECT_EQ(doc.at("tasks"), 3);
  ASSERT_EQ(doc.at("placements").size(), 3u);
  const Json& best = doc["placements"][0];
  EXPECT_EQ(best.at("ik_reachable"), 3);
  EXPECT_EQ(best.at("task_reached"), Json::array({true, true, true}));
  EXPECT_NEAR(best["position_m"][2].get<double>(), 0.0, 1e-12);
  // The verdict is true: from that base each task has a free IK solution.
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.linear() =
      Eigen::AngleAxisd(best["yaw_rad"].get<double>(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (int k = 0; k < 3; ++k) X_WB.translation()[k] = best["position_m"][k].get<double>();
  const RobotModel ur5 = RobotModel::Load("ur5");
  for (const Json& pose : tasks["poses"]) {
    Eigen::Isometry3d X_WT = Eigen::Isometry3d::Identity();
    X_WT.linear() = Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()).toRotationMatrix();
    for (int k = 0; k < 3; ++k) X_WT.translation()[k] = pose["position_m"][k].get<double>();
    EXPECT_TRUE(ur5.CollisionFreeSolution(X_WB.inverse() * X_WT).has_value());
  }
  // Bad input: a camera-frame plan, no poses, a map for another arm.
  std::ofstream(dir_ / "camera.json") << R"({"frame": "camera", "grasps": []})";
  ExpectUsageError({"reach", "base", "ur5.sqrm", "--tasks", "camera.json"},
                   "plan with --camera-pose");
  std::ofstream(dir_ / "empty.json") << R"({"poses": []})";
  ExpectUsageError({"reach", "base", "ur5.sqrm", "--tasks", "empty.json"}, "no task poses");
  ExpectUsageError({"reach", "base", "ur5.sqrm", "--tasks", "tasks.json", "--robot", "panda"},
                   "is for ur5, not --robot panda");
  ExpectUsageError({"reach", "base", "ur5.sqrm", "--tasks", "missing.json"}, "cannot be opened");
}

TEST_F(CliTest, ReachShardsMergeIntoTheMapOfOneBuild) {
  const std::vector<std::string> build = {"reach", "build",        "--robot",
                                          "ur5e",  "--resolution", "0.25"};
  auto with = [&build](std::vector<std::string> more) {
    more.insert(more.begin(), build.begin(), build.end());
    return more;
  };
  ASSERT_EQ(Run(with({"-o", "whole.sqrm"})).exit_code, 0);
  for (const char* shard : {"0/2", "1/2"}) {
    const std::string part = std::string("part_") + shard[0] + ".map";
    const CliRun run = Run(with({"--shard", shard, "-o", part}));
    ASSERT_EQ(run.exit_code, 0) << run.err;
    EXPECT_THAT(run.err, HasSubstr(std::string("shard ") + shard + " of the map"));
  }
  const CliRun merge = Run(
      {"reach", "merge", "-o", "merged.sqrm", "--hdf5", "merged.h5", "part_1.map", "part_0.map"});
  ASSERT_EQ(merge.exit_code, 0) << merge.err;
  EXPECT_EQ(merge.out, "");
  EXPECT_THAT(merge.err, HasSubstr("2 shards"));
  EXPECT_EQ(ReadFile(dir_ / "merged.sqrm"), ReadFile(dir_ / "whole.sqrm"));
  EXPECT_TRUE(fs::exists(dir_ / "merged.h5"));
  // A shard is not a map, a map is not a shard; all shards of one build.
  ExpectUsageError({"reach", "query", "part_0.map", "0.4", "0", "0.3", "0", "1", "0", "0"},
                   "part_0.map: shard 0/2 of a map, not a whole map; merge all shards");
  ExpectUsageError({"reach", "info", "part_1.map"}, "shard 1/2 of a map, not a whole map");
  ExpectUsageError({"reach", "merge", "-o", "m.sqrm", "part_0.map"},
                   "shard 1/2 is missing; pass all 2 shards.");
  ExpectUsageError({"reach", "merge", "-o", "m.sqrm", "part_0.map", "part_1.map", "part_0.map"},
                   "part_0.map and part_0.map are both shard 0/2");
  ExpectUsageError({"reach", "merge", "-o", "m.sqrm", "whole.sqrm", "part_1.map"},
                   "whole.sqrm: a whole map, not a shard of one");
  ASSERT_EQ(Run({"reach", "build", "--robot", "ur5", "--resolution", "0.25", "--shard", "1/2", "-o",
                 "ur5_1.map"})
                .exit_code,
            0);
  ExpectUsageError({"reach", "merge", "-o", "m.sqrm", "part_0.map", "ur5_1.map"},
                   "ur5_1.map and part_0.map are shards of different builds: robot ur5 and ur5e");
  // Bad shards: nothing is built.
  for (const std::string shard : {"0/0", "3/2", "-1/2", "a/b", "2/2", "1/"}) {
    ExpectUsageError(with({"--shard=" + shard, "-o", "m.sqrm"}),
                     "--shard '" + shard + "' is not a shard I/N with 0 <= I < N");
  }
  ExpectUsageError(with({"--shard", "0/2", "--hdf5", "m.h5", "-o", "m.sqrm"}),
                   "--hdf5 is for whole maps");
}

TEST_F(CliTest, ReachRejectsBadInputWithoutWritingFiles) {
  ExpectUsageError({"reach", "build", "--robot", "kuka", "-o", "m.sqrm"},
                   "'kuka' is neither a bundled robot (ur5, ur5e, panda)");
  ExpectUsageError({"reach", "build", "--poses-per-sphere", "7", "-o", "m.sqrm"},
                   "--poses-per-sphere is 7");
  ExpectUsageError({"reach", "build", "--resolution", "0", "-o", "m.sqrm"}, "resolution_m is 0");
  ExpectUsageError({"reach", "build", "--rolls", "0", "-o", "m.sqrm"}, "roll_samples is 0");
  ExpectUsageError({"reach", "build", "--resolution", "0.5", "-o", "m.sqrm", "--hdf5", "no/m.h5"},
                   "no/m.h5");
  ExpectUsageError({"reach", "info", "missing.sqrm"}, "cannot be opened");
  std::ofstream(dir_ / "foreign.sqrm") << "# .PCD v0.7\n";
  ExpectUsageError({"reach", "info", "foreign.sqrm"}, "not an sqgrasp reachability map");
  ASSERT_EQ(Run({"reach", "build", "--resolution", "0.25", "-o", "ok.sqrm"}).exit_code, 0);
  const std::string bytes = ReadFile(dir_ / "ok.sqrm");
  std::ofstream(dir_ / "cut.sqrm", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  ExpectUsageError({"reach", "info", "cut.sqrm"}, "cut.sqrm");
  ExpectUsageError({"reach", "query", "ok.sqrm", "0", "0", "0", "1", "0", "0"}, "POSE");
  ExpectUsageError({"reach", "query", "ok.sqrm", "0", "0", "0", "2", "0", "0", "0"}, "has norm 2");
}

// `make demo`'s page, opened in headless Chromium (software WebGL): it must
// reach "ready" with the five objects and their best grasps drawn.
TEST_F(CliTest, DemoPageRendersInChromium) {
  const std::string chromium = "/usr/bin/chromium";
  if (!fs::exists(chromium)) {
    GTEST_SKIP() << chromium << " not found: install chromium (scripts/install-deps.sh)";
  }
  ASSERT_EQ(Run({"demo"}).exit_code, 0);
  const std::string command =
      "timeout -k 5 90 " + chromium +
      " --headless=new --no-sandbox --use-angle=swiftshader --enable-unsafe-swiftshader"
      " --user-data-dir=" +
      Quote((dir_ / "profile").string()) +
      " --no-first-run --disable-extensions --disable-dev-shm-usage --mute-audio"
      " --window-size=800,600 --virtual-time-budget=5000 --dump-dom " +
      Quote("file://" + (dir_ / "demo.html").string()) + " >" +
      Quote((dir_ / "dom.html").string()) + " 2>/dev/null </dev/null";
  ASSERT_EQ(std::system(command.c_str()), 0);
  const std::string dom = ReadFile(dir_ / "dom.html");
  EXPECT_THAT(dom, HasSubstr("data-status=\"ready\""));
  EXPECT_THAT(dom, Not(HasSubstr("data-status=\"error")));
  EXPECT_THAT(dom, HasSubstr("data-drawn-superquadrics=\"5\""));
  EXPECT_THAT(dom, HasSubstr("data-drawn-grasps=\"5\""));
}

// A rendered scene (organised 640x480 without NaNs is not needed: the
// valid pixels only) with a box too wide for the hand and a can.
std::vector<Eigen::Vector3d> WideBoxAndCan() {
  const std::vector<Superquadric> objects = {
      StandingSuperquadric(0.0, -0.1, {0.07, 0.065, 0.05}, 0.1, 0.1, 0.2),
      StandingSuperquadric(0.0, 0.12, {0.03, 0.03, 0.05}, 0.1, 1.0)};
  const Eigen::Isometry3d X_WC =
      LookAtCamera(Eigen::Vector3d(-0.55, 0.0, 0.55), Eigen::Vector3d(0, 0, 0.04));
  std::mt19937_64 rng(4);
  return RenderDepthImage(objects, X_WC, {}, rng).points_C;
}

// The wide-box-and-can scene's camera pose in the table's world frame, as
// --camera-pose words.
std::vector<std::string> SceneCameraPose() {
  const Eigen::Isometry3d X_WC =
      LookAtCamera(Eigen::Vector3d(-0.55, 0.0, 0.55), Eigen::Vector3d(0, 0, 0.04));
  const Eigen::Quaterniond q(X_WC.linear());
  std::vector<std::string> words;
  for (const double v : {X_WC.translation().x(), X_WC.translation().y(), X_WC.translation().z(),
                         q.w(), q.x(), q.y(), q.z()}) {
    std::ostringstream word;
    word << std::setprecision(17) << v;
    words.push_back(word.str());
  }
  return words;
}

TEST_F(CliTest, PlanWithARobotKeepsOnlyExecutableGraspsAndScoresTheirReach) {
  const std::string input = WritePcd("scene.pcd", WideBoxAndCan());
  ASSERT_EQ(
      Run({"reach", "build", "--robot", "ur5", "--resolution", "0.1", "-o", "ur5.sqrm"}).exit_code,
      0);
  // No wall-time budget: the test is about the filter, not the machine's load.
  std::vector<std::string> args = {"plan",    input,          "--top",
                                   "3",       "--robot",      "ur5",
                                   "--reach", "ur5.sqrm",     "--grasp-budget-ms",
                                   "0",       "--camera-pose"};
  for (const std::string& word : SceneCameraPose()) args.push_back(word);
  // The base on the table 0.5 m behind the objects, turned by 90° about z.
  std::vector<std::string> near = args;
  near.insert(near.end(), {"--robot-base", "-0.5", "0", "0", "0.70710678118654757", "0", "0",
                           "0.70710678118654757"});
  const CliRun run = Run(near);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const Json doc = Json::parse(run.out);
  ASSERT_FALSE(doc.at("grasps").empty());
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.linear() = Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X_WB.translation() = Eigen::Vector3d(-0.5, 0, 0);
  const Eigen::Isometry3d X_GF = GripperPreset("franka").X_FG.inverse();
  const RobotModel ur5 = RobotModel::Load("ur5");
  for (const Json& g : doc["grasps"]) {
    const double ri = g.at("reachability").get<double>();
    EXPECT_GE(ri, 0.0);
    EXPECT_LE(ri, 100.0);
    for (const char* key : {"position_m", "pregrasp_position_m"}) {
      Eigen::Isometry3d X_WG = Eigen::Isometry3d::Identity();
      const Json& q = g["orientation_wxyz"];
      X_WG.linear() = Eigen::Quaterniond(q[0].get<double>(), q[1].get<double>(), q[2].get<double>(),
                                         q[3].get<double>())
                          .toRotationMatrix();
      for (int k = 0; k < 3; ++k) X_WG.translation()[k] = g[key][k].get<double>();
      // Free of self-collision and the floor (the table is the floor here).
      const bool free = ur5.CollisionFreeSolution(X_WB.inverse() * X_WG * X_GF).has_value();
      EXPECT_TRUE(free) << key << " of grasp " << g["rank"];
    }
  }
  // 5 m away nothing is reachable, and every object says so.
  std::vector<std::string> far = args;
  far.insert(far.end(), {"--robot-base", "-5", "0", "0", "1", "0", "0", "0"});
  const CliRun none = Run(far);
  ASSERT_EQ(none.exit_code, 0) << none.err;
  const Json empty = Json::parse(none.out);
  EXPECT_TRUE(empty.at("grasps").empty());
  bool said = false;
  for (const Json& object : empty["objects"]) {
    said = said || object["no_grasp_reason"].get<std::string>().find("out of the arm's reach") !=
                       std::string::npos;
  }
  EXPECT_TRUE(said);
  // Usage: a base is needed, and the map must be the same arm's.
  ExpectUsageError({"plan", input, "--robot", "ur5"}, "needs --robot-base");
  ExpectUsageError({"plan", input, "--reach", "ur5.sqrm"}, "need --robot");
  ExpectUsageError({"plan", input, "--robot", "ur5e", "--robot-base", "0", "0", "0", "1", "0", "0",
                    "0", "--reach", "ur5.sqrm"},
                   "is for ur5");
  ExpectUsageError({"plan", input, "--grasp-budget-ms", "-1"}, "--grasp-budget-ms is -1");
  ExpectUsageError({"plan", input, "--grasp-budget-ms", "inf"}, "--grasp-budget-ms");
}

TEST_F(CliTest, PlanWithThePandaKeepsGraspsItsIkReaches) {
  const std::string input = WritePcd("scene.pcd", WideBoxAndCan());
  std::vector<std::string> args = {
      "plan", input, "--top", "2", "--robot", "panda", "--grasp-budget-ms", "0", "--camera-pose"};
  for (const std::string& word : SceneCameraPose()) args.push_back(word);
  args.insert(args.end(), {"--robot-base", "-0.45", "0", "0", "1", "0", "0", "0"});
  const CliRun run = Run(args);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const Json doc = Json::parse(run.out);
  ASSERT_FALSE(doc.at("grasps").empty());
  const RobotModel panda = RobotModel::Load("panda");
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.translation() = Eigen::Vector3d(-0.45, 0, 0);
  const Eigen::Isometry3d X_GT = GripperPreset("franka").X_FG.inverse();
  for (const Json& g : doc["grasps"]) {
    EXPECT_TRUE(g.at("reachability").is_null());
    Eigen::Isometry3d X_WG = Eigen::Isometry3d::Identity();
    const Json& q = g["orientation_wxyz"];
    X_WG.linear() = Eigen::Quaterniond(q[0].get<double>(), q[1].get<double>(), q[2].get<double>(),
                                       q[3].get<double>())
                        .toRotationMatrix();
    for (int k = 0; k < 3; ++k) X_WG.translation()[k] = g["position_m"][k].get<double>();
    EXPECT_TRUE(panda.CollisionFreeSolution(X_WB.inverse() * X_WG * X_GT).has_value());
  }
}

TEST_F(CliTest, PlanKeepsAnUngraspableObjectWithItsReason) {
  const std::string input = WritePcd("scene.pcd", WideBoxAndCan());
  const CliRun run = Run({"plan", input, "-o", "plan.json", "--top", "3"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(run.out, "");
  const Json doc = Json::parse(ReadFile(dir_ / "plan.json"));
  EXPECT_EQ(doc.at("frame"), "camera");
  ASSERT_EQ(doc.at("objects").size(), 2u);
  int without = 0;
  for (const Json& object : doc["objects"]) {
    if (object.at("num_grasps").get<int>() == 0) {
      ++without;
      EXPECT_THAT(object.at("no_grasp_reason").get<std::string>(),
                  HasSubstr("wider than the gripper's maximum opening"));
    }
  }
  EXPECT_EQ(without, 1);
  EXPECT_LE(doc["grasps"].size(), 3u);
  EXPECT_GE(doc["grasps"].size(), 1u);
  ExpectConsistentGrasps(doc, 0.08);
  EXPECT_EQ(doc["pick_first"]["object_id"], doc["grasps"][0]["object_id"]);

  // A wider gripper from a YAML file grasps both.
  std::ofstream(dir_ / "wide.yaml") << "name: wide\nmax_opening_m: 0.18\nfinger_depth_m: 0.06\n"
                                       "finger_width_m: 0.02\nfinger_thickness_m: 0.01\n"
                                       "palm_size_m: [0.06, 0.25, 0.06]\n"
                                       "tcp_from_fingertip_m: 0.01\n";
  const CliRun wide = Run({"plan", input, "--gripper", "wide.yaml"});
  ASSERT_EQ(wide.exit_code, 0) << wide.err;
  const Json wide_doc = Json::parse(wide.out);
  EXPECT_EQ(wide_doc["gripper"]["name"], "wide");
  for (const Json& object : wide_doc["objects"]) EXPECT_GT(object["num_grasps"].get<int>(), 0);
  ExpectConsistentGrasps(wide_doc, 0.18);
}

Eigen::Vector3d Vec(const Json& j) {
  return Eigen::Vector3d(j[0].get<double>(), j[1].get<double>(), j[2].get<double>());
}

Eigen::Quaterniond Quat(const Json& j) {
  return Eigen::Quaterniond(j[0].get<double>(), j[1].get<double>(), j[2].get<double>(),
                            j[3].get<double>());
}

TEST_F(CliTest, PlanCameraPoseMovesEveryPoseIntoTheWorld) {
  const std::string input = WritePcd("scene.pcd", WideBoxAndCan());
  const CliRun camera = Run({"plan", input, "--top", "2"});
  // A general rotation (120° about (1, -1, 1)/√3) and negative numbers.
  const CliRun world = Run({"plan", input, "--top", "2", "--camera-pose", "0.5", "-0.2", "0.8",
                            "0.5", "0.5", "-0.5", "0.5"});
  ASSERT_EQ(camera.exit_code, 0) << camera.err;
  ASSERT_EQ(world.exit_code, 0) << world.err;
  const Json c = Json::parse(camera.out), w = Json::parse(world.out);
  EXPECT_EQ(c.at("frame"), "camera");
  EXPECT_EQ(w.at("frame"), "world");
  ExpectConsistentGrasps(w, 0.08);
  const Eigen::Quaterniond q_WC(0.5, 0.5, -0.5, 0.5);
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear() = q_WC.toRotationMatrix();
  X_WC.translation() = Eigen::Vector3d(0.5, -0.2, 0.8);
  ASSERT_EQ(c["grasps"].size(), w["grasps"].size());
  ASSERT_FALSE(c["grasps"].empty());
  for (std::size_t r = 0; r < c["grasps"].size(); ++r) {
    const Json &gc = c["grasps"][r], &gw = w["grasps"][r];
    EXPECT_LT((Vec(gw["position_m"]) - X_WC * Vec(gc["position_m"])).norm(), 1e-9);
    EXPECT_LT((Vec(gw["pregrasp_position_m"]) - X_WC * Vec(gc["pregrasp_position_m"])).norm(),
              1e-9);
    EXPECT_LT((Vec(gw["approach"]) - X_WC.linear() * Vec(gc["approach"])).norm(), 1e-9);
    EXPECT_LT((Vec(gw["closing"]) - X_WC.linear() * Vec(gc["closing"])).norm(), 1e-9);
    for (int k = 0; k < 2; ++k) {
      EXPECT_LT((Vec(gw["contacts_m"][k]) - X_WC * Vec(gc["contacts_m"][k])).norm(), 1e-9);
    }
    EXPECT_LT(Quat(gw["orientation_wxyz"]).angularDistance(q_WC * Quat(gc["orientation_wxyz"])),
              1e-9);
    EXPECT_DOUBLE_EQ(gw["score"].get<double>(), gc["score"].get<double>());
  }
  for (std::size_t k = 0; k < c["objects"].size(); ++k) {
    const Json &sc = c["objects"][k]["superquadric"], &sw = w["objects"][k]["superquadric"];
    EXPECT_LT((Vec(sw["position_m"]) - X_WC * Vec(sc["position_m"])).norm(), 1e-9);
    EXPECT_LT(Quat(sw["orientation_wxyz"]).angularDistance(q_WC * Quat(sc["orientation_wxyz"])),
              1e-9);
  }
  // The table: the same points are on it in both frames.
  const Eigen::Vector3d n_C = Vec(c["table"]["normal"]), n_W = Vec(w["table"]["normal"]);
  EXPECT_LT((n_W - X_WC.linear() * n_C).norm(), 1e-9);
  const Eigen::Vector3d p_C = -c["table"]["offset_m"].get<double>() * n_C;  // on the plane
  EXPECT_NEAR(n_W.dot(X_WC * p_C) + w["table"]["offset_m"].get<double>(), 0.0, 1e-9);
  EXPECT_LT((Vec(w["camera_pose"]["position_m"]) - X_WC.translation()).norm(), 1e-12);
}

TEST_F(CliTest, PlanWritesTheViewerPage) {
  const std::string input = WritePcd("scene.pcd", WideBoxAndCan());
  const CliRun run = Run({"plan", input, "-o", "plan.json", "--html", "view.html"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_THAT(run.err, HasSubstr("view.html"));
  const std::string page = ReadFile(dir_ / "view.html");
  EXPECT_THAT(page, HasSubstr("<html"));
  EXPECT_THAT(page, HasSubstr("OrbitControls"));
  EXPECT_GT(page.size(), 500000u);  // three.js is inlined
}

TEST_F(CliTest, PlanRejectsBadOptionsWithoutWritingFiles) {
  const std::string input = WritePcd("scene.pcd", WideBoxAndCan());
  const std::vector<std::string> out = {"-o", "plan.json", "--html", "view.html"};
  auto with = [&](std::vector<std::string> args) {
    args.insert(args.begin(), {"plan", input});
    args.insert(args.end(), out.begin(), out.end());
    return args;
  };
  ExpectUsageError(with({"--gripper", "barrett"}), "neither a built-in gripper");
  std::ofstream(dir_ / "bad.yaml") << "max_opening_m: 0.08\nfinger_depth: 0.05\n";
  ExpectUsageError(with({"--gripper", "bad.yaml"}), "unknown key 'finger_depth'");
  fs::remove(dir_ / "bad.yaml");
  ExpectUsageError(with({"--camera-pose", "0", "0", "0", "1", "0", "0"}), "--camera-pose");
  ExpectUsageError(with({"--camera-pose", "0", "0", "0", "0.5", "0", "0", "0"}), "has norm 0.5");
  ExpectUsageError(with({"--top", "-1"}), "--top is -1");
  ExpectUsageError(with({"--friction", "0"}), "friction_coefficient is 0");
  ExpectUsageError(with({"--score", "best"}), "unknown --score 'best'");
  ExpectUsageError(with({"--min-object-points", "0"}), "--min-object-points is 0");
  ExpectUsageError({"plan", "missing.pcd", "-o", "plan.json"}, "missing.pcd");
  ExpectUsageError({"plan", input, "--html", "nodir/view.html"}, "nodir");
  // Fingers too short for the insertion rules: refused before any work, even
  // on a cloud without objects.
  std::ofstream(dir_ / "short.yaml") << "max_opening_m: 0.08\nfinger_depth_m: 0.012\n"
                                        "finger_width_m: 0.02\nfinger_thickness_m: 0.01\n"
                                        "palm_size_m: [0.06, 0.2, 0.06]\n"
                                        "tcp_from_fingertip_m: 0.005\n";
  const std::string empty = WritePcd(
      "far.pcd", {{0.0, 0.0, 0.5}, {0.01, 0.0, 0.5}, {0.0, 0.01, 0.5}, {0.01, 0.01, 0.51}});
  ExpectUsageError({"plan", empty, "--gripper", "short.yaml", "-o", "plan.json"},
                   "its fingers reach only");
  fs::remove(dir_ / "short.yaml");
  // Outputs that are not regular files are refused, never replaced.
  ExpectUsageError({"plan", input, "--html", "/dev/null"}, "not a regular file");
}

}  // namespace
}  // namespace sqgrasp
