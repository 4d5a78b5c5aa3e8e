# The fault matrix: each process of a deployment killed or frozen at start-up, mid-run and
# between runs, lockstep and real time, one case per DDS domain (domain_ranges in the source), real
# processes on loopback. Children always reaped.
harbour_add_test(fault_matrix_test SOURCES fault_matrix_test.cpp
  DEPS harbour::dds harbour::ann harbour::test_common nlohmann_json::nlohmann_json
  ENVIRONMENT CYCLONEDDS_URI=file://${HARBOUR_TEST_DDS_CONFIG} TIMEOUT 120)
add_dependencies(fault_matrix_test harbour harbour-plant harbour-pilot harbour-controller
  harbour-wave harbour-logger harbour-nav harbour-dashboard)
target_compile_definitions(fault_matrix_test PRIVATE
  HARBOUR_CLI_EXE="$<TARGET_FILE:harbour>"
  HARBOUR_PLANT_EXE="$<TARGET_FILE:harbour-plant>"
  HARBOUR_PILOT_EXE="$<TARGET_FILE:harbour-pilot>"
  HARBOUR_CONTROLLER_EXE="$<TARGET_FILE:harbour-controller>"
  HARBOUR_WAVE_EXE="$<TARGET_FILE:harbour-wave>"
  HARBOUR_LOGGER_EXE="$<TARGET_FILE:harbour-logger>"
  HARBOUR_NAV_EXE="$<TARGET_FILE:harbour-nav>"
  HARBOUR_DASHBOARD_EXE="$<TARGET_FILE:harbour-dashboard>"
  HARBOUR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  HARBOUR_TEST_OUT_DIR="${CMAKE_CURRENT_BINARY_DIR}")

# The rows of the matrix that are not signals: a disk filling up under the logger, damaged log,
# model and ship files, and a partition (iptables on lo) of the pilot in real time; domains
# 128–130. The disk and partition parts need root and say SKIP without it.
add_test(NAME fault_disk_files_partition
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/disk_files_partition_test.sh ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}
          ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(fault_disk_files_partition PROPERTIES
  LABELS "integration;faults" TIMEOUT 240
  ENVIRONMENT CYCLONEDDS_URI=file://${HARBOUR_TEST_DDS_CONFIG})
