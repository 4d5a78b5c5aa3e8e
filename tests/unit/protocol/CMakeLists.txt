# The run protocol on a simulated clock: every path of the plant, commander, wave-provider and
# client sides without DDS (fast: the whole suite runs in well under a second).
harbour_add_test(protocol_test SOURCES plant_run_test.cpp sides_test.cpp run_client_test.cpp
  DEPS harbour::protocol TIMEOUT 30)
