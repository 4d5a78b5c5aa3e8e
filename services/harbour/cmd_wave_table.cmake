# `harbour wave-table`: the wave library's table writer, the ship file for the box.
list(APPEND HARBOUR_CLI_DEPS harbour::waves harbour::scenario harbour::config)
