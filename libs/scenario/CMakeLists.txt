# Scenario files (deploy/scenarios/*.toml): conditions, start headings or a box of random starts,
# berth or a box of random berths, tolerances, run settings and wave parameters for a campaign.
# Strict (file:line:key), on libs/config's reader. starts.cpp / berths.cpp: the --starts and
# --berths specs and their platform-independent draws (draw.cpp: what the two share).
harbour_add_library(scenario SOURCES src/scenario.cpp src/starts.cpp src/berths.cpp src/draw.cpp
                    DEPS harbour::waves harbour::dynamics harbour::common
                    PRIVATE_DEPS harbour::config)
