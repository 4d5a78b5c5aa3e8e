# harbour-nav as a process, domains 160–179 (one per replayed log, one per case): the receiver
# logs replayed from file and through gpsfake's gpsd end at their last fix and heading; a TCP
# feed that falls silent in a run costs the pose and has harbour-controller answer rpm 0.
harbour_add_test(nav_node_test SOURCES nav_test.cpp
  DEPS harbour::dds harbour::ann harbour::nmea harbour::nmea_out harbour::nav harbour::test_common
       nlohmann_json::nlohmann_json ${GeographicLib_LIBRARIES}
  ENVIRONMENT CYCLONEDDS_URI=file://${HARBOUR_TEST_DDS_CONFIG} TIMEOUT 240
  COSTS nav_node.gpsd_logs_end_at_the_golden_last_fix 56)
add_dependencies(nav_node_test harbour-nav harbour-controller)
target_compile_definitions(nav_node_test PRIVATE
  HARBOUR_NAV_EXE="$<TARGET_FILE:harbour-nav>"
  HARBOUR_CONTROLLER_EXE="$<TARGET_FILE:harbour-controller>"
  HARBOUR_NAV_LOGS="${PROJECT_SOURCE_DIR}/../shared/nav-logs"
  HARBOUR_TEST_OUT_DIR="${CMAKE_CURRENT_BINARY_DIR}")
