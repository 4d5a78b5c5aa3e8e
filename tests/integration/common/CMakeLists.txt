# Header-only helpers of the integration suites: test_process.hpp (a child process owned by a
# test, killed and reaped whatever happens), gps_tools.hpp (a free loopback port, gpsfake in a
# process group), cli_harness.hpp (the CLI's side of the run protocol; its users link
# harbour::dds as well), cli_run.hpp (running the `harbour` binary
# and capturing its exit status and output) and collected_process.hpp (a launcher process whose
# output is kept; its users link harbour::launch). Added before the suites (folders in order).
add_library(harbour_test_common INTERFACE)
target_include_directories(harbour_test_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
add_library(harbour::test_common ALIAS harbour_test_common)
target_link_libraries(harbour_test_common INTERFACE harbour::node harbour::dds)
