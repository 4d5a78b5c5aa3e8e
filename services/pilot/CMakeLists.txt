# harbour-pilot: the demonstrator (docs/pilot.md) as a commander (services/commander_common).
harbour_add_executable(harbour-pilot SOURCES main.cpp
  DEPS harbour::commander harbour::guidance harbour::node)
