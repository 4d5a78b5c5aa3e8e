# What every harbour service's main shares: the common flags, logging set-up, exit-code mapping,
# and serve() (harbour/node/serve.hpp: signals, run, clean-shutdown line).
# convert.hpp is the DDS edge (IDL types ⇄ the run protocol's types) and presence.hpp the
# readiness handshake every node takes part in.
harbour_add_library(node SOURCES src/service_main.cpp src/convert.cpp src/presence.cpp src/outlet.cpp src/state_view.cpp
  DEPS harbour::common harbour::config harbour::dds harbour::dynamics harbour::protocol harbour::security
       cxxopts::cxxopts spdlog::spdlog)
