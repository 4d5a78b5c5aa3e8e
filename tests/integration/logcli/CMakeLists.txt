# The log CLI (runs, export) as a user runs it; no DDS.
harbour_add_test(logcli_test SOURCES logcli_test.cpp
  DEPS harbour::logstore harbour::test_common nlohmann_json::nlohmann_json)
target_compile_definitions(logcli_test PRIVATE HARBOUR_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(logcli_test harbour)
