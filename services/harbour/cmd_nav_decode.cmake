# `harbour nav-decode`: the NMEA reader and the harbour's local frame.
list(APPEND HARBOUR_CLI_DEPS harbour::nmea harbour::nav nlohmann_json::nlohmann_json)
