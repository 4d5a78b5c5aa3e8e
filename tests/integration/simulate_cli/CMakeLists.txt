# `harbour simulate` end to end: the real binary, its CSV and its bad-input exit codes.
harbour_add_test(simulate_cli_test SOURCES simulate_cli_test.cpp
                 DEPS harbour::dynamics harbour::config harbour::common harbour::test_common
                 TIMEOUT 120)
target_compile_definitions(simulate_cli_test PRIVATE
                           HARBOUR_BIN="$<TARGET_FILE:harbour>"
                           HARBOUR_TEST_SHIP_FILE="${PROJECT_SOURCE_DIR}/deploy/ships/planing-9m45.toml")
add_dependencies(simulate_cli_test harbour)
