# The logger's ceiling against SQLite's own insert rate (docs/benchmarks.md, "The logger under
# load"); load.sh beside it drives the logger with a lockstep campaign instead.
harbour_add_executable(harbour-bench-logger-flood NO_INSTALL SOURCES flood.cpp
  DEPS harbour::flood harbour::launch harbour::config harbour::common SQLite::SQLite3)
add_dependencies(harbour-bench-logger-flood harbour-logger)
