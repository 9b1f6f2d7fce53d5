# Layer 0 (docs/architecture.md): what every module shares. It depends on
# nothing of sqgrasp; TBB stays private behind ParallelFor.
sqgrasp_module(common
  SOURCES assert.cc atomic_file.cc format.cc option_checks.cc parallel.cc pinhole_camera.cc
  DEPS Eigen3::Eigen
  PRIVATE_DEPS TBB::tbb)

sqgrasp_test(common_test
  SOURCES assert_test.cc atomic_file_test.cc format_test.cc option_checks_test.cc
          disjoint_sets_test.cc parallel_test.cc pinhole_camera_test.cc span_test.cc
  DEPS sqgrasp::common sqgrasp::testing)
