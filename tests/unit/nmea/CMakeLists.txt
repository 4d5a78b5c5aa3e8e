# The NMEA writer (what the simulated receiver sends).
harbour_add_test(nmea_writer_test SOURCES writer_test.cpp DEPS harbour::nmea)
