# The NMEA writer (what the simulated receiver sends).
harbour_add_test(nmea_writer_test SOURCES writer_test.cpp DEPS harbour::nmea)

# The NMEA reader: hand-written sentences of every type and reject reason, chunked feeding, and
# the real receiver logs (counts against an independent count, positions against gpsd's).
harbour_add_test(nmea_unit_tests
  SOURCES test_sentences.cpp test_stream.cpp test_logs.cpp
  DEPS harbour::nmea nlohmann_json::nlohmann_json
  LABELS nmea)
# The logs live beside the repository; the suites that need them skip when the folder is absent.
target_compile_definitions(nmea_unit_tests PRIVATE
  HARBOUR_NAV_LOGS="${PROJECT_SOURCE_DIR}/../shared/nav-logs")
