# The fuzz tier: the libFuzzer targets, each for a bounded time, through scripts/fuzz.sh, which
# builds them with clang 14 in a sanitized tree of its own under this build tree (only the fuzz
# targets and the libraries they link). About 60 s of fuzzing (20 s for each of the three targets)
# plus the clang build.
find_program(HARBOUR_CLANGXX NAMES clang++-14 clang++)
if(NOT HARBOUR_CLANGXX)
  message(STATUS "clang++ not found: the fuzz tests are not registered")
  return()
endif()
add_test(NAME fuzz_targets COMMAND ${PROJECT_SOURCE_DIR}/scripts/fuzz.sh 60)
# Started first (COST) and built with one compile job: it then takes one of CTest's slots, like
# any other test, instead of both cores at the end of the run while the other slot stands idle.
set_tests_properties(fuzz_targets PROPERTIES
  LABELS "fuzz;nmea;config;protocol"
  TIMEOUT 900
  COST 1000
  ENVIRONMENT "HARBOUR_FUZZ_BUILD_DIR=${CMAKE_BINARY_DIR}/fuzz;HARBOUR_FUZZ_JOBS=1")
