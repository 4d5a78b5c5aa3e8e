# cmake -DSRC=DIR -DOUT=DIR -P files_corpus.cmake: the seed corpus of files_fuzz, every shipped
# file of deploy/ with its parser's selector byte in front (see files_fuzz.cpp).
file(MAKE_DIRECTORY ${OUT})
foreach(pair "s;ships/*.toml" "c;scenarios/*.toml" "l;launch/*.toml" "h;harbours/*.toml"
             "w;waves/*.csv")
  list(GET pair 0 kind)
  list(GET pair 1 pattern)
  file(GLOB files ${SRC}/${pattern})
  foreach(f IN LISTS files)
    get_filename_component(name ${f} NAME)
    # The first 12 kB (libFuzzer's -max_len is 16 kB): the wave table's header and first rows.
    file(READ ${f} content LIMIT 12000)
    file(WRITE ${OUT}/${kind}_${name} "${kind}${content}")
  endforeach()
endforeach()
foreach(spec "random:20" "random:50:7" "grid:-60:60:30")
  string(REPLACE ":" "_" name "${spec}")
  file(WRITE ${OUT}/p_${name} "p${spec}")
endforeach()
foreach(spec "random" "random:7" "fixed")
  string(REPLACE ":" "_" name "${spec}")
  file(WRITE ${OUT}/b_${name} "b${spec}")
endforeach()
# A small model as harbour train writes one (1 layer of 2, 5 epochs: fuzz/seed_model.json).
file(READ ${CMAKE_CURRENT_LIST_DIR}/seed_model.json model)
file(WRITE ${OUT}/m_seed_model.json "m${model}")
