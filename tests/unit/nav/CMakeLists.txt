harbour_add_test(nav_test
                 SOURCES local_frame_test.cpp harbour_file_test.cpp estimator_test.cpp
                         sentence_mapper_test.cpp replay_test.cpp
                 DEPS harbour::nav harbour::config harbour::common ${GeographicLib_LIBRARIES})
target_compile_definitions(nav_test PRIVATE
                           HARBOUR_TEST_HARBOUR_FILE="${PROJECT_SOURCE_DIR}/deploy/harbours/example.toml"
                           HARBOUR_TEST_SHIP_FILE="${PROJECT_SOURCE_DIR}/deploy/ships/planing-9m45.toml"
                           HARBOUR_TEST_NAV_LOGS="${PROJECT_SOURCE_DIR}/../shared/nav-logs")
# The simulated receiver (plant state → NMEA sentences).
harbour_add_test(nav_simulated_receiver_test SOURCES simulated_receiver_test.cpp DEPS harbour::nav)
