# What every harbour service's main shares: the common flags, logging set-up, exit-code mapping.
harbour_add_library(node SOURCES src/service_main.cpp
  DEPS harbour::common harbour::config harbour::dynamics cxxopts::cxxopts spdlog::spdlog)
