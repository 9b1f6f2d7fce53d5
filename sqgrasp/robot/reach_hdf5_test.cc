#include "sqgrasp/robot/reach_hdf5.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <hdf5.h>

#include <filesystem>
#include <vector>

#include "sqgrasp/robot/robot_model.h"
#include "sqgrasp/testing/scratch_dir.h"

namespace sqgrasp {
namespace {

class ReuleauxHdf5Test : public test::ScratchDirTest {};

std::vector<float> ReadMatrix(hid_t file, const char* name, hsize_t* rows, hsize_t* cols) {
  const hid_t dataset = H5Dopen2(file, name, H5P_DEFAULT);
  EXPECT_GE(dataset, 0) << name;
  const hid_t space = H5Dget_space(dataset);
  hsize_t dims[2] = {0, 0};
  EXPECT_EQ(H5Sget_simple_extent_ndims(space), 2);
  H5Sget_simple_extent_dims(space, dims, nullptr);
  *rows = dims[0];
  *cols = dims[1];
  std::vector<float> values(dims[0] * dims[1]);
  EXPECT_GE(H5Dread(dataset, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), 0);
  H5Sclose(space);
  H5Dclose(dataset);
  return values;
}

TEST_F(ReuleauxHdf5Test, WritesSpheresPosesAndResolution) {
  ReachMapOptions options;
  options.resolution_m = 0.2;
  const ReachabilityMap map =
      ReachabilityMap::Build(RobotModel::Load("ur5").MapArm(false), options);
  const std::string path = PathOf("map.h5");
  WriteReuleauxHdf5(map, path);
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  hsize_t rows = 0, cols = 0;
  const std::vector<float> spheres = ReadMatrix(file, "/Spheres/sphere_dataset", &rows, &cols);
  EXPECT_EQ(cols, 4u);
  std::size_t reachable_spheres = 0;
  for (int i = 0; i < map.cells_per_axis(); ++i) {
    for (int j = 0; j < map.cells_per_axis(); ++j) {
      for (int k = 0; k < map.cells_per_axis(); ++k) {
        reachable_spheres += map.Reachability(map.VoxelCenter(i, j, k)) > 0.0;
      }
    }
  }
  EXPECT_EQ(rows, reachable_spheres);
  for (hsize_t r = 0; r < rows; ++r) {
    const Eigen::Vector3d c(spheres[4 * r], spheres[4 * r + 1], spheres[4 * r + 2]);
    EXPECT_NEAR(spheres[4 * r + 3], map.Reachability(c), 1e-4);
    EXPECT_GT(spheres[4 * r + 3], 0.0f);
  }
  const hid_t dataset = H5Dopen2(file, "/Spheres/sphere_dataset", H5P_DEFAULT);
  const hid_t attribute = H5Aopen(dataset, "Resolution", H5P_DEFAULT);
  float resolution = 0.0f;
  ASSERT_GE(H5Aread(attribute, H5T_NATIVE_FLOAT, &resolution), 0);
  EXPECT_FLOAT_EQ(resolution, 0.2f);
  H5Aclose(attribute);
  H5Dclose(dataset);

  const std::vector<float> poses = ReadMatrix(file, "/Poses/poses_dataset", &rows, &cols);
  EXPECT_EQ(cols, 10u);
  EXPECT_EQ(rows, map.num_reachable_poses());
  for (hsize_t r = 0; r < rows; r += 97) {
    const float* p = &poses[10 * r];
    // The pose lies on its sphere (radius resolution/2), its quaternion unit.
    const Eigen::Vector3d c(p[0], p[1], p[2]), x(p[3], p[4], p[5]);
    EXPECT_NEAR((x - c).norm(), 0.1, 1e-5);
    EXPECT_NEAR(Eigen::Vector4d(p[6], p[7], p[8], p[9]).norm(), 1.0, 1e-5);
  }
  H5Fclose(file);
}

TEST_F(ReuleauxHdf5Test, UnwritablePathIsAClearErrorWithoutAFile) {
  ReachMapOptions options;
  options.resolution_m = 0.5;
  const ReachabilityMap map =
      ReachabilityMap::Build(RobotModel::Load("ur5").MapArm(false), options);
  try {
    WriteReuleauxHdf5(map, PathOf("missing/map.h5"));
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("missing/map.h5"));
  }
  EXPECT_FALSE(std::filesystem::exists(PathOf("missing")));
}

}  // namespace
}  // namespace sqgrasp
