# The one version of harbour: the project version, refined by `git describe` when the source is a
# git checkout (CI and developers build from clones; a source tarball has no .git). The result,
# HARBOUR_VERSION, is what every program prints for --version, what model files and logs record,
# and the Debian package's version:
#   a tag vX.Y.Z on HEAD           → X.Y.Z
#   N commits after that tag       → X.Y.Z+N.gHASH
#   no tag                         → <project version>+gHASH
#   uncommitted changes            → … .dirty appended
# Only characters Debian allows in an upstream version are used (no '-').
# -DHARBOUR_VERSION_OVERRIDE=…: a build without .git (an image's build stage) is told its version.
set(HARBOUR_VERSION ${PROJECT_VERSION})
find_package(Git QUIET)
if(HARBOUR_VERSION_OVERRIDE)
  set(HARBOUR_VERSION ${HARBOUR_VERSION_OVERRIDE})
elseif(GIT_FOUND AND EXISTS ${PROJECT_SOURCE_DIR}/.git)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --tags --match "v[0-9]*" --long --dirty=.dirty
                  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE described
                  ERROR_QUIET OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE tagged)
  if(tagged EQUAL 0 AND described MATCHES "^v([0-9][0-9.]*)-([0-9]+)-g([0-9a-f]+)(\\.dirty)?$")
    if(CMAKE_MATCH_2 EQUAL 0)
      set(HARBOUR_VERSION "${CMAKE_MATCH_1}${CMAKE_MATCH_4}")
    else()
      set(HARBOUR_VERSION "${CMAKE_MATCH_1}+${CMAKE_MATCH_2}.g${CMAKE_MATCH_3}${CMAKE_MATCH_4}")
    endif()
  else()
    execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty=.dirty
                    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE hash
                    ERROR_QUIET OUTPUT_STRIP_TRAILING_WHITESPACE)
    if(hash)
      set(HARBOUR_VERSION "${PROJECT_VERSION}+g${hash}")
    endif()
  endif()
  # A new commit changes the version: configure again when HEAD moves.
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --absolute-git-dir
                  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE git_dir
                  ERROR_QUIET OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(git_dir AND EXISTS ${git_dir}/HEAD)
    set_property(DIRECTORY ${PROJECT_SOURCE_DIR} APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${git_dir}/HEAD)
    file(READ ${git_dir}/HEAD head_ref)
    if(head_ref MATCHES "^ref: ([^\n]+)" AND EXISTS ${git_dir}/${CMAKE_MATCH_1})
      set_property(DIRECTORY ${PROJECT_SOURCE_DIR} APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${git_dir}/${CMAKE_MATCH_1})
    endif()
  endif()
endif()
message(STATUS "harbour version ${HARBOUR_VERSION}")
