# `harbour predict` as a user runs it: the real binary (which starts and reaps plant, controller
# and logger itself) on a model trained by `harbour train` from a `harbour campaign` log.
# Domains 82–89 (the navigation feed 82–85), (campaign 86, docking 87, far target 88, --db 89). The campaign + model are built
# once into this build directory (a file lock serialises the ctest processes that share them).
harbour_add_test(predict_cli_test SOURCES predict_cli_test.cpp
  DEPS harbour::test_common nlohmann_json::nlohmann_json
  TIMEOUT 420
  ENVIRONMENT "CYCLONEDDS_URI=file://${HARBOUR_TEST_DDS_CONFIG}")
add_dependencies(predict_cli_test harbour harbour-plant harbour-pilot harbour-logger
  harbour-controller harbour-nav)
target_compile_definitions(predict_cli_test PRIVATE
  HARBOUR_BIN="$<TARGET_FILE:harbour>"
  HARBOUR_TEST_OUT_DIR="${CMAKE_CURRENT_BINARY_DIR}")
