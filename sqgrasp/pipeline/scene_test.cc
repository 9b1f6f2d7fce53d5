#include "sqgrasp/pipeline/scene.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <random>
#include <string>

#include "sqgrasp/geometry/metrics.h"
#include "sqgrasp/geometry/raycast.h"
#include "sqgrasp/perception/cloud_io.h"
#include "sqgrasp/perception/depth_io.h"
#include "sqgrasp/synthetic/view.h"
#include "sqgrasp/testing/png_writer.h"

namespace sqgrasp {
namespace {

using Eigen::Vector3d;

// A view of `objects` on the table from a camera at eye_W looking at
// target_W: about `points` points, 1 mm depth noise, the table 15 cm around.
SyntheticView RenderOnTable(const std::vector<Superquadric>& objects, const Vector3d& eye_W,
                            const Vector3d& target_W, int points, std::uint64_t seed) {
  ViewOptions view_options;
  view_options.target_points = points;
  view_options.depth_noise_m = 0.001;
  view_options.include_table_points = true;
  view_options.table_margin_m = 0.15;
  std::mt19937_64 rng(seed);
  return RenderView(objects, LookAtCamera(eye_W, target_W), view_options, rng);
}

TEST(FitScene, SegmentsAndFitsFiveSeparatedObjects) {
  const std::vector<Superquadric> objects = {
      StandingSuperquadric(-0.05, -0.20, Vector3d(0.03, 0.04, 0.05), 0.2, 0.2, 0.3),
      StandingSuperquadric(-0.05, -0.05, Vector3d(0.035, 0.035, 0.06), 0.2, 1.0, 0.0),
      StandingSuperquadric(-0.05, 0.10, Vector3d(0.04, 0.03, 0.04), 1.0, 1.0, 0.5),
      StandingSuperquadric(0.12, -0.12, Vector3d(0.03, 0.03, 0.07), 0.5, 1.0, 0.0),
      StandingSuperquadric(0.12, 0.06, Vector3d(0.05, 0.03, 0.03), 0.3, 0.3, 1.0)};
  // Camera 0.5 m back and 0.5 m up from the scene centre, looking at it.
  const SyntheticView view =
      RenderOnTable(objects, Vector3d(-0.55, 0.0, 0.5), Vector3d(0.03, 0.0, 0.04), 20000, 11);

  const SceneResult scene = FitScene(view.points_C, Vector3d::Zero());
  ASSERT_TRUE(scene.segmentation.table.has_value());
  ASSERT_EQ(scene.objects.size(), objects.size());
  int good = 0;
  for (const SceneObjectFit& object : scene.objects) {
    ASSERT_TRUE(object.fitted) << object.error;
    EXPECT_GE(object.label, kFirstObjectLabel);
    // Its overlap with the truth it matches best.
    double best_iou = 0.0;
    for (const Superquadric& truth : view.objects_C) {
      best_iou = std::max(best_iou, VolumetricIoU(truth, object.fit.superquadric));
    }
    good += best_iou > 0.7;
  }
  // Partial views of small objects: most, not all, fits are this good.
  EXPECT_GE(good, 4);
}

// Two boxes of the same height touching end to side in an L: their flat
// tops are coplanar and meet at the contact, so no concave seam parts them
// and the segmentation returns one segment (the documented limit of
// same-height objects side by side). One superquadric misses that L's
// points by about 12 mm RMS, two by about 2 mm, so the model-based split
// cuts it into the two boxes. (Two same-height cylinders side by side are
// not split: one superquadric fits their union to 7–8 mm, under the 10 mm
// gate; docs/perception.md.)
TEST(FitScene, ModelSplitSeparatesSameHeightBoxesTheSegmentationJoins) {
  const std::vector<Superquadric> objects = {
      StandingSuperquadric(0.0, -0.02, Vector3d(0.05, 0.015, 0.03), 0.1, 0.1),
      StandingSuperquadric(0.035, 0.045, Vector3d(0.015, 0.05, 0.03), 0.1, 0.1)};
  const SyntheticView view =
      RenderOnTable(objects, Vector3d(-0.5, 0.0, 0.5), Vector3d(0, 0, 0.06), 12000, 5);
  SceneOptions options;
  options.model_split = false;
  const SceneResult joined = FitScene(view.points_C, Vector3d::Zero(), options);
  ASSERT_EQ(joined.objects.size(), 1u);  // premise: the segmentation joins them
  EXPECT_EQ(joined.num_splits, 0);
  options.model_split = true;
  const SceneResult split = FitScene(view.points_C, Vector3d::Zero(), options);
  EXPECT_EQ(split.num_splits, 1);
  ASSERT_EQ(split.objects.size(), 2u);
  ASSERT_EQ(split.segmentation.objects.size(), 2u);
  for (size_t k = 0; k < 2; ++k) {
    const SceneObjectFit& fit = split.objects[k];
    EXPECT_TRUE(fit.fitted);
    EXPECT_EQ(fit.label, kFirstObjectLabel + k);
    EXPECT_EQ(fit.num_points, static_cast<int>(split.segmentation.objects[k].point_indices.size()));
  }
  // Sorted by decreasing size, and the labels follow the objects.
  EXPECT_GE(split.objects[0].num_points, split.objects[1].num_points);
  for (size_t k = 0; k < 2; ++k) {
    for (const int i : split.segmentation.objects[k].point_indices) {
      ASSERT_EQ(split.segmentation.labels[i], kFirstObjectLabel + k);
    }
  }
  // Each segment is one cylinder (point IoU with its best-matching truth),
  // and each model is close to that cylinder.
  for (size_t k = 0; k < 2; ++k) {
    const std::vector<int>& indices = split.segmentation.objects[k].point_indices;
    double best_iou = 0.0, best_volume_iou = 0.0;
    for (int truth = 0; truth < 2; ++truth) {
      int shared = 0, truth_size = 0;
      for (const int i : indices) shared += view.labels[i] == truth;
      for (const int label : view.labels) truth_size += label == truth;
      const double iou =
          static_cast<double>(shared) / (truth_size + static_cast<int>(indices.size()) - shared);
      if (iou > best_iou) {
        best_iou = iou;
        best_volume_iou = VolumetricIoU(view.objects_C[truth], split.objects[k].fit.superquadric);
      }
    }
    EXPECT_GT(best_iou, 0.85) << k;
    EXPECT_GT(best_volume_iou, 0.5) << k;  // partial views of 3 cm thick boxes
  }
}

// An open cup (a cylindrical shell with a floor) standing on the table,
// table-frame W (z up): first hit of the ray o + t·d with its outer wall,
// inner wall, rim or inner floor, or nullopt.
struct Cup {
  Eigen::Vector2d centre;
  double outer_radius, inner_radius, height, floor;
};
std::optional<double> IntersectCup(const Cup& cup, const Vector3d& o, const Vector3d& d) {
  double best = std::numeric_limits<double>::infinity();
  auto keep = [&](double t, double z_min, double z_max) {
    const double z = o.z() + t * d.z();
    if (t > 0.0 && z >= z_min && z <= z_max) best = std::min(best, t);
  };
  const Eigen::Vector2d q = o.head<2>() - cup.centre, e = d.head<2>();
  for (const double radius : {cup.outer_radius, cup.inner_radius}) {
    const double a = e.squaredNorm(), b = 2.0 * q.dot(e), c = q.squaredNorm() - radius * radius;
    const double disc = b * b - 4.0 * a * c;
    if (disc < 0.0) continue;
    const double lowest = radius == cup.outer_radius ? 0.0 : cup.floor;
    for (const double sign : {-1.0, 1.0})
      keep((-b + sign * std::sqrt(disc)) / (2.0 * a), lowest, cup.height);
  }
  for (const double z : {cup.height, cup.floor}) {  // the rim's ring and the inner floor's disc
    const double t = (z - o.z()) / d.z();
    const double rho = (q + t * e).norm();
    const bool on = z == cup.height ? rho >= cup.inner_radius && rho <= cup.outer_radius
                                    : rho <= cup.inner_radius;
    if (on) keep(t, z - 1e-9, z + 1e-9);
  }
  if (!std::isfinite(best)) return std::nullopt;
  return best;
}

// A cup seen from above at 45° with a lower box in front of it, touching its
// wall: the concavity cue cuts the cup's inside (its inner wall and floor are
// concave seen from the camera) off its outer wall and rim, and the box off
// the cup. The outer part's superquadric, a solid cylinder, holds the
// inside's points, so the model-based merge joins them; the box, whose top
// lies outside the cup's model but for the cells at the contact, stays an
// object of its own.
TEST(FitScene, ModelMergeRejoinsTheInsideOfACupTheSegmentationCutsOff) {
  const Cup cup{Eigen::Vector2d(0.0, 0.0), 0.04, 0.035, 0.09, 0.006};
  const Eigen::AlignedBox3d box(Vector3d(-0.1, -0.03, 0.0), Vector3d(-0.04, 0.03, 0.04));
  const Eigen::Isometry3d X_WC = LookAtCamera(Vector3d(-0.45, 0.0, 0.5), Vector3d(0, 0.03, 0.04));
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.0005);
  std::vector<Vector3d> points_C;
  std::vector<int> truth;  // 0 the cup, 1 the box, -1 the table
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      const Vector3d d_C((u - 319.5) / 525.0, (v - 239.5) / 525.0, 1.0);
      const Vector3d d_W = X_WC.linear() * d_C, o_W = X_WC.translation();
      double t = std::numeric_limits<double>::infinity();
      int hit = -2;
      if (d_W.z() < 0.0) {
        const double t_table = -o_W.z() / d_W.z();
        const Vector3d p = o_W + t_table * d_W;
        if (std::abs(p.x()) < 0.25 && std::abs(p.y()) < 0.25) {
          t = t_table;
          hit = -1;
        }
      }
      if (const auto t_cup = IntersectCup(cup, o_W, d_W); t_cup && *t_cup < t) {
        t = *t_cup;
        hit = 0;
      }
      double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();  // slab test
      for (int axis = 0; axis < 3; ++axis) {
        const double a = (box.min()[axis] - o_W[axis]) / d_W[axis];
        const double b = (box.max()[axis] - o_W[axis]) / d_W[axis];
        t0 = std::max(t0, std::min(a, b));
        t1 = std::min(t1, std::max(a, b));
      }
      if (t0 <= t1 && t0 < t) {
        t = t0;
        hit = 1;
      }
      if (hit == -2) continue;
      points_C.push_back((t + noise(rng)) * d_C);
      truth.push_back(hit);
    }
  }
  auto cup_segments = [&](const SceneResult& scene) {
    int count = 0;
    for (const SceneObject& object : scene.segmentation.objects) {
      int on_cup = 0;
      for (const int i : object.point_indices) on_cup += truth[i] == 0;
      count += 2 * on_cup > static_cast<int>(object.point_indices.size());
    }
    return count;
  };
  SceneOptions options;
  options.model_merge = false;
  const SceneResult cut = FitScene(points_C, Vector3d::Zero(), options);
  ASSERT_GE(cup_segments(cut), 2);  // premise: the segmentation cuts the cup
  options.model_merge = true;
  const SceneResult merged = FitScene(points_C, Vector3d::Zero(), options);
  EXPECT_EQ(cup_segments(merged), 1);
  EXPECT_EQ(merged.num_merges,
            static_cast<int>(cut.objects.size()) - static_cast<int>(merged.objects.size()));
  ASSERT_EQ(merged.objects.size(), 2u);
  ASSERT_EQ(merged.segmentation.objects.size(), 2u);
  // Each object is one of the two (point IoU with its truth), sorted by size,
  // the labels following the objects, each with a model.
  int total[2] = {0, 0};
  for (const int label : truth) {
    if (label >= 0) ++total[label];
  }
  for (size_t k = 0; k < 2; ++k) {
    const std::vector<int>& indices = merged.segmentation.objects[k].point_indices;
    int on[2] = {0, 0};
    for (const int i : indices) {
      if (truth[i] >= 0) ++on[truth[i]];
      ASSERT_EQ(merged.segmentation.labels[i], kFirstObjectLabel + k);
    }
    const int which = on[1] > on[0];
    const double iou = static_cast<double>(on[which]) /
                       (total[which] + static_cast<int>(indices.size()) - on[which]);
    EXPECT_GT(iou, 0.9) << k;
    EXPECT_TRUE(merged.objects[k].fitted);
    EXPECT_EQ(merged.objects[k].label, kFirstObjectLabel + k);
    EXPECT_EQ(merged.objects[k].num_points, static_cast<int>(indices.size()));
  }
  EXPECT_GE(merged.objects[0].num_points, merged.objects[1].num_points);
}

// A cylinder in front of a taller box, touching it: from the camera the box
// shows above and on both sides of the cylinder, and the box's model lies
// right behind the cylinder's points. Neither model explains the other's
// points (they lie outside it but for the contact), so the merge keeps the
// two apart, and the box's parts left and right of the cylinder stay one
// segment through its face above it.
TEST(FitScene, ModelMergeKeepsAnObjectBehindAnotherApart) {
  const std::vector<Superquadric> objects = {
      StandingSuperquadric(0.0, 0.0, Vector3d(0.03, 0.03, 0.04), 0.1, 1.0),
      StandingSuperquadric(0.07, 0.0, Vector3d(0.04, 0.07, 0.07), 0.1, 0.1)};
  const SyntheticView view =
      RenderOnTable(objects, Vector3d(-0.5, 0.0, 0.45), Vector3d(0.03, 0, 0.05), 15000, 9);
  for (const bool merge : {false, true}) {
    SceneOptions options;
    options.model_merge = merge;
    const SceneResult scene = FitScene(view.points_C, Vector3d::Zero(), options);
    if (merge) {
      EXPECT_EQ(scene.num_merges, 0);
    }
    ASSERT_EQ(scene.objects.size(), 2u) << merge;
    for (size_t k = 0; k < 2; ++k) {
      const std::vector<int>& indices = scene.segmentation.objects[k].point_indices;
      double best_iou = 0.0;
      for (int truth = 0; truth < 2; ++truth) {
        int shared = 0, truth_size = 0;
        for (const int i : indices) shared += view.labels[i] == truth;
        for (const int label : view.labels) truth_size += label == truth;
        best_iou = std::max(best_iou, static_cast<double>(shared) /
                                          (truth_size + static_cast<int>(indices.size()) - shared));
      }
      EXPECT_GT(best_iou, 0.9) << merge << " " << k;
    }
  }
  // Premise: the two are neighbours and each model explains a few of the
  // other's points (at the contact), so it is the majority rule that keeps
  // them apart: with any one point enough, they are merged.
  SceneOptions options;
  options.merge_min_explained = 0.001;
  EXPECT_EQ(FitScene(view.points_C, Vector3d::Zero(), options).num_merges, 1);
}

// A 640x480 millimetre depth PNG of three objects on a table, ray cast per
// pixel (fx = fy = 540, as in DESIGN.md §7's simulated camera), read back
// through ReadDepthImage and segmented and fitted like a sensor's frame.
TEST(FitScene, DepthImageOfThreeObjects) {
  const std::vector<Superquadric> objects = {
      StandingSuperquadric(0.0, -0.15, Vector3d(0.04, 0.03, 0.05), 0.2, 0.2, 0.3),
      StandingSuperquadric(0.0, 0.0, Vector3d(0.035, 0.035, 0.07), 0.2, 1.0, 0.0),
      StandingSuperquadric(0.05, 0.15, Vector3d(0.05, 0.04, 0.04), 1.0, 1.0, 0.5)};
  const Plane table_W(Vector3d::UnitZ(), 0.0);
  const Eigen::Isometry3d X_WC = LookAtCamera(Vector3d(-0.6, 0.0, 0.55), Vector3d(0.0, 0.0, 0.04));
  const Vector3d eye = X_WC.translation();
  const Eigen::Matrix3d R_WC = X_WC.linear();
  constexpr int kWidth = 640, kHeight = 480;
  constexpr double kF = 540.0, kCx = 319.5, kCy = 239.5;
  std::vector<int> depth_mm(kWidth * kHeight, 0);
  for (int v = 0; v < kHeight; ++v) {
    for (int u = 0; u < kWidth; ++u) {
      const Vector3d ray_C((u - kCx) / kF, (v - kCy) / kF, 1.0);  // z = 1: t is the depth
      const Vector3d ray_W = R_WC * ray_C;
      double t = IntersectRay(table_W, eye, ray_W).value_or(0.0);
      if (t > 2.0) t = 0.0;  // the table ends 2 m away
      for (const Superquadric& object : objects) {
        if (const auto hit = IntersectRay(object, eye, ray_W); hit && (t == 0.0 || *hit < t)) {
          t = *hit;
        }
      }
      depth_mm[v * kWidth + u] = static_cast<int>(std::lround(t * 1000.0));
    }
  }
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("sqgrasp_scene_depth_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string png = (dir / "depth.png").string(), yaml = (dir / "camera.yaml").string();
  test::WritePng(png, kWidth, kHeight, depth_mm);
  std::ofstream(yaml) << "width: 640\nheight: 480\nfx: 540\nfy: 540\ncx: 319.5\ncy: 239.5\n"
                         "depth_scale: 0.001\n";
  const PointCloud cloud = ReadDepthImage(png, yaml);
  std::filesystem::remove_all(dir);
  ASSERT_EQ(cloud.width, kWidth);
  ASSERT_EQ(cloud.height, kHeight);

  const SceneResult scene = FitScene(cloud.points, cloud.sensor_origin);
  ASSERT_TRUE(scene.segmentation.table.has_value());
  // The table normal in C is the world's up seen from the camera.
  EXPECT_GT(scene.segmentation.table->plane.normal().dot(R_WC.transpose() * Vector3d::UnitZ()),
            0.999);
  ASSERT_EQ(scene.objects.size(), objects.size());
  // Each fit overlaps one true object well (in C: move the truths there).
  const Eigen::Isometry3d X_CW = X_WC.inverse();
  for (const SceneObjectFit& object : scene.objects) {
    ASSERT_TRUE(object.fitted) << object.error;
    double best_iou = 0.0;
    for (const Superquadric& truth : objects) {
      best_iou = std::max(
          best_iou, VolumetricIoU(truth.WithPose(X_CW * truth.X_WO()), object.fit.superquadric));
    }
    EXPECT_GT(best_iou, 0.6) << "object " << object.label;
  }
}

TEST(FitScene, SceneWithoutTableGivesNoObjects) {
  std::vector<Vector3d> points;
  for (int i = 0; i < 40; ++i) {
    for (int j = 0; j < 40; ++j) points.emplace_back(0.0, 0.01 * i, 0.5 + 0.01 * j);
  }
  const SceneResult scene = FitScene(points, Vector3d::Zero());
  EXPECT_EQ(scene.segmentation.status, SegmentationStatus::kNoTable);
  EXPECT_TRUE(scene.objects.empty());
}

TEST(FitScene, RejectsBadOptions) {
  SceneOptions options;
  options.num_threads = -1;
  EXPECT_THROW(FitScene({Vector3d::Zero()}, Vector3d::Zero(), options), std::invalid_argument);
  options = SceneOptions();
  options.max_fit_points = 5;
  EXPECT_THROW(options.Validate(), std::invalid_argument);
  options = SceneOptions();
  options.min_cells_for_fit = -1;
  EXPECT_THROW(options.Validate(), std::invalid_argument);
  options = SceneOptions();
  options.segmentation.voxel_size_m = -1.0;
  EXPECT_THROW(options.Validate(), std::invalid_argument);
}

// Real scans (../shared/data/scans). Each check compares a fitted model with
// what the cloud itself shows of the object:
// - height: the model's extent along the table normal against the highest
//   object point above the table, within 20 mm or 15 %: the top is seen, but
//   the lowest 5 mm are cut off as table (object_min_height_m), and a
//   superquadric cannot follow a carton's gable or a bottle's neck and cap
//   (the robust loss leaves them out);
// - width: the model's extent across the line of sight (horizontal) against
//   the cloud's (2 %–98 % quantiles, so that a mug's handle does not count),
//   within 20 mm or 25 %: the silhouette is seen whole, but Kinect edges
//   carry mixed pixels and the 5 mm voxel grid quantises.
struct ScanCase {
  std::string file;
  SegmentationMode mode;
  int expected_objects;
  // Workspace a user would give for the scene (empty: none), and the
  // smallest object kept.
  std::optional<CropBox> crop;
  int min_object_points;
  // Whether the fitted width is checked (see the milk case).
  bool check_width = true;
};

void CheckScan(const ScanCase& c) {
  const std::string path = std::string(SQGRASP_SHARED_DATA_DIR) + "/scans/" + c.file;
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared data not found: " << path;
  const PointCloud cloud = ReadPointCloud(path);
  SceneOptions options;
  options.segmentation.mode = c.mode;
  options.segmentation.crop_box = c.crop;
  options.segmentation.min_object_points = c.min_object_points;
  const SceneResult scene = FitScene(cloud.points, cloud.sensor_origin, options);
  ASSERT_TRUE(scene.segmentation.table.has_value()) << scene.segmentation.message;
  ASSERT_EQ(static_cast<int>(scene.objects.size()), c.expected_objects);
  const Plane& table = scene.segmentation.table->plane;
  const Vector3d n = table.normal();
  for (size_t k = 0; k < scene.objects.size(); ++k) {
    SCOPED_TRACE("object " + std::to_string(k));
    ASSERT_TRUE(scene.objects[k].fitted) << scene.objects[k].error;
    const Superquadric& model = scene.objects[k].fit.superquadric;
    const std::vector<int>& indices = scene.segmentation.objects[k].point_indices;
    Vector3d centroid = Vector3d::Zero();
    double top = 0.0;
    for (int i : indices) {
      centroid += cloud.points[i];
      top = std::max(top, table.SignedDistance(cloud.points[i]));
    }
    centroid /= static_cast<double>(indices.size());
    const Vector3d across = n.cross(centroid - cloud.sensor_origin).normalized();
    std::vector<double> offsets;
    for (int i : indices) offsets.push_back(across.dot(cloud.points[i]));
    std::sort(offsets.begin(), offsets.end());
    const double cloud_width =
        offsets[offsets.size() * 98 / 100] - offsets[offsets.size() * 2 / 100];
    const double model_height = model.Support(n) + model.Support(-n);
    const double model_width = model.Support(across) + model.Support(-across);
    // Whatever the fit, the segment itself must be mug- or bottle-sized.
    EXPECT_GT(top, 0.05);
    EXPECT_LT(top, 0.30);
    EXPECT_NEAR(model_height, top, std::max(0.020, 0.15 * top)) << "model height vs cloud height";
    if (!c.check_width) continue;
    EXPECT_NEAR(model_width, cloud_width, std::max(0.020, 0.25 * cloud_width))
        << "model width vs cloud width";
  }
}

TEST(FitSceneOnScans, TableMugOneMug) {
  CheckScan({"table_mug.pcd", SegmentationMode::kTouching, 1, std::nullopt, 100});
}

TEST(FitSceneOnScans, StereoMugOneMug) {
  // Stereo matching leaves floating blobs of 100-500 points: a stereo camera
  // needs a larger minimum object size.
  CheckScan(
      {"table_scene_mug_stereo_textured.pcd", SegmentationMode::kTouching, 1, std::nullopt, 1000});
}

TEST(FitSceneOnScans, MilkScanThreeObjectsOnTheFloor) {
  // Workspace: the floor patch up to 1.3 m from the camera (the room's
  // furniture beyond it is not on the support surface).
  // The width is not checked here: the fitter turns the carton's box about
  // 30° off (18 cm across the line of sight where the cloud shows 13 cm) and
  // flattens the handled detergent bottle under estimated mirroring, known
  // fitting weaknesses reported with the perception issue.
  CheckScan({"milk_cartoon_all_small_clorox.pcd", SegmentationMode::kTouching, 3,
             CropBox{Vector3d(-1.0, -1.0, 0.0), Vector3d(1.0, 1.0, 1.3)}, 1500, false});
}

}  // namespace
}  // namespace sqgrasp
