# `harbour speed-cut`: dynamics, waves, guidance and the scenario/ship files, in-process.
list(APPEND HARBOUR_CLI_DEPS harbour::dynamics harbour::waves harbour::guidance harbour::scenario harbour::config)
