# What every harbour service's main shares: the common flags, logging set-up, exit-code mapping,
# and serve() (harbour/node/serve.hpp: signals, run, clean-shutdown line).
harbour_add_library(node SOURCES src/service_main.cpp
  DEPS harbour::common harbour::config harbour::dds harbour::dynamics cxxopts::cxxopts spdlog::spdlog)
