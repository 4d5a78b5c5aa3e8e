# The docking criterion every commander shares and the demonstrator pilot (docs/pilot.md); pure
# functions, no DDS.
harbour_add_library(guidance SOURCES src/docking.cpp DEPS harbour::dynamics harbour::common)
