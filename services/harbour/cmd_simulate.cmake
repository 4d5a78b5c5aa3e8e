# `harbour simulate`: the dynamics library and the ship-file loader, in-process (no DDS).
list(APPEND HARBOUR_CLI_DEPS harbour::dynamics harbour::config)
