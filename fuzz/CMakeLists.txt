# libFuzzer targets, built only with clang (HARBOUR_BUILD_FUZZ=ON; scripts/fuzz.sh configures
# such a tree). The whole tree is compiled with coverage instrumentation and ASan/UBSan (top-level
# CMakeLists.txt), but only the targets here and the libraries they need are built.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "HARBOUR_BUILD_FUZZ needs clang (libFuzzer), got ${CMAKE_CXX_COMPILER_ID}: "
    "configure with CC=clang-14 CXX=clang++-14, as scripts/fuzz.sh does")
endif()

add_executable(nmea_reader_fuzz nmea_reader_fuzz.cpp)
target_link_libraries(nmea_reader_fuzz PRIVATE harbour::nmea)
target_link_options(nmea_reader_fuzz PRIVATE -fsanitize=fuzzer)
harbour_set_warnings(nmea_reader_fuzz)

# The seed corpus: the real receiver logs, copied at build time (never into the repository).
set(HARBOUR_NAV_LOGS ${PROJECT_SOURCE_DIR}/../shared/nav-logs)
set(seed_dir ${CMAKE_CURRENT_BINARY_DIR}/corpus/nmea_reader_seed)
add_custom_target(nmea_reader_fuzz_corpus
  COMMAND ${CMAKE_COMMAND} -DLOGS=${HARBOUR_NAV_LOGS} -DOUT=${seed_dir}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/seed_corpus.cmake
  COMMENT "Seed corpus for nmea_reader_fuzz from the receiver logs")
add_dependencies(nmea_reader_fuzz nmea_reader_fuzz_corpus)
