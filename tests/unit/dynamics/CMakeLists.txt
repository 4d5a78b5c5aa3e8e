harbour_add_test(dynamics_test SOURCES check_figures_test.cpp DEPS harbour::dynamics)
