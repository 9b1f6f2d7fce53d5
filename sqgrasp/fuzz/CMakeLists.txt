# libFuzzer targets (SQGRASP_BUILD_FUZZERS=ON, clang only; run them with
# scripts/fuzz.sh): cloud_reader_fuzzer (PCD/PLY readers), reach_map_fuzzer
# (the reachability map file) and robot_yaml_fuzzer (robot YAML and URDF).
# The common, geometry, perception and robot libraries are instrumented for coverage
# and built with ASan and UBSan; PCL, libpng, yaml-cpp, urdfdom, TinyXML, KDL,
# TBB and HDF5 are not instrumented, so only their crashes, leaks,
# allocations and intercepted calls are seen.
set(SQGRASP_FUZZ_SANITIZERS address,undefined)
foreach(library sqgrasp_common sqgrasp_geometry sqgrasp_perception sqgrasp_robot)
  target_compile_options(${library} PRIVATE
      -fsanitize=fuzzer-no-link,${SQGRASP_FUZZ_SANITIZERS} -fno-sanitize-recover=all
      -fno-omit-frame-pointer)
  # Whatever links an instrumented library needs the sanitizer runtimes.
  target_link_options(${library} INTERFACE -fsanitize=${SQGRASP_FUZZ_SANITIZERS})
endforeach()

# sqgrasp_fuzzer(NAME DEPS ...): the libFuzzer executable bin/NAME from NAME.cc.
function(sqgrasp_fuzzer name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE ${ARG_DEPS})
  target_compile_options(${name} PRIVATE ${SQGRASP_WARNINGS}
      -fsanitize=fuzzer,${SQGRASP_FUZZ_SANITIZERS} -fno-sanitize-recover=all
      -fno-omit-frame-pointer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,${SQGRASP_FUZZ_SANITIZERS})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endfunction()

sqgrasp_fuzzer(cloud_reader_fuzzer DEPS sqgrasp::perception pcl_common)
target_include_directories(cloud_reader_fuzzer SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
sqgrasp_fuzzer(reach_map_fuzzer DEPS sqgrasp::robot)
# console_bridge (urdfdom's logger) only to silence urdfdom.
find_package(console_bridge REQUIRED)
sqgrasp_fuzzer(robot_yaml_fuzzer DEPS sqgrasp::robot console_bridge::console_bridge)
