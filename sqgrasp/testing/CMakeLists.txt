# Test support, never installed (docs/architecture.md): the fixtures and
# checks that the tests of several modules share — scratch directories, PNG
# fixtures, the grasp invariants, the reach-map soundness check, random joint
# angles, a file reader, the simulator tests' poses and the YCB mesh reader of the renderer test and
# benchmark. Header
# only; a test that includes one links what that header uses (GoogleTest,
# libpng, the modules it names). Only tests, benchmarks and fuzzers may
# include it (scripts/check_layers.py).
add_library(sqgrasp_testing INTERFACE)
add_library(sqgrasp::testing ALIAS sqgrasp_testing)
target_include_directories(sqgrasp_testing INTERFACE ${SQGRASP_INCLUDE_ROOT})
target_link_libraries(sqgrasp_testing INTERFACE sqgrasp::build_flags Eigen3::Eigen)
