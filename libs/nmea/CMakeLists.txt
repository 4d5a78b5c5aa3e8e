# NMEA 0183: reading sentences from untrusted byte streams (checksums, field ranges, rejects
# counted by reason) and writing them (the simulated receiver). Pure C++, no DDS, no I/O.
file(GLOB harbour_nmea_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
harbour_add_library(nmea SOURCES ${harbour_nmea_sources} DEPS harbour::common)
