# harbour-dashboard against the real plant on loopback, domains 200–202 (one per case): a tiny
# WebSocket client (Boost.Beast, ws_client.cpp only) plays the page; the test's own DDS
# participant checks what reached the plant. Children always reaped.
find_package(Boost 1.74 REQUIRED)
harbour_add_test(dashboard_test SOURCES dashboard_test.cpp ws_client.cpp
  DEPS harbour::dds harbour::ann harbour::dynamics harbour::test_common Boost::headers nlohmann_json::nlohmann_json
       Threads::Threads
  ENVIRONMENT CYCLONEDDS_URI=file://${HARBOUR_TEST_DDS_CONFIG} TIMEOUT 180)
add_dependencies(dashboard_test harbour harbour-plant harbour-pilot harbour-dashboard harbour-controller)
target_compile_definitions(dashboard_test PRIVATE
  HARBOUR_CLI_EXE="$<TARGET_FILE:harbour>"
  HARBOUR_PLANT_EXE="$<TARGET_FILE:harbour-plant>"
  HARBOUR_DASHBOARD_EXE="$<TARGET_FILE:harbour-dashboard>"
  HARBOUR_PILOT_EXE="$<TARGET_FILE:harbour-pilot>"
  HARBOUR_CONTROLLER_EXE="$<TARGET_FILE:harbour-controller>"
  HARBOUR_TEST_OUT_DIR="${CMAKE_CURRENT_BINARY_DIR}")
