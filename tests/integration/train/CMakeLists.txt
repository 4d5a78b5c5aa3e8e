# `harbour train` end to end: the real binary on logs written by logstore; no DDS.
harbour_add_test(train_cli_test SOURCES train_cli_test.cpp
  DEPS harbour::ann harbour::logstore nlohmann_json::nlohmann_json
  LABELS integration TIMEOUT 300)
target_compile_definitions(train_cli_test PRIVATE HARBOUR_BIN="$<TARGET_FILE:harbour>")
add_dependencies(train_cli_test harbour)
