sqgrasp_module(geometry
  SOURCES superquadric.cc plane.cc sampling.cc mesh.cc metrics.cc deformation.cc
          supertoroid.cc raycast.cc polygon.cc principal_axes.cc pose.cc
  DEPS sqgrasp::common Eigen3::Eigen)

sqgrasp_test(geometry_test
  SOURCES superquadric_test.cc plane_test.cc sampling_test.cc mesh_test.cc metrics_test.cc
          deformation_test.cc supertoroid_test.cc raycast_test.cc polygon_test.cc principal_axes_test.cc pose_test.cc
          neighbour_grid_test.cc
  DEPS sqgrasp::geometry)
