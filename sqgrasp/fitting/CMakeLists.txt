sqgrasp_module(fitting
  SOURCES fit.cc initial_pose.cc mirroring.cc residual.cc solver.cc
  DEPS sqgrasp::geometry)

sqgrasp_test(fitting_test
  SOURCES fit_test.cc initial_pose_test.cc residual_test.cc
  DEPS sqgrasp::fitting sqgrasp::synthetic sqgrasp::perception)
