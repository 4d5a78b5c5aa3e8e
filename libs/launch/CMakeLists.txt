# Child processes that are always reaped, prefixed output, and launch files (toml++). No DDS.
harbour_add_library(launch
  SOURCES src/process.cpp src/launch_file.cpp src/placement.cpp
  DEPS harbour::common Threads::Threads
  PRIVATE_DEPS harbour::config tomlplusplus::tomlplusplus)
