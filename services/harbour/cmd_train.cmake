list(APPEND HARBOUR_CLI_DEPS harbour::dataset harbour::ann harbour::dds harbour::config)
list(APPEND HARBOUR_CLI_DEPS harbour::node harbour::protocol)
