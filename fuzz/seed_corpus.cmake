# cmake -DLOGS=DIR -DOUT=DIR -P seed_corpus.cmake: the seed corpus of nmea_reader_fuzz. Each log
# (its first 400 kB) is cut into pieces of 3000 bytes (libFuzzer reads at most -max_len bytes of
# a seed), each prefixed with the control byte '?' (chunks of 64 bytes, checksums required), so
# that every sentence type of every log is in some seed and some seeds start mid-sentence.
file(MAKE_DIRECTORY ${OUT})
file(GLOB logs ${LOGS}/*.log)
if(NOT logs)
  message(WARNING "no receiver logs in ${LOGS}: the fuzzer starts from an empty corpus")
  return()
endif()
foreach(log IN LISTS logs)
  get_filename_component(name ${log} NAME_WE)
  file(READ ${log} content LIMIT 400000)
  string(LENGTH "${content}" size)
  set(at 0)
  set(index 0)
  while(at LESS size)
    string(SUBSTRING "${content}" ${at} 3000 piece)
    file(WRITE ${OUT}/${name}_${index} "?${piece}")
    math(EXPR at "${at} + 3000")
    math(EXPR index "${index} + 1")
  endwhile()
endforeach()
