harbour_add_test(trainer_test SOURCES trainer_test.cpp DEPS harbour::trainer harbour::logstore)
