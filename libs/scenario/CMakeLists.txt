# Scenario files (deploy/scenarios/*.toml): conditions, start headings or a box of random starts,
# berth, tolerances, run settings and wave parameters for a campaign. Strict (file:line:key), on
# libs/config's reader. starts.cpp: the --starts spec and the platform-independent draw.
harbour_add_library(scenario SOURCES src/scenario.cpp src/starts.cpp
                    DEPS harbour::waves harbour::dynamics harbour::common
                    PRIVATE_DEPS harbour::config)
