# The clutter-removal simulator (DESIGN.md §7, docs/sim.md): YCB / primitive
# object sets, a MuJoCo 2.2 world with a free-floating parallel-jaw hand,
# Embree depth views, and the VGN/GIGA protocol. Like every optional part it
# switches itself off when a dependency is missing: MuJoCo (libmujoco-dev),
# Embree 3 (libembree-dev), TinyXML (libtinyxml-dev, object.urdf) or qhull
# (libqhull-dev, merging convex parts).
find_package(embree 3 QUIET)
find_package(mujoco 2.2 QUIET)
find_path(SQGRASP_TINYXML_INCLUDE_DIR tinyxml.h)
find_library(SQGRASP_TINYXML_LIBRARY tinyxml)
find_library(SQGRASP_QHULL_LIBRARY qhull_r)
if(NOT (embree_FOUND AND mujoco_FOUND AND SQGRASP_TINYXML_INCLUDE_DIR AND SQGRASP_TINYXML_LIBRARY
        AND SQGRASP_QHULL_LIBRARY))
  message(STATUS "sqgrasp: MuJoCo 2.2, Embree 3, TinyXML or qhull not found (libmujoco-dev, "
          "libembree-dev, libtinyxml-dev, libqhull-dev); sim/ is not built")
  return()
endif()

# Embree, MuJoCo, TBB and nlohmann_json stay private: the public headers speak
# Eigen, std::string and perception's PointCloud (a view as the pipeline's
# input); the in-process planner is pipeline's. The simulated world is split
# by concern: mjcf.cc (its MJCF text), physics.cc (state and stepping),
# scene_generation.cc (packed and pile scenes), hand.cc (the hand and the
# grasp protocol), sharing sim/internal/; arm.cc the arm that can carry the
# hand (robot/'s model, IK and capsules); results.cc writes RESULTS.json.
sqgrasp_module(sim
  SOURCES depth_renderer.cc object_set.cc mjcf.cc physics.cc scene_generation.cc hand.cc arm.cc
          clutter_removal.cc clutter_session.cc results.cc
  DEPS sqgrasp::geometry sqgrasp::perception sqgrasp::robot Eigen3::Eigen
  PRIVATE_DEPS sqgrasp::pipeline sqgrasp::grasp embree TBB::tbb mujoco::mujoco
               ${SQGRASP_TINYXML_LIBRARY} ${SQGRASP_QHULL_LIBRARY} nlohmann_json::nlohmann_json)
target_include_directories(sqgrasp_sim PRIVATE ${SQGRASP_TINYXML_INCLUDE_DIR})

# Reads the written PCDs back with perception's reader; TBB limits the threads
# in the determinism test; pipeline's planner runs on rendered views; the
# results test parses RESULTS.json.
sqgrasp_test(sim_test
  SOURCES depth_renderer_test.cc object_set_test.cc physics_test.cc arm_test.cc
          clutter_removal_test.cc
          clutter_session_test.cc
          planner_on_views_test.cc results_test.cc
  DEPS sqgrasp::sim sqgrasp::pipeline sqgrasp::perception sqgrasp::geometry TBB::tbb
       nlohmann_json::nlohmann_json)
