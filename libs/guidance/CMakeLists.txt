# The docking criterion every commander shares and the §7 demonstrator; pure functions, no DDS.
harbour_add_library(guidance SOURCES src/docking.cpp DEPS harbour::dynamics harbour::common)
