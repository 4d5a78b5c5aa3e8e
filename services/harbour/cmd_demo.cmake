list(APPEND HARBOUR_CLI_DEPS harbour::launch nlohmann_json::nlohmann_json)
