# Layer 5 (docs/architecture.md): the command-line tools. Their shared
# helpers (cli_io: usage errors, parsers, output; scene_args: the scene
# options of segment, fit and plan) are a private library, not installed.
add_library(sqgrasp_cli STATIC cli_io.cc scene_args.cc)
target_link_libraries(sqgrasp_cli PUBLIC sqgrasp::pipeline sqgrasp::robot sqgrasp::viewer
    nlohmann_json::nlohmann_json CLI11::CLI11)
target_compile_options(sqgrasp_cli PRIVATE ${SQGRASP_WARNINGS})

# sqgrasp: one file per subcommand (commands.h).
add_executable(sqgrasp sqgrasp_main.cc plan_command.cc fit_command.cc segment_command.cc
    demo_command.cc reach_command.cc)
target_link_libraries(sqgrasp PRIVATE sqgrasp_cli sqgrasp::pipeline sqgrasp::fitting
    sqgrasp::perception sqgrasp::synthetic sqgrasp::grasp sqgrasp::viewer sqgrasp::robot)
target_compile_options(sqgrasp PRIVATE ${SQGRASP_WARNINGS})
target_compile_definitions(sqgrasp PRIVATE SQGRASP_VERSION="${PROJECT_VERSION}")
set_target_properties(sqgrasp PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
install(TARGETS sqgrasp RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Runs the built binary in a scratch directory, as a user would.
sqgrasp_test(apps_test SOURCES cli_test.cc DEPS nlohmann_json::nlohmann_json Eigen3::Eigen PNG::PNG
    sqgrasp::perception sqgrasp::synthetic sqgrasp::grasp sqgrasp::robot)
if(BUILD_TESTING)
  target_compile_definitions(apps_test PRIVATE SQGRASP_CLI="$<TARGET_FILE:sqgrasp>")
  add_dependencies(apps_test sqgrasp)
endif()

# The simulated clutter-removal benchmark (only when sim/ is built).
if(TARGET sqgrasp_sim)
  add_executable(sqgrasp-sim sqgrasp_sim_main.cc)
  target_link_libraries(sqgrasp-sim PRIVATE sqgrasp_cli sqgrasp::sim sqgrasp::fitting
      sqgrasp::perception)
  target_compile_options(sqgrasp-sim PRIVATE ${SQGRASP_WARNINGS})
  set_target_properties(sqgrasp-sim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  install(TARGETS sqgrasp-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  sqgrasp_test(sim_cli_test SOURCES sim_cli_test.cc DEPS nlohmann_json::nlohmann_json)
  if(BUILD_TESTING)
    target_compile_definitions(sim_cli_test PRIVATE SQGRASP_SIM_CLI="$<TARGET_FILE:sqgrasp-sim>"
        SQGRASP_BENCH_SEGMENT="$<TARGET_FILE:sqgrasp-bench-segment>")
    add_dependencies(sim_cli_test sqgrasp-sim sqgrasp-bench-segment)
  endif()
endif()
