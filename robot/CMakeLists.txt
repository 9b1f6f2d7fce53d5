# Reuleaux-compatible HDF5 export (Debian: libhdf5-dev); the C API only.
find_package(HDF5 REQUIRED COMPONENTS C)

sqgrasp_module(robot
  SOURCES ur_kinematics.cc capsule.cc reach_map.cc ur_collision.cc reach_hdf5.cc
  DEPS Eigen3::Eigen
  PRIVATE_DEPS TBB::tbb ${HDF5_C_LIBRARIES})
target_include_directories(sqgrasp_robot PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(sqgrasp_robot PRIVATE ${HDF5_C_DEFINITIONS})

sqgrasp_test(robot_test
  SOURCES ur_kinematics_test.cc capsule_test.cc reach_map_test.cc ur_collision_test.cc
          reach_hdf5_test.cc
  DEPS sqgrasp::robot ${HDF5_C_LIBRARIES})
if(BUILD_TESTING)
  target_include_directories(robot_test PRIVATE ${HDF5_C_INCLUDE_DIRS})
endif()
