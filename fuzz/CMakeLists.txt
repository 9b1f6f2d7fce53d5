# libFuzzer targets (SQGRASP_BUILD_FUZZERS=ON, clang only; run them with
# scripts/fuzz.sh). The perception library is instrumented for coverage and
# built with ASan and UBSan; PCL, libpng and yaml-cpp are not instrumented, so
# only their crashes, leaks, allocations and intercepted calls are seen.
set(SQGRASP_FUZZ_SANITIZERS address,undefined)
target_compile_options(sqgrasp_perception PRIVATE
    -fsanitize=fuzzer-no-link,${SQGRASP_FUZZ_SANITIZERS} -fno-sanitize-recover=all
    -fno-omit-frame-pointer)
# Whatever links the instrumented library needs the sanitizer runtimes.
target_link_options(sqgrasp_perception INTERFACE -fsanitize=${SQGRASP_FUZZ_SANITIZERS})

add_executable(cloud_reader_fuzzer cloud_reader_fuzzer.cc)
target_link_libraries(cloud_reader_fuzzer PRIVATE sqgrasp::perception pcl_common)
target_include_directories(cloud_reader_fuzzer SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_options(cloud_reader_fuzzer PRIVATE ${SQGRASP_WARNINGS}
    -fsanitize=fuzzer,${SQGRASP_FUZZ_SANITIZERS} -fno-sanitize-recover=all
    -fno-omit-frame-pointer)
target_link_options(cloud_reader_fuzzer PRIVATE -fsanitize=fuzzer,${SQGRASP_FUZZ_SANITIZERS})
set_target_properties(cloud_reader_fuzzer PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
