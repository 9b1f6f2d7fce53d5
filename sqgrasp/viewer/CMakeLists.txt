# The viewer inlines Debian's libjs-three (three.js r111) into each page, so a
# page works offline. The files are read when a page is rendered, not at build
# time: a missing package is a clear run-time error, never a build failure.
find_path(SQGRASP_THREE_JS_DIR
  NAMES three.min.js
  PATHS /usr/share/javascript/three /usr/local/share/javascript/three
  DOC "Folder with three.min.js and examples/js/controls/OrbitControls.js (Debian: libjs-three)")
if(SQGRASP_THREE_JS_DIR)
  set(_sqgrasp_three_js_dir ${SQGRASP_THREE_JS_DIR})
  if(NOT EXISTS ${SQGRASP_THREE_JS_DIR}/examples/js/controls/OrbitControls.js)
    message(STATUS "viewer: ${SQGRASP_THREE_JS_DIR} has no examples/js/controls/OrbitControls.js; "
            "HTML pages will fail until libjs-three is complete (scripts/install-deps.sh)")
  endif()
else()
  set(_sqgrasp_three_js_dir /usr/share/javascript/three)
  message(STATUS "viewer: three.min.js not found; HTML pages will fail until libjs-three is "
          "installed (scripts/install-deps.sh) or SQGRASP_THREE_JS_DIR is set")
endif()

# nlohmann_json is header-only and used in html_view.cc alone: BUILD_INTERFACE
# keeps it out of the exported package, whose users need not find it.
sqgrasp_module(viewer
  SOURCES html_view.cc
  DEPS sqgrasp::geometry
  PRIVATE_DEPS $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
target_compile_definitions(sqgrasp_viewer PRIVATE
    SQGRASP_THREE_JS_DIR="${_sqgrasp_three_js_dir}")

# Unit tests of the page text, and a headless-Chromium test of the page itself
# (skipped where /usr/bin/chromium is absent).
sqgrasp_test(viewer_test
  SOURCES html_view_test.cc
  DEPS sqgrasp::viewer sqgrasp::geometry nlohmann_json::nlohmann_json PNG::PNG)
