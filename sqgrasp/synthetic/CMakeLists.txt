sqgrasp_module(synthetic
  SOURCES view.cc clutter.cc depth_camera.cc
  DEPS sqgrasp::geometry)

sqgrasp_test(synthetic_test
  SOURCES view_test.cc clutter_test.cc
  DEPS sqgrasp::synthetic)
