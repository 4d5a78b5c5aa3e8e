# The commander side of the run protocol, shared by every commander (pilot, ANN controller):
# ShipState in, ShipCommand out, the shared docking check, DOCKED/FAULT RunEvents. A commander
# differs only in its policy (state → command).
harbour_add_library(commander SOURCES src/commander_node.cpp
  DEPS harbour::dds harbour::node harbour::protocol harbour::guidance harbour::dynamics harbour::common
       spdlog::spdlog)
