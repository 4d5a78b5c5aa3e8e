# The fuzz tier: the libFuzzer targets, each for a bounded time, through scripts/fuzz.sh, which
# builds them with clang 14 in a sanitized tree of its own under this build tree (only the fuzz
# targets and the libraries they link). About 40 s of fuzzing (20 s per target) plus the clang build.
find_program(HARBOUR_CLANGXX NAMES clang++-14 clang++)
if(NOT HARBOUR_CLANGXX)
  message(STATUS "clang++ not found: the fuzz tests are not registered")
  return()
endif()
add_test(NAME fuzz_targets COMMAND ${PROJECT_SOURCE_DIR}/scripts/fuzz.sh 40)
set_tests_properties(fuzz_targets PROPERTIES
  LABELS "fuzz;nmea;config"
  TIMEOUT 300
  ENVIRONMENT "HARBOUR_FUZZ_BUILD_DIR=${CMAKE_BINARY_DIR}/fuzz")
