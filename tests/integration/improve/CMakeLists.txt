# `harbour improve` as a user runs it: the real binary (which starts and reaps plant, controller,
# pilot in shadow and logger itself every round) on a model trained by `harbour train` from a small
# `harbour campaign`, built once into this build directory under a file lock, and the models it
# writes measured by `harbour evaluate`. Domains 150–159 (fixture campaign 159).
harbour_add_test(improve_cli_test SOURCES improve_cli_test.cpp
  DEPS harbour::test_common harbour::logstore nlohmann_json::nlohmann_json
  TIMEOUT 90
  ENVIRONMENT "CYCLONEDDS_URI=file://${HARBOUR_TEST_DDS_CONFIG}")
add_dependencies(improve_cli_test harbour harbour-plant harbour-pilot harbour-logger
  harbour-controller)
target_compile_definitions(improve_cli_test PRIVATE
  HARBOUR_BIN="$<TARGET_FILE:harbour>"
  HARBOUR_TEST_OUT_DIR="${CMAKE_CURRENT_BINARY_DIR}")
