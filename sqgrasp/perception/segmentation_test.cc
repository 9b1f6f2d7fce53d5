#include "sqgrasp/perception/segmentation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <random>
#include <stdexcept>

#include "sqgrasp/perception/cloud_io.h"
#include "sqgrasp/synthetic/view.h"

namespace sqgrasp {
namespace {

using Eigen::Vector3d;

SyntheticView Render(const std::vector<Superquadric>& objects, double noise_m, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  // Camera 0.7 m from the scene centre at 45° elevation, looking at it.
  const Eigen::Isometry3d X_WC = LookAtCamera(Vector3d(-0.5, 0.0, 0.5), Vector3d(0, 0, 0.05));
  ViewOptions view;
  view.target_points = 6000 * static_cast<int>(objects.size());
  view.depth_noise_m = noise_m;
  view.include_table_points = true;
  view.table_margin_m = 0.15;
  return RenderView(objects, X_WC, view, rng);
}

// Point IoU of each ground-truth object with the segment that overlaps it most.
std::vector<double> BestIoUs(const SyntheticView& view, const Segmentation& segmentation) {
  std::vector<double> best(view.objects_C.size(), 0.0);
  for (size_t object = 0; object < view.objects_C.size(); ++object) {
    std::map<std::uint32_t, int> overlap;
    int truth = 0;
    for (size_t i = 0; i < view.labels.size(); ++i) {
      if (view.labels[i] != static_cast<int>(object)) continue;
      ++truth;
      if (segmentation.labels[i] >= kFirstObjectLabel) ++overlap[segmentation.labels[i]];
    }
    for (const auto& [label, shared] : overlap) {
      const int predicted =
          static_cast<int>(segmentation.objects[label - kFirstObjectLabel].point_indices.size());
      best[object] = std::max(best[object], shared / double(truth + predicted - shared));
    }
  }
  return best;
}

TEST(SegmentScene, FindsTableAndSeparatedObjectsInBothModes) {
  const std::vector<Superquadric> objects = {
      StandingSuperquadric(0.0, -0.15, Vector3d(0.04, 0.03, 0.05), 0.2, 0.2, 0.3),
      StandingSuperquadric(0.0, 0.0, Vector3d(0.035, 0.035, 0.07), 0.2, 1.0),
      StandingSuperquadric(0.05, 0.15, Vector3d(0.05, 0.04, 0.04), 1.0, 1.0)};
  const SyntheticView view = Render(objects, 0.001, 1);
  for (SegmentationMode mode : {SegmentationMode::kEuclidean, SegmentationMode::kTouching}) {
    SCOPED_TRACE(ToString(mode));
    SegmentationOptions options;
    options.mode = mode;
    const Segmentation segmentation = SegmentScene(view.points_C, Vector3d::Zero(), options);
    ASSERT_EQ(segmentation.status, SegmentationStatus::kOk) << segmentation.message;
    ASSERT_TRUE(segmentation.table.has_value());
    EXPECT_GT(segmentation.table->plane.normal().dot(view.table_C.normal()), 0.999);
    EXPECT_NEAR(segmentation.table->plane.offset(), view.table_C.offset(), 0.003);
    EXPECT_GE(segmentation.table->hull_m.size(), 3u);
    ASSERT_EQ(segmentation.objects.size(), objects.size());
    for (double iou : BestIoUs(view, segmentation)) EXPECT_GT(iou, 0.9);
    // Objects come by decreasing size, labels match their order.
    for (size_t k = 1; k < segmentation.objects.size(); ++k) {
      EXPECT_GE(segmentation.objects[k - 1].point_indices.size(),
                segmentation.objects[k].point_indices.size());
    }
    for (size_t k = 0; k < segmentation.objects.size(); ++k) {
      for (int i : segmentation.objects[k].point_indices) {
        ASSERT_EQ(segmentation.labels[i], kFirstObjectLabel + k);
        ASSERT_TRUE(segmentation.objects[k].bounds.contains(view.points_C[i]));
      }
    }
    // Table points are labelled table.
    int table_points = 0, table_labelled = 0;
    for (size_t i = 0; i < view.labels.size(); ++i) {
      if (view.labels[i] != -1) continue;
      ++table_points;
      table_labelled += segmentation.labels[i] == kTableLabel;
    }
    EXPECT_GT(table_labelled, 0.9 * table_points);
  }
}

TEST(SegmentScene, TouchingModeSplitsTouchingCylindersEuclideanDoesNot) {
  // Two cylinders of different heights side by side, touching along a line:
  // a concave seam. (Flat tops at the same height would join through the
  // coplanar tops near the contact: a documented limit of the method.)
  const std::vector<Superquadric> objects = {
      StandingSuperquadric(0.0, -0.035, Vector3d(0.035, 0.035, 0.06), 0.1, 1.0),
      StandingSuperquadric(0.0, 0.035, Vector3d(0.035, 0.035, 0.045), 0.1, 1.0)};
  const SyntheticView view = Render(objects, 0.001, 2);
  SegmentationOptions options;
  options.mode = SegmentationMode::kEuclidean;
  EXPECT_EQ(SegmentScene(view.points_C, Vector3d::Zero(), options).objects.size(), 1u);
  options.mode = SegmentationMode::kTouching;
  const Segmentation touching = SegmentScene(view.points_C, Vector3d::Zero(), options);
  ASSERT_EQ(touching.objects.size(), 2u);
  for (double iou : BestIoUs(view, touching)) EXPECT_GT(iou, 0.85);
}

TEST(SegmentScene, TouchingModeSplitsStackedBoxes) {
  // A small box standing on a large one: concave where they meet.
  Superquadric bottom = StandingSuperquadric(0.0, 0.0, Vector3d(0.06, 0.05, 0.04), 0.1, 0.1, 0.4);
  Eigen::Isometry3d X_WO = bottom.X_WO();
  X_WO.translation().z() = 0.08 + 0.03;
  const Superquadric top(Vector3d(0.04, 0.03, 0.03), 0.1, 0.1, X_WO);
  const SyntheticView view = Render({bottom, top}, 0.001, 3);
  SegmentationOptions options;
  options.mode = SegmentationMode::kTouching;
  const Segmentation segmentation = SegmentScene(view.points_C, Vector3d::Zero(), options);
  ASSERT_EQ(segmentation.objects.size(), 2u);
  for (double iou : BestIoUs(view, segmentation)) EXPECT_GT(iou, 0.85);
}

TEST(SegmentScene, IsDeterministicForASeedAndStableAcrossSeeds) {
  const SyntheticView view =
      Render({StandingSuperquadric(0.0, 0.0, Vector3d(0.04, 0.04, 0.06), 0.5, 1.0)}, 0.002, 4);
  SegmentationOptions options;
  const Segmentation a = SegmentScene(view.points_C, Vector3d::Zero(), options);
  const Segmentation b = SegmentScene(view.points_C, Vector3d::Zero(), options);
  EXPECT_EQ(a.labels, b.labels);
  ASSERT_TRUE(a.table && b.table);
  EXPECT_EQ(a.table->plane.offset(), b.table->plane.offset());
  options.seed = 99;
  const Segmentation c = SegmentScene(view.points_C, Vector3d::Zero(), options);
  ASSERT_EQ(c.objects.size(), 1u);
  EXPECT_NEAR(c.table->plane.offset(), a.table->plane.offset(), 1e-3);
}

TEST(SegmentScene, DropsObjectsUnderMinimumPointsAndHonoursCropBox) {
  const std::vector<Superquadric> objects = {
      StandingSuperquadric(0.0, -0.18, Vector3d(0.04, 0.04, 0.06), 0.3, 0.3),
      StandingSuperquadric(0.0, 0.18, Vector3d(0.03, 0.03, 0.04), 0.3, 0.3)};
  const SyntheticView view = Render(objects, 0.0, 5);
  SegmentationOptions options;
  const Segmentation all = SegmentScene(view.points_C, Vector3d::Zero(), options);
  ASSERT_EQ(all.objects.size(), 2u);
  const int smaller = static_cast<int>(all.objects[1].point_indices.size());
  options.min_object_points = smaller + 1;
  EXPECT_EQ(SegmentScene(view.points_C, Vector3d::Zero(), options).objects.size(), 1u);

  // A crop box around the first object's bounds, grown to keep the table
  // around it, keeps one object; cropped points are background.
  options = SegmentationOptions();
  const Eigen::AlignedBox3d keep = all.objects[0].bounds;
  options.crop_box =
      CropBox{keep.min() - Vector3d::Constant(0.08), keep.max() + Vector3d::Constant(0.08)};
  const Segmentation cropped = SegmentScene(view.points_C, Vector3d::Zero(), options);
  ASSERT_EQ(cropped.objects.size(), 1u);
  for (size_t i = 0; i < view.points_C.size(); ++i) {
    const Vector3d& p = view.points_C[i];
    const bool outside = (p.array() < options.crop_box->min_m.array()).any() ||
                         (p.array() > options.crop_box->max_m.array()).any();
    if (outside) {
      ASSERT_EQ(cropped.labels[i], kBackgroundLabel);
    }
  }
}

TEST(SegmentScene, NoTableWhenNoPlaneFacesTheSensor) {
  // A plane seen edge-on: every point on the line of sight's plane.
  std::vector<Vector3d> points;
  for (int i = 0; i < 50; ++i) {
    for (int j = 0; j < 50; ++j) points.emplace_back(0.0, 0.01 * i - 0.25, 0.5 + 0.01 * j);
  }
  const Segmentation segmentation = SegmentScene(points, Vector3d::Zero(), {});
  EXPECT_EQ(segmentation.status, SegmentationStatus::kNoTable);
  EXPECT_FALSE(segmentation.table.has_value());
  EXPECT_TRUE(segmentation.objects.empty());
  EXPECT_EQ(segmentation.labels, std::vector<std::uint32_t>(points.size(), kBackgroundLabel));
  EXPECT_EQ(SegmentScene({}, Vector3d::Zero(), {}).status, SegmentationStatus::kNoTable);
  SegmentationOptions far_away;
  far_away.crop_box = CropBox{Vector3d::Constant(10.0), Vector3d::Constant(11.0)};
  const Segmentation cropped = SegmentScene(points, Vector3d::Zero(), far_away);
  EXPECT_EQ(cropped.status, SegmentationStatus::kNoTable);
  EXPECT_NE(cropped.message.find("crop box"), std::string::npos) << cropped.message;
}

TEST(SegmentScene, RejectsBadOptionsAndPointsWithClearMessages) {
  SegmentationOptions options;
  options.voxel_size_m = 0.0;
  try {
    SegmentScene({Vector3d::Zero()}, Vector3d::Zero(), options);
    FAIL() << "expected invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("voxel_size_m"), std::string::npos) << e.what();
  }
  options = SegmentationOptions();
  options.adjacency_m = 2 * options.normal_radius_m;
  EXPECT_THROW(options.Validate(), std::invalid_argument);
  options = SegmentationOptions();
  options.crop_box = CropBox{Vector3d::Constant(1.0), Vector3d::Zero()};
  EXPECT_THROW(options.Validate(), std::invalid_argument);
  EXPECT_THROW(SegmentScene({Vector3d(0, 0, NAN)}, Vector3d::Zero(), {}), std::invalid_argument);
  EXPECT_THROW(ParseSegmentationMode("lccp"), std::invalid_argument);
  EXPECT_EQ(ParseSegmentationMode("touching"), SegmentationMode::kTouching);
}

// Real scan (../shared/data/scans): a shrink-wrapped six-pack of transparent
// bottles, about 1.2 m away. Depth exists only on parts of the three front
// bottles, so neither mode finds six bottles (docs/perception.md); the
// touching mode must at least cut it where Euclidean clustering cannot.
TEST(SegmentScene, SixPackTouchingModeCutsWhatEuclideanKeepsWhole) {
  const std::string path =
      std::string(SQGRASP_SHARED_DATA_DIR) + "/scans/region_growing_rgb_tutorial.pcd";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared data not found: " << path;
  const PointCloud cloud = ReadPointCloud(path);
  SegmentationOptions options;
  // The tabletop workspace: the room behind the table is cut away.
  options.crop_box = CropBox{Vector3d(-1.0, -1.0, 0.0), Vector3d(1.0, 1.0, 1.4)};
  options.mode = SegmentationMode::kEuclidean;
  const Segmentation euclidean = SegmentScene(cloud.points, cloud.sensor_origin, options);
  options.mode = SegmentationMode::kTouching;
  const Segmentation touching = SegmentScene(cloud.points, cloud.sensor_origin, options);
  ASSERT_TRUE(euclidean.table && touching.table);
  EXPECT_LT(touching.table->plane.normal().y(), -0.5);  // the table faces up (-y)
  EXPECT_EQ(euclidean.objects.size(), 1u);
  EXPECT_GE(touching.objects.size(), 2u);
  // The pieces cover what the single Euclidean segment covers.
  size_t covered = 0;
  for (const SceneObject& object : touching.objects) covered += object.point_indices.size();
  EXPECT_GT(covered, 0.9 * euclidean.objects[0].point_indices.size());
}

// A 360-degree scan of a spray can (../shared/data/scans/krylon.pcd) has no
// table. A plane slab through the can's side catches a strip of it, which
// RANSAC takes for the largest plane; the planarity test must refuse it
// because the strip's surface normals turn with the can's curvature.
TEST(SegmentScene, FindsNoTableInAScanOfACanAllRound) {
  const std::string path = std::string(SQGRASP_SHARED_DATA_DIR) + "/scans/krylon.pcd";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared data not found: " << path;
  const PointCloud cloud = ReadPointCloud(path);
  const Segmentation segmentation = SegmentScene(cloud);
  EXPECT_EQ(segmentation.status, SegmentationStatus::kNoTable);
  EXPECT_NE(segmentation.message.find("not flat"), std::string::npos) << segmentation.message;
  EXPECT_TRUE(segmentation.objects.empty());
  // Premise: without the test, the strip is taken for a table.
  SegmentationOptions no_test;
  no_test.table_max_median_tilt_deg = 90.0;
  EXPECT_EQ(SegmentScene(cloud, no_test).status, SegmentationStatus::kOk);
}

// An axis-aligned box in the world frame W (table z = 0).
struct Box {
  Vector3d min_W, max_W;
  std::uint32_t rgb = 0x808080;  // 0x00RRGGBB; the table is 0xc0c0c0
};

// An organised, noise-free depth view of boxes on a 0.6 m square table: a
// 640 x 480 pinhole camera (525 px focal length, about a Kinect's) at eye_W
// looking at target_W. Points are in the camera frame, one per pixel with a
// hit, the pixel index as source index.
PointCloud RenderOrganised(const std::vector<Box>& boxes, const Vector3d& eye_W,
                           const Vector3d& target_W) {
  const Eigen::Isometry3d X_WC = LookAtCamera(eye_W, target_W);
  constexpr int kWidth = 640, kHeight = 480;
  constexpr double kFocal = 525.0;
  PointCloud cloud;
  cloud.width = kWidth;
  cloud.height = kHeight;
  cloud.num_source_points = kWidth * kHeight;
  for (int v = 0; v < kHeight; ++v) {
    for (int u = 0; u < kWidth; ++u) {
      const Vector3d d_C((u - 0.5 * kWidth) / kFocal, (v - 0.5 * kHeight) / kFocal, 1.0);
      const Vector3d d_W = X_WC.linear() * d_C;
      const Vector3d o_W = X_WC.translation();
      double t_hit = std::numeric_limits<double>::infinity();
      std::uint32_t rgb = 0xc0c0c0;
      if (d_W.z() < 0.0) {  // the table
        const double t = -o_W.z() / d_W.z();
        const Vector3d p = o_W + t * d_W;
        if (std::abs(p.x()) < 0.3 && std::abs(p.y()) < 0.3) t_hit = t;
      }
      for (const Box& box : boxes) {  // slab test
        double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
        for (int axis = 0; axis < 3; ++axis) {
          const double a = (box.min_W[axis] - o_W[axis]) / d_W[axis];
          const double b = (box.max_W[axis] - o_W[axis]) / d_W[axis];
          t0 = std::max(t0, std::min(a, b));
          t1 = std::min(t1, std::max(a, b));
        }
        if (t0 <= t1 && t0 < t_hit) {
          t_hit = t0;
          rgb = box.rgb;
        }
      }
      if (!std::isfinite(t_hit)) continue;
      cloud.points.push_back(t_hit * d_C);
      cloud.rgb.push_back(rgb);
      cloud.source_indices.push_back(v * kWidth + u);
    }
  }
  return cloud;
}

// Two boxes of one colour, touching back to front, the back one 4 mm lower:
// seen from the front at 45 degrees, the front box's top edge hides the back
// box's top just behind it, a 5.7 mm jump along the rays. Both tops face up
// (a smooth connection) and the jump is within the adjacency radius, so the
// geometry alone joins them; the depth discontinuity of the pixel grid cuts
// them. An unorganised copy of the same points keeps working (without the
// cue).
TEST(SegmentScene, DepthDiscontinuitiesSplitBoxesBehindOneAnother) {
  const std::vector<Box> boxes = {{Vector3d(-0.06, -0.05, 0.0), Vector3d(0.0, 0.05, 0.060)},
                                  {Vector3d(0.0, -0.05, 0.0), Vector3d(0.06, 0.05, 0.056)}};
  const PointCloud cloud = RenderOrganised(boxes, Vector3d(-0.45, 0.0, 0.5), Vector3d(0, 0, 0.03));
  ASSERT_TRUE(CloudView(cloud).organised());
  SegmentationOptions options;
  options.depth_discontinuities = false;
  const Segmentation without = SegmentScene(cloud, options);
  options.depth_discontinuities = true;
  const Segmentation with = SegmentScene(cloud, options);
  const Segmentation unorganised = SegmentScene(cloud.points, cloud.sensor_origin, options);
  ASSERT_TRUE(without.table && with.table && unorganised.table);
  EXPECT_EQ(without.objects.size(), 1u);  // premise: the geometry alone merges them
  ASSERT_EQ(with.objects.size(), 2u);
  EXPECT_EQ(unorganised.objects.size(), 1u);  // no grid, no cue: the same as without
  // Each segment is one box: its points lie on one side of x = 0.
  for (const SceneObject& object : with.objects) {
    int front = 0;
    for (int i : object.point_indices) {
      const Vector3d p_W =
          LookAtCamera(Vector3d(-0.45, 0.0, 0.5), Vector3d(0, 0, 0.03)) * cloud.points[i];
      front += p_W.x() < 0.0;
    }
    const double share = static_cast<double>(front) / object.point_indices.size();
    EXPECT_TRUE(share > 0.97 || share < 0.03) << share;
  }
}

// Two boxes of the same height side by side, touching face to face: their
// tops and fronts are coplanar, so every connection across the contact is
// smooth or convex and the geometry joins them. One is red, one green: the
// colour cue cuts the connections between the two colours, so each box is
// a segment of its own; the cells straddling the contact have a mixed
// colour and become a thin third segment. A copy without colour keeps
// working (without the cue), and so does one box of two equal halves.
TEST(SegmentScene, ColourSeamsSplitFlushBoxesOfTwoColours) {
  const std::vector<Box> boxes = {
      {Vector3d(-0.04, -0.06, 0.0), Vector3d(0.04, 0.0, 0.05), 0xc02020},
      {Vector3d(-0.04, 0.0, 0.0), Vector3d(0.04, 0.06, 0.05), 0x20a030}};
  const PointCloud cloud = RenderOrganised(boxes, Vector3d(-0.45, 0.0, 0.5), Vector3d(0, 0, 0.03));
  SegmentationOptions options;
  const Segmentation without = SegmentScene(cloud, options);
  options.colour_seams = true;
  const Segmentation with = SegmentScene(cloud, options);
  PointCloud grey = cloud;
  grey.rgb.clear();
  const Segmentation colourless = SegmentScene(grey, options);
  std::vector<Box> one_colour = boxes;
  one_colour[1].rgb = one_colour[0].rgb;
  const Segmentation same = SegmentScene(
      RenderOrganised(one_colour, Vector3d(-0.45, 0.0, 0.5), Vector3d(0, 0, 0.03)), options);
  ASSERT_TRUE(without.table && with.table && colourless.table && same.table);
  EXPECT_EQ(without.objects.size(), 1u);  // premise: the geometry alone joins them
  ASSERT_GE(with.objects.size(), 2u);
  ASSERT_LE(with.objects.size(), 3u);
  EXPECT_EQ(colourless.objects.size(), 1u);
  EXPECT_EQ(same.objects.size(), 1u);
  // The two largest segments are the two boxes: each lies on one side of
  // y = 0 and holds most of its box's points. A third is the thin strip.
  const Eigen::Isometry3d X_WC = LookAtCamera(Vector3d(-0.45, 0.0, 0.5), Vector3d(0, 0, 0.03));
  const size_t total = without.objects[0].point_indices.size();
  int sides = 0;
  for (size_t k = 0; k < 2; ++k) {
    const SceneObject& object = with.objects[k];
    int left = 0;
    for (int i : object.point_indices) left += (X_WC * cloud.points[i]).y() < 0.0;
    const double share = static_cast<double>(left) / object.point_indices.size();
    EXPECT_TRUE(share > 0.97 || share < 0.03) << share;
    sides += share > 0.5 ? 1 : 2;
    EXPECT_GT(object.point_indices.size(), 0.4 * total) << k;
  }
  EXPECT_EQ(sides, 3);  // one of each
  if (with.objects.size() == 3) {
    EXPECT_LT(with.objects[2].point_indices.size(), 0.1 * total);
  }
}

TEST(LabelsPerFilePoint, SpreadsLabelsAndChecksIndices) {
  EXPECT_EQ(LabelsPerFilePoint({2, 1}, {3, 0}, 5), (std::vector<std::uint32_t>{1, 0, 0, 2, 0}));
  EXPECT_THROW(LabelsPerFilePoint({2}, {0, 1}, 5), std::invalid_argument);
  EXPECT_THROW(LabelsPerFilePoint({2}, {5}, 5), std::invalid_argument);
}

}  // namespace
}  // namespace sqgrasp
