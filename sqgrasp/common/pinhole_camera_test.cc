#include "sqgrasp/common/pinhole_camera.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace sqgrasp {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

TEST(PinholeCamera, DefaultsAreTheSimulatedCamera) {
  const PinholeCamera camera;
  EXPECT_EQ(camera.width, 640);
  EXPECT_EQ(camera.height, 480);
  EXPECT_EQ(camera.fx, 540.0);
  EXPECT_EQ(camera.fy, 540.0);
  EXPECT_NO_THROW(camera.Validate());
  EXPECT_EQ(camera.num_pixels(), 640 * 480);
}

TEST(PinholeCamera, RayRunsThroughThePixelCentre) {
  const PinholeCamera camera;
  EXPECT_TRUE(camera.Ray(camera.cx, camera.cy).isApprox(Eigen::Vector3d::UnitZ()));
  const Eigen::Vector3d ray = camera.Ray(0.0, 479.0);
  EXPECT_DOUBLE_EQ(ray.x(), -319.5 / 540.0);
  EXPECT_DOUBLE_EQ(ray.y(), 239.5 / 540.0);  // +y is down
  EXPECT_EQ(ray.z(), 1.0);
}

TEST(PinholeCamera, ValidateNamesTheOwnerAndTheField) {
  PinholeCamera camera;
  camera.fx = 0.0;
  EXPECT_THAT([&] { camera.Validate("CameraModel"); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("CameraModel: fx is 0")));
  camera = PinholeCamera();
  camera.width = 0;
  EXPECT_THAT([&] { camera.Validate(); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("PinholeCamera: width is 0")));
  camera = PinholeCamera();
  camera.cy = std::nan("");
  EXPECT_THROW(camera.Validate(), std::invalid_argument);
  camera = PinholeCamera();
  camera.width = camera.height = 65536;
  EXPECT_THAT([&] { camera.Validate(); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("at most 2^26 pixels")));
}

}  // namespace
}  // namespace sqgrasp
