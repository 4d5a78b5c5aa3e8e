# How precisely the plant keeps the wall clock in real time (warp 1), for
# bench/realtime/rt_bench.sh: one real-time run through running plant + pilot processes, the
# arrival of every ShipState stamped by a separate subscriber (docs/benchmarks.md).
harbour_add_executable(harbour-bench-rt NO_INSTALL SOURCES rt_jitter.cpp
  DEPS harbour::client harbour::dds harbour::node harbour::protocol harbour::common)
# The machine's own wake-up lateness from an absolute sleep, nothing else involved.
harbour_add_executable(harbour-bench-sleep NO_INSTALL SOURCES sleep_jitter.cpp)
