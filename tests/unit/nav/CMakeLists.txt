# The simulated receiver (plant state → NMEA sentences).
harbour_add_test(nav_simulated_receiver_test SOURCES simulated_receiver_test.cpp DEPS harbour::nav)
