#include "sqgrasp/fitting/fit.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <random>
#include <stdexcept>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/geometry/metrics.h"
#include "sqgrasp/geometry/sampling.h"
#include "sqgrasp/perception/cloud_io.h"
#include "sqgrasp/synthetic/view.h"

namespace sqgrasp {
namespace {

using Eigen::Vector3d;
using testing::HasSubstr;
using testing::ThrowsMessage;

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// IoU of default fits on `n` rendered single views (seeded).
std::vector<double> SingleViewIous(int n, double noise, double outliers, unsigned seed,
                                   FitOptions options = {}) {
  std::mt19937_64 rng(seed);
  std::vector<double> ious;
  for (int i = 0; i < n; ++i) {
    const Superquadric object = RandomRestingSuperquadric(rng);
    ViewOptions view_options;
    view_options.depth_noise_m = noise;
    view_options.outlier_fraction = outliers;
    const SyntheticView view =
        RenderView({object}, RandomCameraPose(rng, object.center_W()), view_options, rng);
    options.table = view.table_C;
    ious.push_back(
        VolumetricIoU(view.objects_C[0], FitSuperquadric(view.points_C, options).superquadric));
  }
  return ious;
}

TEST(FitSuperquadric, RecoversCompleteNoiselessShapes) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> axis(0.02, 0.12), exponent(0.2, 1.8), angle(-kPi, kPi);
  int good = 0;
  const int n = 20;
  for (int i = 0; i < n; ++i) {
    Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
    X_WO.linear() =
        Eigen::AngleAxisd(angle(rng), Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
    X_WO.translation() = Vector3d(0.1, -0.2, 0.7);
    const Superquadric truth(Vector3d(axis(rng), axis(rng), axis(rng)), exponent(rng),
                             exponent(rng), X_WO);
    FitOptions options;
    options.mirror = MirrorMode::kNone;
    const FitResult fit = FitSuperquadric(SampleEqualDistance(truth, 0.006), options);
    const double iou = VolumetricIoU(truth, fit.superquadric);
    good += iou > 0.95;
    EXPECT_LT(fit.summary.rms_radial_m, 2e-3);
  }
  // Complete clouds pin every parameter; a rare start in the wrong basin is tolerated.
  EXPECT_GE(good, n - 1);
}

TEST(FitSuperquadric, SingleNoisyViewsOnATableAreAccurate) {
  // A regression guard on 24 views; the benchmark (README) holds the targets.
  const std::vector<double> ious = SingleViewIous(24, 0.002, 0.0, 5);
  EXPECT_GT(Median(ious), 0.93);
  EXPECT_GE(std::count_if(ious.begin(), ious.end(), [](double v) { return v > 0.8; }), 19);
}

TEST(FitSuperquadric, TenPercentOutliersDoNotWreckTheFit) {
  const std::vector<double> ious = SingleViewIous(16, 0.002, 0.1, 6);
  EXPECT_GT(Median(ious), 0.9);
  FitOptions plain;
  plain.loss_scale_m = 0.0;
  plain.outlier_min_neighbors = 0;
  // Without the robust loss and the density filter the same views fit worse.
  EXPECT_LT(Median(SingleViewIous(16, 0.002, 0.1, 6, plain)), Median(ious));
}

TEST(FitSuperquadric, RecoversAnObjectLyingOnItsSide) {
  // A cylinder whose axis (a3) is horizontal: a1 is vertical.
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  X_WO.linear() = Eigen::AngleAxisd(kPi / 2, Vector3d::UnitY()).toRotationMatrix() *
                  Eigen::AngleAxisd(0.3, Vector3d::UnitZ()).toRotationMatrix();
  X_WO.translation() = Vector3d(0, 0, 0.035);
  const Superquadric object(Vector3d(0.035, 0.035, 0.09), 0.2, 1.0, X_WO);
  ASSERT_NEAR(object.Support(-Vector3d::UnitZ()), 0.0, 1e-9);
  std::mt19937_64 rng(3);
  Eigen::Isometry3d X_WC = RandomCameraPose(rng, object.center_W());
  ViewOptions view_options;
  view_options.depth_noise_m = 0.002;
  const SyntheticView view = RenderView({object}, X_WC, view_options, rng);
  FitOptions options;
  options.table = view.table_C;
  const FitResult fit = FitSuperquadric(view.points_C, options);
  EXPECT_GT(VolumetricIoU(view.objects_C[0], fit.superquadric), 0.85);
  // The fitted model rests on the table: its lowest point p (n·p = −h(−n)) is on the plane.
  EXPECT_NEAR(view.table_C.offset() - fit.superquadric.Support(-view.table_C.normal()), 0.0, 2e-3);
}

TEST(FitSuperquadric, BboxMirroringCollapsesDepthAsReported) {
  // DESIGN.md §7: the original's reflection through the visible points' box
  // centre loses the object's depth; the estimated centre does not.
  FitOptions bbox;
  bbox.mirror = MirrorMode::kBoundingBox;
  EXPECT_LT(Median(SingleViewIous(12, 0.002, 0.0, 8, bbox)),
            Median(SingleViewIous(12, 0.002, 0.0, 8)) - 0.2);
}

TEST(FitSuperquadric, ShapeModeKeepsTheTableAlignedPose) {
  std::mt19937_64 rng(4);
  const Superquadric object(Vector3d(0.04, 0.03, 0.05), 0.3, 0.3,
                            Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.05)));
  ViewOptions view_options;
  const SyntheticView view =
      RenderView({object}, RandomCameraPose(rng, object.center_W()), view_options, rng);
  FitOptions options;
  options.table = view.table_C;
  options.mode = FitMode::kShape;
  const FitResult fit = FitSuperquadric(view.points_C, options);
  // One canonical axis is exactly the table normal.
  const Eigen::Matrix3d R = fit.superquadric.X_WO().linear();
  EXPECT_NEAR((R.transpose() * view.table_C.normal()).cwiseAbs().maxCoeff(), 1.0, 1e-9);
  EXPECT_GT(VolumetricIoU(view.objects_C[0], fit.superquadric), 0.5);
}

TEST(FitSuperquadric, EnforcesExponentBoundsInTheSolver) {
  const Superquadric pinched(Vector3d(0.05, 0.05, 0.05), 1.9, 1.9);
  FitOptions options;
  options.mirror = MirrorMode::kNone;
  options.max_exponent = 1.5;
  const FitResult fit = FitSuperquadric(SampleEqualDistance(pinched, 0.005), options);
  EXPECT_LE(fit.superquadric.e1(), 1.5);
  EXPECT_LE(fit.superquadric.e2(), 1.5);
  EXPECT_GE(fit.superquadric.e1(), options.min_exponent);
}

TEST(FitSuperquadric, IsDeterministicAndReportsASummary) {
  std::mt19937_64 rng(9);
  const Superquadric object = RandomRestingSuperquadric(rng);
  const SyntheticView view =
      RenderView({object}, RandomCameraPose(rng, object.center_W()), ViewOptions{}, rng);
  FitOptions options;
  options.table = view.table_C;
  const FitResult a = FitSuperquadric(view.points_C, options);
  const FitResult b = FitSuperquadric(view.points_C, options);
  EXPECT_EQ(a.superquadric.semi_axes(), b.superquadric.semi_axes());
  EXPECT_EQ(a.superquadric.center_W(), b.superquadric.center_W());
  EXPECT_NE(a.summary.termination, FitTermination::kFailed);
  EXPECT_GT(a.summary.iterations, 0);
  EXPECT_GT(a.summary.time_ms, 0.0);
  EXPECT_EQ(a.summary.num_points + a.summary.num_outliers_removed,
            static_cast<int>(view.points_C.size()));
  EXPECT_LT(a.summary.rms_radial_m, 0.003);
}

TEST(FitSuperquadric, RejectsBadInputWithClearMessages) {
  std::vector<Vector3d> three = {{0, 0, 1}, {0.01, 0, 1}, {0, 0.01, 1}};
  EXPECT_THAT([&] { FitSuperquadric(three); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("cloud has 3 finite points; at least 10 are needed")));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<Vector3d> nans(50, Vector3d(nan, nan, nan));
  EXPECT_THAT([&] { FitSuperquadric(nans); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("cloud has 0 finite points")));
  std::vector<Vector3d> line;
  for (int i = 0; i < 50; ++i) line.push_back(Vector3d(0.01 * i, 0.02 * i, 1.0 + 0.005 * i));
  EXPECT_THAT([&] { FitSuperquadric(line); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("collinear")));
  std::vector<Vector3d> cloud =
      SampleEqualDistance(Superquadric(Vector3d(0.03, 0.03, 0.03), 1, 1), 0.005);
  FitOptions below;
  below.table = Plane(Vector3d::UnitZ(), -1.0);  // every point is below z = 1
  EXPECT_THAT([&] { FitSuperquadric(cloud, below); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("lie above the table plane")));
  FitOptions bad;
  bad.max_exponent = 3.0;
  EXPECT_THAT([&] { FitSuperquadric(cloud, bad); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("FitSuperquadric(): FitOptions: max_exponent is 3; it must be")));
}

TEST(FitOptions, ValidateThrowsNamingTheFieldAndValue) {
  EXPECT_NO_THROW(FitOptions().Validate());
  FitOptions options;
  options.num_finalists = 0;
  EXPECT_THAT([&] { options.Validate(); }, ThrowsMessage<std::invalid_argument>(
                                               "FitOptions: num_finalists is 0; it must be >= 1."));
  options = FitOptions();
  options.loss_scale_m = std::nan("");
  EXPECT_THAT([&] { options.Validate(); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("loss_scale_m is nan")));
  options = FitOptions();
  options.min_semi_axis_m = 2.0;  // above max_semi_axis_m
  EXPECT_THAT([&] { options.Validate(); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("min_semi_axis_m is 2")));
}

TEST(FitSuperquadric, ANumericalFailureIsReportedInTheSummaryNotThrown) {
  // Points so far out that every residual overflows: no start can be solved.
  std::vector<Vector3d> far;
  for (const Vector3d& p :
       SampleEqualDistance(Superquadric(Vector3d(0.03, 0.04, 0.05), 1, 1), 0.005)) {
    far.push_back(1e160 * (p + Vector3d(0.0, 0.0, 1.0)));
  }
  FitResult fit{Superquadric(Vector3d::Constant(0.01), 1, 1), {}};
  ASSERT_NO_THROW(fit = FitSuperquadric(far));
  EXPECT_EQ(fit.summary.termination, FitTermination::kFailed);
  EXPECT_THAT(fit.summary.message, HasSubstr("no valid start"));
  EXPECT_GE(fit.summary.num_points, 10);
  EXPECT_EQ(fit.summary.num_points + fit.summary.num_outliers_removed,
            static_cast<int>(far.size()));
}

TEST(FitSuperquadric, KrylonScanFitsTheSprayCan) {
  const std::string path = std::string(SQGRASP_SHARED_DATA_DIR) + "/scans/krylon.pcd";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared data not found: " << path;
  const PointCloud cloud = ReadPointCloud(path);
  FitOptions options;
  options.mirror = MirrorMode::kNone;  // a complete 360-degree scan
  options.sensor_origin = cloud.sensor_origin;
  const FitResult fit = FitSuperquadric(cloud.points, options);
  // The two closest semi-axes are the can's radius, the third its half-height.
  Vector3d a = fit.superquadric.semi_axes();
  std::sort(a.data(), a.data() + 3);
  const bool long_axis = (a[2] - a[1]) > (a[1] - a[0]);
  const double radius = long_axis ? 0.5 * (a[0] + a[1]) : 0.5 * (a[1] + a[2]);
  const double height = 2 * (long_axis ? a[2] : a[0]);
  // The data README gives radius ~27.5 mm and height ~105 mm (issue: ±1.5, ±3 mm).
  EXPECT_NEAR(radius, 0.0275, 0.0015) << fit.superquadric.semi_axes().transpose();
  EXPECT_NEAR(height, 0.105, 0.003) << fit.superquadric.semi_axes().transpose();
}

}  // namespace
}  // namespace sqgrasp
