# The accuracy benchmark writes JSON itself (like the CLI); the speed benchmark
# uses Google Benchmark when it is installed.
add_executable(sqgrasp-bench-fit fit_benchmark.cc)
target_link_libraries(sqgrasp-bench-fit PRIVATE sqgrasp::fitting sqgrasp::synthetic
    nlohmann_json::nlohmann_json CLI11::CLI11)
target_compile_options(sqgrasp-bench-fit PRIVATE ${SQGRASP_WARNINGS})
set_target_properties(sqgrasp-bench-fit PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

find_package(benchmark QUIET)
if(SQGRASP_BUILD_BENCHMARKS AND benchmark_FOUND)
  add_executable(sqgrasp-bench-speed fit_speed_benchmark.cc)
  target_link_libraries(sqgrasp-bench-speed PRIVATE sqgrasp::fitting sqgrasp::synthetic
      benchmark::benchmark)
  target_compile_options(sqgrasp-bench-speed PRIVATE ${SQGRASP_WARNINGS})
  set_target_properties(sqgrasp-bench-speed PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  # The own-LM-against-Ceres comparison is built only when Ceres is installed.
  find_package(Ceres QUIET)
  if(Ceres_FOUND)
    target_link_libraries(sqgrasp-bench-speed PRIVATE Ceres::ceres)
    target_compile_definitions(sqgrasp-bench-speed PRIVATE SQGRASP_HAVE_CERES)
  else()
    message(STATUS "sqgrasp: Ceres not found; sqgrasp-bench-speed runs without BM_SolveCeres")
  endif()
else()
  message(STATUS "sqgrasp: Google Benchmark not found; sqgrasp-bench-speed is not built")
endif()

# cross_validation.cc: `--cv K` (issue 14); pcl_lccp.cc: the `--mode lccp`
# peer row (PCL's supervoxels and LCCP).
find_package(PCL 1.12 REQUIRED COMPONENTS segmentation)
add_executable(sqgrasp-bench-segment segmentation_benchmark.cc cross_validation.cc pcl_lccp.cc)
target_link_libraries(sqgrasp-bench-segment PRIVATE sqgrasp::pipeline sqgrasp::perception
    sqgrasp::synthetic TBB::tbb pcl_segmentation
    nlohmann_json::nlohmann_json CLI11::CLI11)
target_include_directories(sqgrasp-bench-segment SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_options(sqgrasp-bench-segment PRIVATE ${SQGRASP_WARNINGS})
target_compile_definitions(sqgrasp-bench-segment PRIVATE
    SQGRASP_SHARED_DATA_DIR="${SQGRASP_SHARED_DATA_DIR}")
set_target_properties(sqgrasp-bench-segment PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

if(SQGRASP_BUILD_BENCHMARKS AND benchmark_FOUND)
  # plan_benchmark.cc: Google Benchmark; coverage.cc: `--coverage DIR` (issue 18).
  add_executable(sqgrasp-bench-plan plan_benchmark.cc coverage.cc)
  target_link_libraries(sqgrasp-bench-plan PRIVATE sqgrasp::pipeline sqgrasp::synthetic
      sqgrasp::perception sqgrasp::common nlohmann_json::nlohmann_json benchmark::benchmark)
  target_compile_options(sqgrasp-bench-plan PRIVATE ${SQGRASP_WARNINGS})
  set_target_properties(sqgrasp-bench-plan PROPERTIES
      RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endif()

if(SQGRASP_BUILD_BENCHMARKS AND benchmark_FOUND)
  add_executable(sqgrasp-bench-robot robot_benchmark.cc)
  target_link_libraries(sqgrasp-bench-robot PRIVATE sqgrasp::robot benchmark::benchmark)
  target_compile_options(sqgrasp-bench-robot PRIVATE ${SQGRASP_WARNINGS})
  set_target_properties(sqgrasp-bench-robot PROPERTIES
      RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endif()

# The simulator's depth renderer (only when sim/ is built, i.e. Embree is installed).
if(SQGRASP_BUILD_BENCHMARKS AND benchmark_FOUND AND TARGET sqgrasp_sim)
  add_executable(sqgrasp-bench-render render_benchmark.cc)
  target_link_libraries(sqgrasp-bench-render PRIVATE sqgrasp::sim sqgrasp::testing TBB::tbb
      benchmark::benchmark)
  target_compile_options(sqgrasp-bench-render PRIVATE ${SQGRASP_WARNINGS})
  target_compile_definitions(sqgrasp-bench-render PRIVATE
      SQGRASP_SHARED_DATA_DIR="${SQGRASP_SHARED_DATA_DIR}")
  set_target_properties(sqgrasp-bench-render PROPERTIES
      RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endif()

# The coverage benchmark's width rule and its document (it reads the shared scans).
if(SQGRASP_BUILD_BENCHMARKS AND benchmark_FOUND)
  sqgrasp_test(bench_test SOURCES coverage_test.cc coverage.cc cross_validation_test.cc
      cross_validation.cc
      DEPS sqgrasp::pipeline sqgrasp::perception sqgrasp::common nlohmann_json::nlohmann_json)
endif()
