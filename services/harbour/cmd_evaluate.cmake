list(APPEND HARBOUR_CLI_DEPS harbour::ann harbour::scenario harbour::guidance harbour::config
  nlohmann_json::nlohmann_json)
