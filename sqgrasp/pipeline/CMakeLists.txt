sqgrasp_module(pipeline
  SOURCES scene.cc planner.cc
  DEPS sqgrasp::perception sqgrasp::fitting sqgrasp::grasp
  PRIVATE_DEPS TBB::tbb)

sqgrasp_test(pipeline_test
  SOURCES scene_test.cc planner_test.cc
  DEPS sqgrasp::pipeline sqgrasp::perception sqgrasp::synthetic sqgrasp::geometry PNG::PNG)
