harbour_add_test(dynamics_test
                 SOURCES check_figures_test.cpp model_test.cpp cross_check_test.cpp
                 DEPS harbour::dynamics harbour::common Eigen3::Eigen)
