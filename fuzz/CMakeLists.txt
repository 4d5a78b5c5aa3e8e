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

# Every file parser behind one selector byte (files_fuzz.cpp); seeds: the shipped deploy/ files.
add_executable(files_fuzz files_fuzz.cpp)
target_link_libraries(files_fuzz PRIVATE harbour::config harbour::scenario harbour::launch
  harbour::nav harbour::ann harbour::waves harbour::common)
target_link_options(files_fuzz PRIVATE -fsanitize=fuzzer)
harbour_set_warnings(files_fuzz)
set(files_seed_dir ${CMAKE_CURRENT_BINARY_DIR}/corpus/files_seed)
add_custom_target(files_fuzz_corpus
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR}/deploy -DOUT=${files_seed_dir}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/files_corpus.cmake
  COMMENT "Seed corpus for files_fuzz from the shipped files")
add_dependencies(files_fuzz files_fuzz_corpus)

# Every IDL sample a service accepts, decoded from raw CDR bytes by Cyclone's own serdata into the
# services' handlers (samples_fuzz.cpp). Seeds: real samples of every kind and short runs,
# serialized by Cyclone and checked to decode back to the same bytes (samples_seeds.cpp).
add_library(samples_fuzz_codec STATIC samples_codec.cpp)
target_link_libraries(samples_fuzz_codec PUBLIC harbour::dds)
harbour_set_warnings(samples_fuzz_codec)
add_executable(samples_fuzz samples_fuzz.cpp)
target_link_libraries(samples_fuzz PRIVATE samples_fuzz_codec harbour::node harbour::protocol
  harbour::controller harbour::scenario harbour::guidance spdlog::spdlog)
target_link_options(samples_fuzz PRIVATE -fsanitize=fuzzer)
harbour_set_warnings(samples_fuzz)
add_executable(samples_fuzz_seeds samples_seeds.cpp)
target_link_libraries(samples_fuzz_seeds PRIVATE samples_fuzz_codec harbour::node)
harbour_set_warnings(samples_fuzz_seeds)
set(samples_seed_dir ${CMAKE_CURRENT_BINARY_DIR}/corpus/samples_seed)
add_custom_target(samples_fuzz_corpus
  COMMAND samples_fuzz_seeds ${samples_seed_dir} ${CMAKE_CURRENT_SOURCE_DIR}/seed_model.json
  DEPENDS samples_fuzz_seeds
  COMMENT "Seed corpus for samples_fuzz: real samples serialized by Cyclone")
add_dependencies(samples_fuzz samples_fuzz_corpus)
