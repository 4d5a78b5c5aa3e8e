list(APPEND HARBOUR_CLI_DEPS harbour::dataset harbour::ann harbour::dds harbour::config)
