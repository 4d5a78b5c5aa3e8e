# The CLI side of a lockstep campaign, for bench/cosim/cosim_bench.sh: publishes DockingGoal +
# RunControl START per heading, waits for each terminal RunEvent, reports steps per second.
harbour_add_executable(harbour-bench-cosim NO_INSTALL SOURCES cosim_driver.cpp DEPS harbour::client harbour::dds harbour::common)
