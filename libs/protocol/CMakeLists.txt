# The run protocol as pure code (no DDS, no threads, an injected clock): the plant side of a
# vessel's runs, the commander and wave provider sides, the freshness guard, the readiness
# handshake, and the run client that the CLI, tests and benchmarks share (docs/protocol.md).
harbour_add_library(protocol
  SOURCES src/types.cpp src/peers.cpp src/plant_run.cpp src/commander_run.cpp src/wave_run.cpp
          src/run_client.cpp
  DEPS harbour::dynamics harbour::guidance harbour::waves harbour::common fmt::fmt)
