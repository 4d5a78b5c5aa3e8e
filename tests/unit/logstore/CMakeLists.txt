harbour_add_test(logstore_test SOURCES logstore_test.cpp DEPS harbour::logstore)
