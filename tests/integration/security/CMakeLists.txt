# DDS-Security with real processes on loopback (domain 63): a secured campaign and deployment,
# rogues from another CA and without rights, unsecured participants, expired permissions.
add_test(NAME security_deployment
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/security_test.sh ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}
          ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(security_deployment PROPERTIES
  LABELS "integration;security" TIMEOUT 240
  ENVIRONMENT CYCLONEDDS_URI=file://${HARBOUR_TEST_DDS_CONFIG})
