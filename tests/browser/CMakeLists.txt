# The viewer's end-to-end test: the real `seabed serve` and a headless
# Chromium (Debian's chromium, driven by playwright-core from web/node_modules;
# scripts/bootstrap.sh installs both). It skips (exit 77) only when Chromium is
# missing. Screenshots and the server's log go to artifacts/ here.
find_program(SEABED_NODE node)
if(NOT SEABED_NODE)
  message(WARNING "node not found: the browser test (browser.viewer) is not registered; "
                  "scripts/bootstrap.sh installs Node.js")
  return()
endif()
add_test(NAME browser.viewer
  COMMAND ${SEABED_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/viewer_test.mjs
          --seabed $<TARGET_FILE:seabed>
          --source-root ${PROJECT_SOURCE_DIR}
          --artifacts ${CMAKE_CURRENT_BINARY_DIR}/artifacts)
# Alone: Chromium's software WebGL and the real-time simulation need the CPU,
# and the time limits are for a machine that is not also running other tests.
set_tests_properties(browser.viewer PROPERTIES TIMEOUT 660 RUN_SERIAL TRUE SKIP_RETURN_CODE 77 LABELS browser)
