# The DDS layer in-process on private domains 10–19 (one per test case, so parallel ctest never
# lets two cases see each other), pinned to loopback.
harbour_add_test(dds_layer_test SOURCES dds_layer_test.cpp DEPS harbour::dds
  ENVIRONMENT CYCLONEDDS_URI=file://${HARBOUR_TEST_DDS_CONFIG} TIMEOUT 60)
