# `harbour evaluate` as a user runs it: the real binary (which starts and reaps plant, controller
# and logger itself) on a model trained by `harbour train` from a small `harbour campaign`, built
# once into this build directory under a file lock. Domains 140–149 (fixture campaign 149). The
# expected draws come from libs/scenario directly.
harbour_add_test(evaluate_cli_test SOURCES evaluate_cli_test.cpp
  DEPS harbour::test_common harbour::scenario nlohmann_json::nlohmann_json
  TIMEOUT 120
  ENVIRONMENT "CYCLONEDDS_URI=file://${HARBOUR_TEST_DDS_CONFIG}")
add_dependencies(evaluate_cli_test harbour harbour-plant harbour-pilot harbour-logger
  harbour-controller)
target_compile_definitions(evaluate_cli_test PRIVATE
  HARBOUR_BIN="$<TARGET_FILE:harbour>"
  HARBOUR_TEST_OUT_DIR="${CMAKE_CURRENT_BINARY_DIR}")
