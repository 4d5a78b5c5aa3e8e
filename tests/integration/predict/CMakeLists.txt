# `harbour predict` as a user runs it: the real binary (which starts and reaps plant, controller
# and logger itself) on a model trained by `harbour train` from a `harbour campaign` log.
# Domains 212–219 (campaign 212, docking 213, the navigation feed 214–217, far target 218, --db
# 219) and 89 for the refusals, which never join. The campaign + model are built
# once into this build directory (a file lock serialises the ctest processes that share them).
harbour_add_test(predict_cli_test SOURCES predict_cli_test.cpp
  DEPS harbour::test_common nlohmann_json::nlohmann_json
  TIMEOUT 420
  COSTS predict_cli.docks_table_4_calm_through_gpsd 140
  ENVIRONMENT "CYCLONEDDS_URI=file://${HARBOUR_TEST_DDS_CONFIG}")
add_dependencies(predict_cli_test harbour harbour-plant harbour-pilot harbour-logger
  harbour-controller harbour-nav)
target_compile_definitions(predict_cli_test PRIVATE
  HARBOUR_BIN="$<TARGET_FILE:harbour>"
  HARBOUR_TEST_OUT_DIR="${CMAKE_CURRENT_BINARY_DIR}")
