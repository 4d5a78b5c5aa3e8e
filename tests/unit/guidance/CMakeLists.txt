harbour_add_test(guidance_test SOURCES guidance_test.cpp DEPS harbour::guidance)
# The pilot closing the loop on the plant model in one process: validates guidance and dynamics
# against the demonstrator's known result (docs/pilot.md: 13 calm headings dock in 105–203 s).
harbour_add_test(guidance_closed_loop_test SOURCES closed_loop_test.cpp
  DEPS harbour::guidance harbour::dynamics)
