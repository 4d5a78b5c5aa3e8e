# harbour-plant: the node class is a library (tests can compose it in-process); main only wires.
harbour_add_library(plant SOURCES src/plant_node.cpp
  DEPS harbour::dds harbour::node harbour::protocol harbour::dynamics harbour::nav harbour::nmea_out
  harbour::common spdlog::spdlog)
harbour_add_executable(harbour-plant SOURCES main.cpp DEPS harbour::plant harbour::node)
