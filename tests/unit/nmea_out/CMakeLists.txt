# The NMEA network output over 127.0.0.1: TCP fan-out, a stalled reader dropped, UDP datagrams.
harbour_add_test(nmea_out_test SOURCES nmea_out_test.cpp DEPS harbour::nmea_out TIMEOUT 60)
