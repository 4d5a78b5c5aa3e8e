list(APPEND HARBOUR_CLI_DEPS harbour::ann harbour::dataset harbour::logstore harbour::scenario
  harbour::config nlohmann_json::nlohmann_json)
list(APPEND HARBOUR_CLI_DEPS harbour::trainer)
