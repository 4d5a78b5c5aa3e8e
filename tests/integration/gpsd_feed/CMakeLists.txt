# gpsd 3.22 reading the simulated receiver through nmea_out's TCP server: its TPV and ATT must
# match the simulated truth. Skips when gpsd is not installed.
harbour_add_test(gpsd_feed_test SOURCES gpsd_feed_test.cpp
  DEPS harbour::nav harbour::nmea_out nlohmann_json::nlohmann_json ${GeographicLib_LIBRARIES}
  TIMEOUT 60)
# test_process.hpp and gps_tools.hpp only (the suite needs no DDS, so not harbour::test_common).
target_include_directories(gpsd_feed_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/integration/common)
target_compile_definitions(gpsd_feed_test PRIVATE
  HARBOUR_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}")
