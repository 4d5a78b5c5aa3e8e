harbour_add_test(launch_test SOURCES launch_test.cpp DEPS harbour::launch TIMEOUT 60)
harbour_add_test(placement_test SOURCES placement_test.cpp DEPS harbour::launch TIMEOUT 30)
