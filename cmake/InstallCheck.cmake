# ctest script: installs the build tree into a scratch prefix, then configures,
# builds and runs cmake/install_check against it with find_package(sqgrasp).
#   cmake -DBUILD_DIR=... -DSOURCE_DIR=... -DWORK_DIR=... -DCXX_COMPILER=...
#         -DBUILD_TYPE=... -DEXTRA_FLAGS=... [-DPYTHON=... -DPYTHON_DIR=...]
#         -P InstallCheck.cmake
# With PYTHON (the interpreter) and PYTHON_DIR (the package's directory below
# the prefix), it also imports the installed Python package and plans on a
# small synthetic cloud with it.

function(run_step description)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE result)
  if(NOT result EQUAL 0)
    message(FATAL_ERROR "install check: ${description} failed (${result})")
  endif()
endfunction()

file(REMOVE_RECURSE ${WORK_DIR})
run_step("installing ${BUILD_DIR}"
    ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${WORK_DIR}/prefix --config ${BUILD_TYPE})
run_step("configuring the consumer project"
    ${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR}/build
    -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix
    -DCMAKE_BUILD_TYPE=${BUILD_TYPE}
    -DCMAKE_CXX_COMPILER=${CXX_COMPILER}
    "-DCMAKE_CXX_FLAGS=${EXTRA_FLAGS}"
    "-DCMAKE_EXE_LINKER_FLAGS=${EXTRA_FLAGS}")
run_step("building the consumer project" ${CMAKE_COMMAND} --build ${WORK_DIR}/build)
run_step("running the consumer" ${WORK_DIR}/build/consumer)
if(PYTHON)
  run_step("importing the installed Python package"
      ${CMAKE_COMMAND} -E env PYTHONPATH=${WORK_DIR}/prefix/${PYTHON_DIR}
      ${PYTHON} ${SOURCE_DIR}/check_python.py ${WORK_DIR}/prefix)
endif()
