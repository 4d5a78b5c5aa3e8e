# The `harbour` CLI: main.cpp plus one cmd_*.cpp per subcommand (each registers itself).
# The subcommand sources are compiled into the executable, not a static library, so their
# registrars are never dropped by the linker.
file(GLOB harbour_cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
# Pieces several subcommands share (the co-simulation session, flag handling, drawn batches of
# runs flown and summarised).
list(APPEND harbour_cli_sources ${CMAKE_CURRENT_SOURCE_DIR}/cosim_session.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/cli_flags.cpp ${CMAKE_CURRENT_SOURCE_DIR}/evaluation.cpp)
# Each subcommand declares what it links in cmd_<name>.cmake beside its source.
set(HARBOUR_CLI_DEPS harbour::common harbour::security cxxopts::cxxopts)
file(GLOB harbour_cli_dep_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cmake)
foreach(f IN LISTS harbour_cli_dep_files)
  include(${f})
endforeach()
list(REMOVE_DUPLICATES HARBOUR_CLI_DEPS)
harbour_add_executable(harbour SOURCES main.cpp ${harbour_cli_sources} DEPS ${HARBOUR_CLI_DEPS})
