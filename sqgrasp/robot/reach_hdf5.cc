#include "sqgrasp/robot/reach_hdf5.h"

#include <hdf5.h>
#include <unistd.h>

#include <cstdio>
#include <stdexcept>
#include <vector>

namespace sqgrasp {
namespace {

// Writes a rows×cols float dataset `name` in `group`; returns its id (to be
// closed by the caller) or a negative value.
hid_t WriteMatrix(hid_t group, const char* name, const std::vector<float>& values, hsize_t rows,
                  hsize_t cols) {
  const hsize_t dims[2] = {rows, cols};
  const hid_t space = H5Screate_simple(2, dims, nullptr);
  if (space < 0) return -1;
  const hid_t dataset =
      H5Dcreate2(group, name, H5T_NATIVE_FLOAT, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  H5Sclose(space);
  if (dataset < 0) return -1;
  if (rows > 0 &&
      H5Dwrite(dataset, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0) {
    H5Dclose(dataset);
    return -1;
  }
  return dataset;
}

}  // namespace

void WriteReuleauxHdf5(const ReachabilityMap& map, const std::string& path) {
  std::vector<float> spheres, poses;
  const int n = map.cells_per_axis();
  for (int k = 0; k < n; ++k) {
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector3d c = map.VoxelCenter(i, j, k);
        const double ri = map.Reachability(c);
        if (ri <= 0.0) continue;
        spheres.insert(spheres.end(), {static_cast<float>(c.x()), static_cast<float>(c.y()),
                                       static_cast<float>(c.z()), static_cast<float>(ri)});
      }
    }
  }
  map.VisitReachablePoses([&](const Eigen::Vector3d& c, const Eigen::Isometry3d& X,
                              const Eigen::VectorXd&) {
    const Eigen::Quaterniond q(X.linear());
    const Eigen::Vector3d p = X.translation();
    poses.insert(poses.end(),
                 {static_cast<float>(c.x()), static_cast<float>(c.y()), static_cast<float>(c.z()),
                  static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()),
                  static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z()),
                  static_cast<float>(q.w())});
  });

  const std::string temporary = path + ".tmp-" + std::to_string(::getpid());
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors are reported here, not printed
  const hid_t file = H5Fcreate(temporary.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file < 0) {
    throw std::invalid_argument("--hdf5 '" + path +
                                "': cannot create the file; check that its directory exists and "
                                "is writable.");
  }
  bool ok = true;
  const hid_t sphere_group = H5Gcreate2(file, "Spheres", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  const hid_t pose_group = H5Gcreate2(file, "Poses", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  ok = sphere_group >= 0 && pose_group >= 0;
  if (ok) {
    const hid_t sphere_set =
        WriteMatrix(sphere_group, "sphere_dataset", spheres, spheres.size() / 4, 4);
    ok = sphere_set >= 0;
    if (ok) {
      const hid_t scalar = H5Screate(H5S_SCALAR);
      const hid_t attribute =
          H5Acreate2(sphere_set, "Resolution", H5T_NATIVE_FLOAT, scalar, H5P_DEFAULT, H5P_DEFAULT);
      const float resolution = static_cast<float>(map.options().resolution_m);
      ok = attribute >= 0 && H5Awrite(attribute, H5T_NATIVE_FLOAT, &resolution) >= 0;
      if (attribute >= 0) H5Aclose(attribute);
      H5Sclose(scalar);
      H5Dclose(sphere_set);
    }
    const hid_t pose_set = WriteMatrix(pose_group, "poses_dataset", poses, poses.size() / 10, 10);
    ok = ok && pose_set >= 0;
    if (pose_set >= 0) H5Dclose(pose_set);
  }
  if (sphere_group >= 0) H5Gclose(sphere_group);
  if (pose_group >= 0) H5Gclose(pose_group);
  ok = H5Fclose(file) >= 0 && ok;
  if (!ok || std::rename(temporary.c_str(), path.c_str()) != 0) {
    std::remove(temporary.c_str());
    throw std::invalid_argument("--hdf5 '" + path +
                                "': writing the HDF5 file failed; check the free space and that "
                                "the path is a writable file.");
  }
}

}  // namespace sqgrasp
