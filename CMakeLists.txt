cmake_minimum_required(VERSION 3.25)
project(sqgrasp VERSION 0.1.0 LANGUAGES C CXX)

# A plain `cmake -S . -B build && cmake --build build` must build everything
# that is installed on the machine: optional parts switch themselves off with a
# message when their dependency is missing, never with an error.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SQGRASP_WERROR "Treat compiler warnings as errors (CI turns this on)" OFF)
set(SQGRASP_SANITIZE "" CACHE STRING
    "Comma-separated sanitizers, e.g. address,undefined (empty: none)")
option(SQGRASP_BUILD_BENCHMARKS "Build the benchmarks (needs Google Benchmark)" ON)
option(SQGRASP_BUILD_FUZZERS
    "Build the libFuzzer targets in fuzz/ with ASan+UBSan (clang only; see scripts/fuzz.sh)" OFF)
if(SQGRASP_BUILD_FUZZERS AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SQGRASP_BUILD_FUZZERS=ON needs clang for libFuzzer, not "
          "${CMAKE_CXX_COMPILER_ID}: configure with -DCMAKE_C_COMPILER=clang-14 "
          "-DCMAKE_CXX_COMPILER=clang++-14, or run scripts/fuzz.sh.")
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
include(CTest)

# Debian's PCL 1.13 is built as C++14 without over-aligned new: every
# translation unit (ours and a user's, through the exported targets) must agree
# on Eigen's allocation scheme. Never add -march=native (DESIGN.md §8).
add_library(sqgrasp_build_flags INTERFACE)
add_library(sqgrasp::build_flags ALIAS sqgrasp_build_flags)
set_target_properties(sqgrasp_build_flags PROPERTIES EXPORT_NAME build_flags)
target_compile_definitions(sqgrasp_build_flags INTERFACE EIGEN_HAS_CXX17_OVERALIGN=0)
target_compile_features(sqgrasp_build_flags INTERFACE cxx_std_17)

set(SQGRASP_WARNINGS -Wall -Wextra -Wpedantic)
if(SQGRASP_WERROR)
  list(APPEND SQGRASP_WARNINGS -Werror)
endif()
if(SQGRASP_SANITIZE)
  add_compile_options(-fsanitize=${SQGRASP_SANITIZE} -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${SQGRASP_SANITIZE})
endif()

# Every project include is "sqgrasp/<module>/<file>.h", a real path below the
# project root (the tree holds the include paths; nothing is linked or copied
# at configure time). Installed headers keep the same paths.
set(SQGRASP_INCLUDE_ROOT ${PROJECT_SOURCE_DIR})

# Absolute location of the shared test data, derived from the project root
# (../shared/data); tests skip with a message where it is absent.
get_filename_component(SQGRASP_SHARED_DATA_DIR ${PROJECT_SOURCE_DIR}/../shared/data ABSOLUTE)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PCL 1.12 REQUIRED COMPONENTS common io)
find_package(PNG REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)
find_package(TBB REQUIRED)
if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

# sqgrasp_module(NAME SOURCES ... DEPS ...): library sqgrasp_NAME, alias sqgrasp::NAME.
function(sqgrasp_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(sqgrasp_${name} ${ARG_SOURCES})
  add_library(sqgrasp::${name} ALIAS sqgrasp_${name})
  set_target_properties(sqgrasp_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME sqgrasp_${name})
  target_include_directories(sqgrasp_${name} PUBLIC
      $<BUILD_INTERFACE:${SQGRASP_INCLUDE_ROOT}>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(sqgrasp_${name} PUBLIC sqgrasp::build_flags ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  target_compile_options(sqgrasp_${name} PRIVATE ${SQGRASP_WARNINGS})
  install(TARGETS sqgrasp_${name} EXPORT sqgraspTargets
      ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
      LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
      RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/
      DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sqgrasp/${name}
      FILES_MATCHING PATTERN "*.h" PATTERN "*_test*" EXCLUDE PATTERN "internal" EXCLUDE)
endfunction()

# sqgrasp_test(NAME SOURCES ... DEPS ...): a GoogleTest executable registered with ctest.
function(sqgrasp_test name)
  if(NOT BUILD_TESTING)
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} sqgrasp::testing GTest::gtest GTest::gmock
                        GTest::gtest_main)
  target_compile_options(${name} PRIVATE ${SQGRASP_WARNINGS})
  target_compile_definitions(${name} PRIVATE
      SQGRASP_SHARED_DATA_DIR="${SQGRASP_SHARED_DATA_DIR}"
      SQGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # A GTEST_SKIP() (shared data absent) shows as skipped, never as passed.
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                       PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
endfunction()

add_subdirectory(sqgrasp)

# The package's config looks for Embree only when sqgrasp::sim is exported.
if(TARGET sqgrasp_sim)
  set(SQGRASP_EXPORT_SIM ON)
else()
  set(SQGRASP_EXPORT_SIM OFF)
endif()

install(TARGETS sqgrasp_build_flags EXPORT sqgraspTargets)
install(EXPORT sqgraspTargets NAMESPACE sqgrasp:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sqgrasp)
configure_package_config_file(cmake/sqgrasp-config.cmake.in
    ${PROJECT_BINARY_DIR}/sqgrasp-config.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sqgrasp)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/sqgrasp-config-version.cmake
    COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/sqgrasp-config.cmake
    ${PROJECT_BINARY_DIR}/sqgrasp-config-version.cmake
    DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sqgrasp)

# The layers (docs/architecture.md): every include in the tree, tests
# included, goes down the layers or stays in its module, resolves to a file in
# the tree, and never reaches into another module's internal/; the graph in
# docs/architecture.md is the one the includes make. The self-test plants a
# violation of each rule and checks that it is caught.
if(BUILD_TESTING)
  find_program(SQGRASP_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH
               DOC "Debian's python3 (scripts/install-deps.sh), for scripts/check_layers.py")
  if(SQGRASP_PYTHON3)
    add_test(NAME layering
        COMMAND ${SQGRASP_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/check_layers.py
                --root ${PROJECT_SOURCE_DIR})
    add_test(NAME layering_self_test
        COMMAND ${SQGRASP_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/check_layers.py --self-test)
    # The fold arithmetic of the model-based options' cross-validation.
    add_test(NAME cv_scene_option_self_test
        COMMAND ${SQGRASP_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/cv_scene_option.py --self-test)
  else()
    message(STATUS "sqgrasp: /usr/bin/python3 not found; the layering check is not run "
            "(scripts/install-deps.sh installs python3)")
  endif()
endif()

# The exported package works for a user: install into a scratch prefix, then
# build and run a small find_package(sqgrasp) project against it.
if(BUILD_TESTING)
  set(_sqgrasp_check_flags "")
  if(SQGRASP_SANITIZE)
    set(_sqgrasp_check_flags "-fsanitize=${SQGRASP_SANITIZE} -fno-omit-frame-pointer")
  endif()
  add_test(NAME install_check
      COMMAND ${CMAKE_COMMAND}
          -DBUILD_DIR=${PROJECT_BINARY_DIR}
          -DSOURCE_DIR=${PROJECT_SOURCE_DIR}/cmake/install_check
          -DWORK_DIR=${PROJECT_BINARY_DIR}/install_check
          -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
          -DBUILD_TYPE=$<CONFIG>
          "-DEXTRA_FLAGS=${_sqgrasp_check_flags}"
          "-DPYTHON=$<$<TARGET_EXISTS:_sqgrasp>:${SQGRASP_PYTHON3}>"
          "-DPYTHON_DIR=$<$<TARGET_EXISTS:_sqgrasp>:${SQGRASP_PYTHON_INSTALL_DIR}>"
          -P ${PROJECT_SOURCE_DIR}/cmake/InstallCheck.cmake)
  set_tests_properties(install_check PROPERTIES TIMEOUT 300 LABELS install)
endif()
