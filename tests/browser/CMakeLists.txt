# `boogie view` in Debian's headless Chromium (/usr/bin/chromium), driven by playwright-core from
# web/viewer/node_modules: the page draws the robot, scrubbing moves it, play runs the time.
add_test(NAME Browser.ViewDrawsTheRobotScrubsAndPlays
         COMMAND ${BOOGIE_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/view_test.js $<TARGET_FILE:boogie> ${PROJECT_SOURCE_DIR}/web/viewer
                 ${CMAKE_CURRENT_BINARY_DIR}/view_test)
set_tests_properties(Browser.ViewDrawsTheRobotScrubsAndPlays PROPERTIES LABELS browser TIMEOUT 180)
