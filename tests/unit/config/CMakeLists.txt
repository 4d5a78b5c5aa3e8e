harbour_add_test(config_test SOURCES ship_file_test.cpp toml_reader_test.cpp parse_test.cpp
                 DEPS harbour::config harbour::dynamics harbour::common)
target_compile_definitions(config_test PRIVATE
                           HARBOUR_TEST_SHIP_FILE="${PROJECT_SOURCE_DIR}/deploy/ships/planing-9m45.toml"
                           HARBOUR_TEST_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
