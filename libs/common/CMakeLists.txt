harbour_add_library(common SOURCES src/error.cpp src/parse.cpp)
