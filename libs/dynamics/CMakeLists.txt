harbour_add_library(dynamics SOURCES src/model.cpp src/parse_state.cpp DEPS harbour::common)
