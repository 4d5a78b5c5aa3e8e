list(APPEND HARBOUR_CLI_DEPS harbour::dataset harbour::ann harbour::dds harbour::config
  harbour::trainer)
list(APPEND HARBOUR_CLI_DEPS harbour::node harbour::protocol)
