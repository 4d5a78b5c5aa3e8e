# Errors, parsing, simulated time and the process's shutdown signals: no DDS, no other harbour lib.
harbour_add_library(common
  SOURCES src/error.cpp src/parse.cpp src/signals.cpp
  DEPS Threads::Threads)

# version.hpp: the build's version (cmake/HarbourVersion.cmake), generated into the build tree.
configure_file(version.hpp.in ${CMAKE_BINARY_DIR}/generated/harbour/common/version.hpp @ONLY)
target_include_directories(harbour_common PUBLIC ${CMAKE_BINARY_DIR}/generated)
