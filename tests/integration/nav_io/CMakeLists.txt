# The gpsd client against a real gpsd 3.22: gpsfake starts one on a free loopback port and feeds
# it a receiver log; the fixes must match gpsd's own regression golden.
harbour_add_test(nav_io_gpsd_test SOURCES gpsd_test.cpp
  DEPS harbour::nav_io nlohmann_json::nlohmann_json
  TIMEOUT 90)
# gps_tools.hpp only (no DDS here, so not harbour::test_common).
target_include_directories(nav_io_gpsd_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/integration/common)
target_compile_definitions(nav_io_gpsd_test PRIVATE
  HARBOUR_NAV_LOGS="${PROJECT_SOURCE_DIR}/../shared/nav-logs")
