# harbour-pilot: the §7 demonstrator as a commander (services/commander_common).
harbour_add_executable(harbour-pilot SOURCES main.cpp
  DEPS harbour::commander harbour::guidance harbour::node)
