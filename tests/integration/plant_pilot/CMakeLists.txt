# harbour-plant and harbour-pilot as real processes on loopback, domains 20–29 (one per case),
# driven by a test-side participant that plays the CLI. Children are reaped even on failure.
harbour_add_test(plant_pilot_test SOURCES plant_pilot_test.cpp
  DEPS harbour::dds harbour::test_common
  ENVIRONMENT CYCLONEDDS_URI=file://${HARBOUR_TEST_DDS_CONFIG} TIMEOUT 120)
add_dependencies(plant_pilot_test harbour-plant harbour-pilot)
target_compile_definitions(plant_pilot_test PRIVATE
  HARBOUR_PLANT_EXE="$<TARGET_FILE:harbour-plant>"
  HARBOUR_PILOT_EXE="$<TARGET_FILE:harbour-pilot>"
  HARBOUR_TEST_OUT_DIR="${CMAKE_CURRENT_BINARY_DIR}")
