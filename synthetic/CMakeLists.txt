sqgrasp_module(synthetic
  SOURCES view.cc
  DEPS sqgrasp::geometry)

sqgrasp_test(synthetic_test
  SOURCES view_test.cc
  DEPS sqgrasp::synthetic)
