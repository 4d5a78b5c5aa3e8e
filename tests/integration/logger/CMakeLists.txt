# harbour-logger as a process, fed by an in-test publisher on loopback (domains 40–41).
harbour_add_test(logger_test SOURCES logger_test.cpp
  DEPS harbour::launch harbour::logstore harbour::dds
  TIMEOUT 120
  ENVIRONMENT "CYCLONEDDS_URI=file://${HARBOUR_TEST_DDS_CONFIG}")
target_compile_definitions(logger_test PRIVATE HARBOUR_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(logger_test harbour-logger)
