sqgrasp_module(grasp
  SOURCES gripper.cc contacts.cc collision_world.cc grasp_options.cc score.cc synthesis.cc grasp.cc
  DEPS sqgrasp::geometry
  PRIVATE_DEPS yaml-cpp ccd)

sqgrasp_test(grasp_test
  SOURCES gripper_test.cc contacts_test.cc collision_world_test.cc grasp_test.cc
  DEPS sqgrasp::grasp sqgrasp::geometry)
