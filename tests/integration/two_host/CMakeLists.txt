# Two hosts as two network namespaces joined by a veth pair with link-local addresses: the boat
# (plant standing in for the feed, controller, logger) and the shore (shore.toml under
# `harbour up`, the trainer, the operator's run). Needs root and `ip netns`; skipped otherwise.
add_test(NAME two_host_deployment
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/two_host_test.sh ${PROJECT_SOURCE_DIR}
          ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(two_host_deployment PROPERTIES
  LABELS "integration;deploy" TIMEOUT 240 SKIP_RETURN_CODE 77)
