# `harbour campaign` and the logger with real plant, pilot and logger processes on loopback,
# domains 80–88 and 90 (each test its own). Children are reaped by libs/launch even when a test fails.
set(campaign_bins harbour harbour-logger harbour-plant harbour-pilot)

harbour_add_test(campaign_test SOURCES campaign_test.cpp
  DEPS harbour::launch harbour::logstore harbour::test_common
  TIMEOUT 180
  ENVIRONMENT "CYCLONEDDS_URI=file://${HARBOUR_TEST_DDS_CONFIG}")
target_compile_definitions(campaign_test PRIVATE HARBOUR_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(campaign_test ${campaign_bins})

harbour_add_test(logger_restart_test SOURCES logger_restart_test.cpp
  DEPS harbour::launch harbour::logstore harbour::dds
  TIMEOUT 180
  ENVIRONMENT "CYCLONEDDS_URI=file://${HARBOUR_TEST_DDS_CONFIG}")
target_compile_definitions(logger_restart_test PRIVATE HARBOUR_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(logger_restart_test ${campaign_bins})

harbour_add_test(stalled_logger_test SOURCES stalled_logger_test.cpp
  DEPS harbour::logstore harbour::test_common TIMEOUT 200)
target_compile_definitions(stalled_logger_test PRIVATE HARBOUR_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(stalled_logger_test ${campaign_bins})
