list(APPEND HARBOUR_CLI_DEPS harbour::ann harbour::logstore harbour::scenario harbour::dynamics harbour::config)
