harbour_add_test(signals_test SOURCES signals_test.cpp DEPS harbour::common TIMEOUT 30)
