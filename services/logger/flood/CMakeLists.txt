# A producer that outpaces the logger and the check of what it stored (not installed): used by
# the logger's load benchmark (bench/logger) and its SIGKILL test (tests/integration/logger).
harbour_add_library(flood SOURCES src/flood.cpp DEPS harbour::dds harbour::logstore)
