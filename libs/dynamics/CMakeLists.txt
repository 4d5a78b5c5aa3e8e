harbour_add_library(dynamics SOURCES src/model.cpp DEPS harbour::common)
