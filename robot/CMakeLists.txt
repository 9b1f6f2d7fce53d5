sqgrasp_module(robot
  SOURCES ur_kinematics.cc capsule.cc reach_map.cc ur_collision.cc
  DEPS Eigen3::Eigen
  PRIVATE_DEPS TBB::tbb)

sqgrasp_test(robot_test
  SOURCES ur_kinematics_test.cc capsule_test.cc reach_map_test.cc ur_collision_test.cc
  DEPS sqgrasp::robot)
