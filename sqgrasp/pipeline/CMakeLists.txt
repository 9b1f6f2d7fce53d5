# Layer 3 (docs/architecture.md): the planner — segmentation and fits, grasps
# against the scene's collision world, the arm's filter (robot/), and the
# sqgrasp/1 writers and viewer scene that every front end shares.
# nlohmann_json is header-only and used in plan_output.cc alone:
# BUILD_INTERFACE keeps it out of the exported package.
sqgrasp_module(pipeline
  SOURCES scene.cc planner.cc robot_filter.cc plan_output.cc
  DEPS sqgrasp::perception sqgrasp::fitting sqgrasp::grasp sqgrasp::robot sqgrasp::viewer
  PRIVATE_DEPS $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)

sqgrasp_test(pipeline_test
  SOURCES scene_test.cc planner_test.cc robot_filter_test.cc plan_output_test.cc
  DEPS sqgrasp::pipeline sqgrasp::perception sqgrasp::synthetic sqgrasp::geometry PNG::PNG
       nlohmann_json::nlohmann_json)
