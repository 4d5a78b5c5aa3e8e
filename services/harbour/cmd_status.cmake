list(APPEND HARBOUR_CLI_DEPS harbour::client harbour::security)
