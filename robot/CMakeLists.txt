sqgrasp_module(robot
  SOURCES ur_kinematics.cc capsule.cc
  DEPS Eigen3::Eigen)

sqgrasp_test(robot_test
  SOURCES ur_kinematics_test.cc capsule_test.cc
  DEPS sqgrasp::robot)
