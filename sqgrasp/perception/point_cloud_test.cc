#include "sqgrasp/perception/point_cloud.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "sqgrasp/perception/segmentation.h"
#include "sqgrasp/synthetic/depth_camera.h"

namespace sqgrasp {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

// A 4 × 3 grid with two pixels missing.
PointCloud SmallOrganisedCloud() {
  PointCloud cloud;
  cloud.width = 4;
  cloud.height = 3;
  cloud.num_source_points = 12;
  for (int pixel = 0; pixel < 12; ++pixel) {
    if (pixel == 5 || pixel == 9) continue;
    cloud.points.emplace_back(0.01 * (pixel % 4), 0.01 * (pixel / 4), 1.0);
    cloud.source_indices.push_back(pixel);
    cloud.rgb.push_back(0x102030u + pixel);
  }
  cloud.sensor_origin = Eigen::Vector3d(0.0, 0.0, -0.1);
  return cloud;
}

TEST(CloudView, ViewsAnOrganisedCloudWithoutCopying) {
  const PointCloud cloud = SmallOrganisedCloud();
  const CloudView view = cloud;
  EXPECT_EQ(view.points.data(), cloud.points.data());
  EXPECT_EQ(view.rgb.data(), cloud.rgb.data());
  EXPECT_EQ(view.source_indices.data(), cloud.source_indices.data());
  EXPECT_TRUE(view.organised());
  EXPECT_EQ(view.width, 4);
  EXPECT_EQ(view.height, 3);
  EXPECT_EQ(view.sensor_origin, cloud.sensor_origin);
  EXPECT_NO_THROW(view.Validate("test"));
}

TEST(CloudView, AnUnorganisedCloudHasNoGrid) {
  PointCloud cloud = SmallOrganisedCloud();
  cloud.width = 10;  // a file of 10 points, N × 1
  cloud.height = 1;
  const CloudView view = cloud;
  EXPECT_FALSE(view.organised());
  EXPECT_TRUE(view.source_indices.empty());
  EXPECT_NO_THROW(view.Validate("test"));
}

TEST(CloudView, ValidateNamesTheInconsistency) {
  const PointCloud cloud = SmallOrganisedCloud();
  CloudView view = cloud;
  view.rgb = Span<const std::uint32_t>(cloud.rgb.data(), 3);
  EXPECT_THAT([&] { view.Validate("SegmentScene()"); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("SegmentScene(): the cloud has 3 colours for 10 points")));
  view = cloud;
  view.source_indices = Span<const int>(cloud.source_indices.data(), 9);
  EXPECT_THAT([&] { view.Validate("x"); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("9 pixel indices for 10 points")));
  view = cloud;
  view.height = 2;  // the third row no longer fits
  EXPECT_THAT([&] { view.Validate("x"); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("has point 7 at pixel index 8, outside the 4 x 2 grid")));
  view = cloud;
  view.height = 0;
  view.width = 0;
  EXPECT_THAT([&] { view.Validate("x"); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("pixel indices but no grid")));
  view = cloud;
  view.sensor_origin.x() = std::nan("");
  EXPECT_THROW(view.Validate("x"), std::invalid_argument);
}

TEST(SegmentScene, AnOrganisedViewSegmentsAsItsPointsDo) {
  // The demo scene's depth image as an organised cloud: the grid does not
  // change the segmentation (it is not used yet), and labels stay per point.
  const DemoScene demo = MakeDemoScene();
  std::mt19937_64 rng(3);
  const DepthImage image = RenderDepthImage(demo.objects_W, demo.X_WC, {}, rng);
  PointCloud cloud;
  cloud.points = image.points_C;
  cloud.source_indices = image.pixels;
  cloud.width = image.width;
  cloud.height = image.height;
  const Segmentation organised = SegmentScene(cloud);
  const Segmentation plain = SegmentScene(image.points_C, Eigen::Vector3d::Zero());
  ASSERT_EQ(organised.objects.size(), plain.objects.size());
  EXPECT_EQ(organised.labels, plain.labels);
  EXPECT_EQ(organised.labels.size(), cloud.points.size());
  EXPECT_GE(organised.objects.size(), 4u);
}

}  // namespace
}  // namespace sqgrasp
