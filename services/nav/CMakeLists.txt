# harbour-nav's input side: text lines from a real receiver (TCP, UDP, a serial port, a log file
# replayed) and gpsd's reports through libgps, each stamped with the wall time it was received.
# I/O only: decoding the sentences is libs/nmea's, estimating the state libs/nav's.
harbour_add_library(nav_io
  SOURCES src/line_splitter.cpp src/source_url.cpp src/source.cpp src/tcp_source.cpp
          src/udp_source.cpp src/serial_source.cpp src/file_source.cpp src/gpsd_client.cpp
  DEPS harbour::nav harbour::common Threads::Threads
  PRIVATE_DEPS PkgConfig::LIBGPS)
