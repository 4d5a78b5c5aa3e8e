# The share directory: ship, scenario, wave, harbour and launch files, the DDS configurations,
# the dashboard's page and the report script, in one layout (docs/deploy.md, "Layout"):
#
#   <prefix>/bin/harbour…                  the programs
#   <prefix>/share/harbour/<entry>/        the files below
#
# Every program finds them relative to its own executable, <bin>/../share/harbour
# ($HARBOUR_SHARE_DIR overrides), so an install can move. The build tree mirrors the layout with
# symbolic links into the source tree (<build>/share/harbour/<entry> → <source>/<dir>): a program
# run from <build>/bin finds the same files the same way, and edits to them need no rebuild.
include(GNUInstallDirs)
set(HARBOUR_SHARE_ENTRIES
  "ships=deploy/ships" "scenarios=deploy/scenarios" "waves=deploy/waves"
  "harbours=deploy/harbours" "dds=deploy/dds" "launch=deploy/launch"
  "www=services/dashboard/www" "report=scripts/report")
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/share/harbour)
foreach(entry IN LISTS HARBOUR_SHARE_ENTRIES)
  string(REPLACE "=" ";" pair "${entry}")
  list(GET pair 0 name)
  list(GET pair 1 dir)
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${dir} ${CMAKE_BINARY_DIR}/share/harbour/${name} SYMBOLIC)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${dir}/ DESTINATION ${CMAKE_INSTALL_DATADIR}/harbour/${name}
          PATTERN "__pycache__" EXCLUDE)
endforeach()
