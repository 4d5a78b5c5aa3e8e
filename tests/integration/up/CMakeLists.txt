# `harbour up` with launch files of shell children (no DDS), and the shipped calm.toml parsed.
harbour_add_test(up_test SOURCES up_test.cpp DEPS harbour::launch TIMEOUT 120)
target_compile_definitions(up_test PRIVATE HARBOUR_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
                                           HARBOUR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(up_test harbour)

# Attached campaigns and `harbour status` against processes `harbour up` started (real DDS,
# domains 95, 96 and 98, loopback), and the shipped learn.toml learning while it flies.
harbour_add_test(attach_test SOURCES attach_test.cpp
  DEPS harbour::launch harbour::logstore harbour::test_common TIMEOUT 180
  ENVIRONMENT CYCLONEDDS_URI=file://${HARBOUR_TEST_DDS_CONFIG})
target_compile_definitions(attach_test PRIVATE HARBOUR_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
                                               HARBOUR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(attach_test harbour harbour-plant harbour-pilot harbour-logger
  harbour-controller harbour-trainer)
