# harbour-nav's input side: text lines from a real receiver (TCP, UDP, a serial port, a log file
# replayed) and gpsd's reports through libgps, each stamped with the wall time it was received.
# I/O only: decoding the sentences is libs/nmea's, estimating the state libs/nav's.
harbour_add_library(nav_io
  SOURCES src/line_splitter.cpp src/source_url.cpp src/source.cpp src/tcp_source.cpp
          src/udp_source.cpp src/serial_source.cpp src/file_source.cpp src/gpsd_client.cpp
  DEPS harbour::nav harbour::common Threads::Threads
  PRIVATE_DEPS PkgConfig::LIBGPS)

# harbour-nav: the node that publishes what nav_io reads as the vessel's ShipState, following its
# runs (a library, so that tests can compose it), and main, which wires the flags to it.
harbour_add_library(nav_node SOURCES src/nav_node.cpp
  DEPS harbour::nav_io harbour::nav harbour::nmea harbour::dds harbour::node harbour::protocol
       harbour::common spdlog::spdlog fmt::fmt)
harbour_add_executable(harbour-nav SOURCES main.cpp DEPS harbour::nav_node harbour::node)
