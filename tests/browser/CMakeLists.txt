# The viewer's end-to-end test: the real `seabed serve` and a headless
# Chromium (Debian's chromium, driven by playwright-core from web/node_modules;
# scripts/bootstrap.sh installs both). It skips (exit 77) only when Chromium is
# missing, and never with CI set (a missing Chromium or node is then an
# error: CI must not lose the test unseen). Screenshots and the server's log
# go to artifacts/ here.
find_program(SEABED_NODE node)
if(NOT SEABED_NODE)
  if(DEFINED ENV{CI} AND NOT "$ENV{CI}" STREQUAL "" AND NOT "$ENV{CI}" MATCHES "^(0|false|no)$")
    message(FATAL_ERROR "node not found, and CI is set: the browser test (browser.viewer) would be lost; "
                        "scripts/bootstrap.sh installs Node.js")
  endif()
  message(WARNING "node not found: the browser test (browser.viewer) is not registered; "
                  "scripts/bootstrap.sh installs Node.js")
  return()
endif()
add_test(NAME browser.viewer
  COMMAND ${SEABED_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/viewer_test.mjs
          --seabed $<TARGET_FILE:seabed>
          --source-root ${PROJECT_SOURCE_DIR}
          --artifacts ${CMAKE_CURRENT_BINARY_DIR}/artifacts)
# Alone: Chromium's software WebGL and the real-time simulation need the CPU.
# The sanitizer build's server is several times slower: its time limits
# (each check's, and the whole test's) are stretched by that factor.
if(SEABED_SANITIZE)
  set(browser_time_scale 4)
else()
  set(browser_time_scale 1)
endif()
math(EXPR browser_timeout "660 * ${browser_time_scale}")
set_tests_properties(browser.viewer PROPERTIES TIMEOUT ${browser_timeout} RUN_SERIAL TRUE SKIP_RETURN_CODE 77
  LABELS browser ENVIRONMENT "SEABED_TEST_TIME_SCALE=${browser_time_scale}")
