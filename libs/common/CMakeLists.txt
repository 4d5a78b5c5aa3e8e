# Errors, parsing, simulated time and the process's shutdown signals: no DDS, no other harbour lib.
harbour_add_library(common
  SOURCES src/error.cpp src/parse.cpp src/signals.cpp
  DEPS Threads::Threads)
