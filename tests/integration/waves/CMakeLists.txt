# harbour-wave with the real plant and pilot as processes on loopback, domains 50–59 (one per
# case), a test-side participant playing the CLI. Children are killed and reaped even on failure.
harbour_add_test(wave_provider_test SOURCES wave_provider_test.cpp
  DEPS harbour::dds harbour::wave_node harbour::waves harbour::test_common
  LABELS waves ENVIRONMENT CYCLONEDDS_URI=file://${HARBOUR_TEST_DDS_CONFIG} TIMEOUT 300)
add_dependencies(wave_provider_test harbour-plant harbour-pilot harbour-wave)
target_compile_definitions(wave_provider_test PRIVATE
  HARBOUR_PLANT_EXE="$<TARGET_FILE:harbour-plant>"
  HARBOUR_PILOT_EXE="$<TARGET_FILE:harbour-pilot>"
  HARBOUR_WAVE_EXE="$<TARGET_FILE:harbour-wave>"
  HARBOUR_TEST_OUT_DIR="${CMAKE_CURRENT_BINARY_DIR}")

# The CLI's waves commands (wave-table, speed-cut, campaign --conditions waves, export), domain 56.
harbour_add_test(wave_cli_test SOURCES wave_cli_test.cpp DEPS harbour::waves harbour::test_common
  LABELS waves ENVIRONMENT CYCLONEDDS_URI=file://${HARBOUR_TEST_DDS_CONFIG} TIMEOUT 300)
add_dependencies(wave_cli_test harbour harbour-plant harbour-pilot harbour-wave harbour-logger)
target_compile_definitions(wave_cli_test PRIVATE
  HARBOUR_CLI_EXE="$<TARGET_FILE:harbour>"
  HARBOUR_TEST_OUT_DIR="${CMAKE_CURRENT_BINARY_DIR}")
