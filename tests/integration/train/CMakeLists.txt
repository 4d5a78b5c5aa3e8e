# `harbour train` end to end: the real binary on logs written by logstore; --publish against a
# test-side DDS reader on the loopback config, domains 60–62.
harbour_add_test(train_cli_test SOURCES train_cli_test.cpp
  DEPS harbour::ann harbour::logstore harbour::dds harbour::test_common
  nlohmann_json::nlohmann_json
  TIMEOUT 300
  ENVIRONMENT "CYCLONEDDS_URI=file://${HARBOUR_TEST_DDS_CONFIG}")
target_compile_definitions(train_cli_test PRIVATE HARBOUR_BIN="$<TARGET_FILE:harbour>")
add_dependencies(train_cli_test harbour)
