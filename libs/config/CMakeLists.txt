# Ship files and other TOML configuration (toml++), strict: file:line:key on every problem.
harbour_add_library(config SOURCES src/toml_reader.cpp src/ship_file.cpp
                    DEPS harbour::dynamics harbour::common
                    PRIVATE_DEPS tomlplusplus::tomlplusplus)
# Last resort for find_share_file(): the source tree this build came from.
target_compile_definitions(harbour_config PRIVATE
                           HARBOUR_SOURCE_DEPLOY_DIR="${PROJECT_SOURCE_DIR}/deploy")
# Installed layout: <prefix>/bin/harbour finds <prefix>/share/harbour/ships/*.toml.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/deploy/ships DESTINATION share/harbour)
