# Scenario files (deploy/scenarios/*.toml): conditions, start headings, berth, tolerances, run
# settings and wave parameters for a campaign. Strict (file:line:key), on libs/config's reader.
harbour_add_library(scenario SOURCES src/scenario.cpp
                    DEPS harbour::waves harbour::dynamics harbour::common
                    PRIVATE_DEPS harbour::config)
# Installed layout: <prefix>/share/harbour/{scenarios,waves}/ beside the ship files.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/deploy/scenarios ${PROJECT_SOURCE_DIR}/deploy/waves
        DESTINATION share/harbour)
