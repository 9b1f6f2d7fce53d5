sqgrasp_module(pipeline
  SOURCES scene.cc planner.cc
  DEPS sqgrasp::perception sqgrasp::fitting sqgrasp::grasp)

sqgrasp_test(pipeline_test
  SOURCES scene_test.cc planner_test.cc
  DEPS sqgrasp::pipeline sqgrasp::perception sqgrasp::synthetic sqgrasp::geometry PNG::PNG)
