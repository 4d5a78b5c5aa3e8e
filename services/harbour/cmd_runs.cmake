list(APPEND HARBOUR_CLI_DEPS harbour::logstore nlohmann_json::nlohmann_json)
