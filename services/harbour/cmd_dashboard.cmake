list(APPEND HARBOUR_CLI_DEPS harbour::launch harbour::config)
