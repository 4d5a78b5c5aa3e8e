# harbour-controller with the real plant, pilot, logger and trainer as processes on loopback,
# domains 70–79 (one per case): behaviour cloning from a logged campaign docks an unseen heading,
# hot swap by ModelUpdate without a missed step, rpm 0 on a killed controller and on a stale
# state, FAULT + rpm 0 on a non-finite output, bad models refused with exit 2, a model from
# harbour-trainer taken between two steps, and a trainer killed mid-training leaving the last
# good model in place. Children always reaped.
harbour_add_test(controller_test SOURCES controller_test.cpp
  DEPS harbour::dds harbour::ann harbour::dataset harbour::logstore harbour::dynamics
    harbour::test_common
  ENVIRONMENT CYCLONEDDS_URI=file://${HARBOUR_TEST_DDS_CONFIG} TIMEOUT 300)
add_dependencies(controller_test harbour-plant harbour-pilot harbour-logger harbour-controller
  harbour-trainer)
target_compile_definitions(controller_test PRIVATE
  HARBOUR_PLANT_EXE="$<TARGET_FILE:harbour-plant>"
  HARBOUR_PILOT_EXE="$<TARGET_FILE:harbour-pilot>"
  HARBOUR_LOGGER_EXE="$<TARGET_FILE:harbour-logger>"
  HARBOUR_CONTROLLER_EXE="$<TARGET_FILE:harbour-controller>"
  HARBOUR_TRAINER_EXE="$<TARGET_FILE:harbour-trainer>"
  HARBOUR_TEST_OUT_DIR="${CMAKE_CURRENT_BINARY_DIR}")
