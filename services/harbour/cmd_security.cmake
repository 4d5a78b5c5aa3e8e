list(APPEND HARBOUR_CLI_DEPS harbour::security)
