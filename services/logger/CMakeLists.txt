# harbour-logger: the node class is a library (tests can compose it in-process); main only wires.
harbour_add_library(logger SOURCES src/logger_node.cpp
  DEPS harbour::dds harbour::node harbour::protocol harbour::logstore harbour::common spdlog::spdlog
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
harbour_add_executable(harbour-logger SOURCES main.cpp DEPS harbour::logger harbour::node)
add_subdirectory(flood)
