# harbour-logger as a process, fed by an in-test publisher on loopback (domains 40–42); the
# live-feed case reads the log back with the harbour CLI.
harbour_add_test(logger_test SOURCES logger_test.cpp
  DEPS harbour::launch harbour::logstore harbour::dds harbour::test_common
    nlohmann_json::nlohmann_json
  TIMEOUT 120
  ENVIRONMENT "CYCLONEDDS_URI=file://${HARBOUR_TEST_DDS_CONFIG}")
target_compile_definitions(logger_test PRIVATE HARBOUR_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(logger_test harbour-logger harbour)

# harbour-logger SIGKILLed at random moments under harbour::flood's producer (domain 211), then
# restarted on the same file; prints its seed and kill times.
harbour_add_test(logger_sigkill_test SOURCES logger_sigkill_test.cpp
  DEPS harbour::flood harbour::launch harbour::logstore harbour::dds harbour::test_common
  TIMEOUT 150
  ENVIRONMENT "CYCLONEDDS_URI=file://${HARBOUR_TEST_DDS_CONFIG}")
target_compile_definitions(logger_sigkill_test PRIVATE HARBOUR_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(logger_sigkill_test harbour-logger)
