# `harbour nav-decode` end to end: the real binary on each real receiver log, its CSV rows and
# JSON counts against a decoding and a local frame computed in the test, and its bad-input exits.
harbour_add_test(nav_decode_test SOURCES nav_decode_test.cpp
                 DEPS nlohmann_json::nlohmann_json ${GeographicLib_LIBRARIES}
                 TIMEOUT 120)
target_include_directories(nav_decode_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/integration/common
                           ${GeographicLib_INCLUDE_DIRS})
target_compile_definitions(nav_decode_test PRIVATE
                           HARBOUR_BIN="$<TARGET_FILE:harbour>"
                           HARBOUR_NAV_LOGS="${PROJECT_SOURCE_DIR}/../shared/nav-logs")
add_dependencies(nav_decode_test harbour)
