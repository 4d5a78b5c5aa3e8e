# Sending NMEA sentences to the network: a TCP server any number of readers (gpsd, harbour-nav)
# connect to, or UDP datagrams to one address. Never blocks its caller (the plant's real-time
# stepping thread): a client that cannot keep up is dropped.
harbour_add_library(nmea_out SOURCES src/nmea_out.cpp DEPS harbour::common)
