# PCL stays private: the public header speaks Eigen only.
sqgrasp_module(perception
  SOURCES cloud_io.cc
  DEPS Eigen3::Eigen
  PRIVATE_DEPS pcl_io pcl_common)
target_include_directories(sqgrasp_perception SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})

# The test writes its fixture files with PCL's own writers.
sqgrasp_test(perception_test
  SOURCES cloud_io_test.cc
  DEPS sqgrasp::perception pcl_io pcl_common)
if(BUILD_TESTING)
  target_include_directories(perception_test SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
endif()
