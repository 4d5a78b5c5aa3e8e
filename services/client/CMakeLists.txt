# The driving side of the run protocol over DDS (protocol::run_client behind the topics): shared
# by the CLI's campaigns and predictions, the integration tests and the benchmarks.
harbour_add_library(client SOURCES src/client_node.cpp
  DEPS harbour::dds harbour::node harbour::protocol harbour::common)
