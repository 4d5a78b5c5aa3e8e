# plant_node and commander_node composed in one process (nodes are libraries), domain 28.
harbour_add_test(plant_commander_test SOURCES plant_commander_test.cpp
  DEPS harbour::plant harbour::commander harbour::guidance
  ENVIRONMENT CYCLONEDDS_URI=file://${HARBOUR_TEST_DDS_CONFIG} TIMEOUT 60)
