# `harbour up` with launch files of shell children (no DDS), and the shipped calm.toml parsed.
harbour_add_test(up_test SOURCES up_test.cpp DEPS harbour::launch TIMEOUT 120)
target_compile_definitions(up_test PRIVATE HARBOUR_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
                                           HARBOUR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(up_test harbour)
