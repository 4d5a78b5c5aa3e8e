list(APPEND HARBOUR_CLI_DEPS harbour::dds harbour::launch harbour::logstore harbour::config harbour::guidance harbour::dynamics harbour::scenario harbour::waves harbour::client harbour::protocol)
