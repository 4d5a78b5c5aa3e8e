# Ship files and other TOML configuration (toml++), strict: file:line:key on every problem.
harbour_add_library(config SOURCES src/toml_reader.cpp src/ship_file.cpp
                    DEPS harbour::dynamics harbour::common
                    PRIVATE_DEPS tomlplusplus::tomlplusplus)
# find_share_file() looks in <bin>/../share/harbour (installed, and the build tree's mirror of it:
# cmake/HarbourShare.cmake), after $HARBOUR_SHARE_DIR.
