# harbour-wave: the wave provider. The node class is a library (tests compose it in-process, the
# campaign CLI reuses its RunControl.waves conversion); main only wires flags to it.
harbour_add_library(wave_node SOURCES src/wave_node.cpp
  DEPS harbour::dds harbour::node harbour::protocol harbour::waves harbour::scenario harbour::common
       spdlog::spdlog)
harbour_add_executable(harbour-wave SOURCES main.cpp DEPS harbour::wave_node harbour::node)
