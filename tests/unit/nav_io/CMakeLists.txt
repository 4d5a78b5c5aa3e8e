# harbour-nav's input side: URL parsing, line splitting, and every byte source against an in-test
# peer on loopback (TCP server, UDP sender, a pseudo-terminal, the real logs replayed).
harbour_add_test(nav_io_tests
  SOURCES url_test.cpp splitter_test.cpp sources_test.cpp
  DEPS harbour::nav_io harbour::common
  TIMEOUT 60)
target_compile_definitions(nav_io_tests PRIVATE
  HARBOUR_NAV_LOGS="${PROJECT_SOURCE_DIR}/../shared/nav-logs")
