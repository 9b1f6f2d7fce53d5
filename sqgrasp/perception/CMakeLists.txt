# PCL stays private: the public header speaks Eigen only.
sqgrasp_module(perception
  SOURCES cloud_io.cc pcd_reader.cc ply_reader.cc point_fields.cc header_text.cc
          labelled_cloud_writer.cc depth_io.cc point_cloud.cc segmentation.cc
          segmentation_score.cc
  DEPS sqgrasp::geometry sqgrasp::common Eigen3::Eigen
  PRIVATE_DEPS pcl_io pcl_common PNG::PNG yaml-cpp)
target_include_directories(sqgrasp_perception SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})

# The test writes its fixture files with PCL's own writers.
sqgrasp_test(perception_test
  SOURCES cloud_io_test.cc
  DEPS sqgrasp::perception pcl_io pcl_common)
if(BUILD_TESTING)
  target_include_directories(perception_test SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
endif()

# Writes its PNG fixtures with libpng.
sqgrasp_test(depth_io_test
  SOURCES depth_io_test.cc
  DEPS sqgrasp::perception PNG::PNG)

sqgrasp_test(segmentation_test
  SOURCES segmentation_test.cc segmentation_score_test.cc point_cloud_test.cc
  DEPS sqgrasp::perception sqgrasp::synthetic)
