# Browser tier: the dashboard page in Debian's chromium, driven by playwright-core from node
# (packages pinned in package-lock.json, installed by scripts/install-deps.sh). The page is tested
# against a fake server in node that speaks the page's protocol, so it needs no harbour binary.
find_program(HARBOUR_NODE node)
if(NOT HARBOUR_NODE)
  message(WARNING "node not found: the browser tests are not registered (scripts/install-deps.sh installs it)")
  return()
endif()

add_test(NAME browser_dashboard_page
  COMMAND ${HARBOUR_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/dashboard_test.js
    --www ${PROJECT_SOURCE_DIR}/services/dashboard/www
    --screenshots ${CMAKE_CURRENT_BINARY_DIR}/screenshots)
# One chromium at a time keeps the 2-core machine responsive for the other tiers' timing tests.
set_tests_properties(browser_dashboard_page PROPERTIES
  LABELS "browser;dashboard" TIMEOUT 180 RUN_SERIAL TRUE)

# The page against the real system (`harbour dashboard`: plant, wave provider, logger, the shadows
# and the dashboard on domain 203, loopback), what reached the plant read back from the log.
add_test(NAME browser_dashboard_live
  COMMAND ${HARBOUR_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/live_test.js
    --bin $<TARGET_FILE_DIR:harbour> --domain 203
    --work ${CMAKE_CURRENT_BINARY_DIR}/live
    --screenshots ${CMAKE_CURRENT_BINARY_DIR}/screenshots)
set_tests_properties(browser_dashboard_live PROPERTIES
  LABELS "browser;dashboard" TIMEOUT 300 RUN_SERIAL TRUE)
