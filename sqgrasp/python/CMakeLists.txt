# Layer 5 (docs/architecture.md, docs/python.md): the Python module `sqgrasp`,
# built with Debian's pybind11 (pybind11-dev) and numpy (python3-numpy) for
# Debian's /usr/bin/python3. It is laid out in the build tree as a package,
# build/python/sqgrasp/ (the extension _sqgrasp plus the pure-Python
# submodules), so PYTHONPATH=build/python is all a user needs, and
# `cmake --install` puts the same package into SQGRASP_PYTHON_INSTALL_DIR.
# Like every optional part it switches itself off when a dependency is missing.
option(SQGRASP_BUILD_PYTHON "Build the Python module (needs pybind11-dev, python3-dev, python3-numpy)"
       ON)
if(NOT SQGRASP_BUILD_PYTHON OR SQGRASP_SANITIZE)
  if(SQGRASP_SANITIZE)
    message(STATUS "sqgrasp: the Python module is not built with SQGRASP_SANITIZE (the "
            "interpreter does not load the sanitizer runtimes)")
  endif()
  return()
endif()

# Debian's interpreter, not whatever python3 comes first on PATH: Debian's
# numpy, pytest and open3d live there (the brief's pitfalls).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module NumPy QUIET)
if(Python3_FOUND)
  # Python3 found first makes pybind11 use it (pybind11's FindPython mode).
  find_package(pybind11 2.10 CONFIG QUIET)
endif()
if(NOT (Python3_FOUND AND Python3_NumPy_FOUND AND pybind11_FOUND))
  message(STATUS "sqgrasp: Python 3 with numpy (python3-dev, python3-numpy) or pybind11 "
          "(pybind11-dev) not found; the Python module is not built")
  return()
endif()

set(SQGRASP_PYTHON_PACKAGE_DIR ${PROJECT_BINARY_DIR}/python/sqgrasp)
set(SQGRASP_PYTHON_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/python3/dist-packages" CACHE STRING
    "Where `cmake --install` puts the sqgrasp package (relative to the prefix)")

# One translation unit per module of the library (bindings.h declares them).
set(_sqgrasp_binding_sources
    module.cc numpy_convert.cc geometry_bindings.cc perception_bindings.cc fitting_bindings.cc
    grasp_bindings.cc robot_bindings.cc pipeline_bindings.cc)
set(_sqgrasp_binding_deps sqgrasp::pipeline sqgrasp::perception sqgrasp::fitting sqgrasp::grasp
    sqgrasp::robot sqgrasp::geometry sqgrasp::common)
if(TARGET sqgrasp_sim)
  list(APPEND _sqgrasp_binding_sources sim_bindings.cc)
  list(APPEND _sqgrasp_binding_deps sqgrasp::sim)
endif()

# NO_EXTRAS: no link-time optimisation (it made the link of the static
# libraries take minutes on two cores for no measured gain: the hot loops are
# in the libraries, compiled without LTO) and no strip.
pybind11_add_module(_sqgrasp NO_EXTRAS ${_sqgrasp_binding_sources})
target_link_libraries(_sqgrasp PRIVATE ${_sqgrasp_binding_deps} Python3::NumPy)
target_compile_options(_sqgrasp PRIVATE ${SQGRASP_WARNINGS})
target_compile_definitions(_sqgrasp PRIVATE SQGRASP_VERSION="${PROJECT_VERSION}"
    $<$<TARGET_EXISTS:sqgrasp_sim>:SQGRASP_PYTHON_HAS_SIM=1>)
set_target_properties(_sqgrasp PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${SQGRASP_PYTHON_PACKAGE_DIR})

# The pure-Python submodules (every sqgrasp/*.py), copied beside the extension
# whenever they change.
file(GLOB _sqgrasp_python_files RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/sqgrasp CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/sqgrasp/*.py)
set(_sqgrasp_python_outputs "")
foreach(_file IN LISTS _sqgrasp_python_files)
  add_custom_command(OUTPUT ${SQGRASP_PYTHON_PACKAGE_DIR}/${_file}
      COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/sqgrasp/${_file}
              ${SQGRASP_PYTHON_PACKAGE_DIR}/${_file}
      DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sqgrasp/${_file}
      COMMENT "Copying sqgrasp/${_file} into the Python package")
  list(APPEND _sqgrasp_python_outputs ${SQGRASP_PYTHON_PACKAGE_DIR}/${_file})
endforeach()
add_custom_target(sqgrasp_python_files ALL DEPENDS ${_sqgrasp_python_outputs})
add_dependencies(_sqgrasp sqgrasp_python_files)

install(TARGETS _sqgrasp LIBRARY DESTINATION ${SQGRASP_PYTHON_INSTALL_DIR}/sqgrasp)
install(FILES ${_sqgrasp_python_outputs} DESTINATION ${SQGRASP_PYTHON_INSTALL_DIR}/sqgrasp)

# The pytest suites, one ctest test per file so that ctest runs them in
# parallel. A pytest skip is reported by ctest as skipped, never as passed.
if(BUILD_TESTING)
  file(GLOB _sqgrasp_python_tests RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/tests CONFIGURE_DEPENDS
       ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(_test IN LISTS _sqgrasp_python_tests)
    get_filename_component(_name ${_test} NAME_WE)
    add_test(NAME python_${_name}
        COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider -rs
                ${CMAKE_CURRENT_SOURCE_DIR}/tests/${_test})
    set_tests_properties(python_${_name} PROPERTIES
        ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;SQGRASP_SHARED_DATA_DIR=${SQGRASP_SHARED_DATA_DIR};SQGRASP_BIN_DIR=${PROJECT_BINARY_DIR}/bin;SQGRASP_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
        SKIP_REGULAR_EXPRESSION "[0-9]+ skipped"
        TIMEOUT 600
        LABELS python)
  endforeach()
endif()
