# One helper each for a library, a service and a test, so every target is declared the same way.

# Adds every immediate subdirectory of DIR (and DIR itself if it has a CMakeLists.txt) that holds
# a CMakeLists.txt. Lets each library, service or test folder be added without editing a shared file.
function(harbour_add_subdirectories dir)
  set(full ${CMAKE_CURRENT_SOURCE_DIR}/${dir})
  if(EXISTS ${full}/CMakeLists.txt)
    add_subdirectory(${dir})
    return()
  endif()
  file(GLOB children LIST_DIRECTORIES true RELATIVE ${full} ${full}/*)
  list(SORT children)
  foreach(child IN LISTS children)
    if(IS_DIRECTORY ${full}/${child} AND EXISTS ${full}/${child}/CMakeLists.txt)
      add_subdirectory(${dir}/${child})
    endif()
  endforeach()
endfunction()

function(harbour_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(HARBOUR_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# harbour_add_library(NAME SOURCES ... DEPS ...)
# Creates static library harbour_NAME with alias harbour::NAME; public headers in include/.
function(harbour_add_library name)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  set(target harbour_${name})
  if(A_SOURCES)
    add_library(${target} STATIC ${A_SOURCES})
    target_include_directories(${target} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_link_libraries(${target} PUBLIC ${A_DEPS} PRIVATE ${A_PRIVATE_DEPS})
    harbour_set_warnings(${target})
  else()
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_link_libraries(${target} INTERFACE ${A_DEPS})
  endif()
  target_compile_features(${target} INTERFACE cxx_std_20)
  add_library(harbour::${name} ALIAS ${target})
endfunction()

# harbour_add_executable(NAME SOURCES ... DEPS ... [NO_INSTALL]): an executable named NAME in
# build/bin, installed to bin/ unless NO_INSTALL (benchmark drivers).
function(harbour_add_executable name)
  cmake_parse_arguments(A "NO_INSTALL" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${A_SOURCES})
  target_link_libraries(${name} PRIVATE ${A_DEPS})
  harbour_set_warnings(${name})
  if(NOT A_NO_INSTALL)
    install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endfunction()

# The flags of a test's own code (and of the precompiled header they share): warnings, and -O1
# in a Release tree. A test is assertions and set-up, never what is measured: -O1 compiles it in
# about 60 % of -O3's time. The libraries and services it tests keep the build type's flags.
function(harbour_set_test_flags target)
  harbour_set_warnings(${target})
  if(CMAKE_BUILD_TYPE STREQUAL "Release")
    target_compile_options(${target} PRIVATE -O1)
  endif()
endfunction()

# The test tiers, one per folder under tests/ (tests/CMakeLists.txt).
set(HARBOUR_TEST_TIERS unit dds integration fuzz browser container)

# harbour_add_test(NAME SOURCES ... DEPS ... [LABELS ...] [ENVIRONMENT ...] [TIMEOUT s]
#                  [COSTS case seconds ...])
# A GoogleTest executable whose cases are discovered into CTest. DDS tests pass their own
# CYCLONEDDS_URI through ENVIRONMENT so that each suite is pinned to loopback.
# Every case is labelled with its tier and its topic, from the folder it is declared in
# (tests/unit/waves → unit, waves), plus LABELS (more topics, e.g. waves), so `ctest -L unit` runs
# one tier and `ctest -L waves` one topic. A case has exactly one tier label.
# COSTS names long cases (as CTest lists them, suite.case) with their wall time: a fresh tree has
# no timings yet, so CTest would start them in declaration order, and one that starts last keeps
# a core idle at the end. With a COST they start first.
function(harbour_add_test name)
  cmake_parse_arguments(A "" "TIMEOUT" "SOURCES;DEPS;LABELS;ENVIRONMENT;COSTS" ${ARGN})
  add_executable(${name} ${A_SOURCES})
  target_link_libraries(${name} PRIVATE ${A_DEPS} GTest::gtest GTest::gtest_main GTest::gmock)
  harbour_set_test_flags(${name})
  if(TARGET harbour_test_pch)
    target_precompile_headers(${name} REUSE_FROM harbour_test_pch)
  endif()
  if(NOT A_TIMEOUT)
    set(A_TIMEOUT 120)
  endif()

  # tests/<tier>/<suite>/...: the tier, then the suite folder's name as the first topic.
  set(labels)
  file(RELATIVE_PATH where ${PROJECT_SOURCE_DIR}/tests ${CMAKE_CURRENT_SOURCE_DIR})
  if(where AND NOT where MATCHES "^\\.\\.")
    string(REPLACE "/" ";" parts "${where}")
    list(LENGTH parts depth)
    list(GET parts 0 tier)
    if(tier IN_LIST HARBOUR_TEST_TIERS)
      list(APPEND labels ${tier})
      if(depth GREATER 1)
        list(GET parts 1 topic)
        list(APPEND labels ${topic})
      endif()
    endif()
  endif()
  list(APPEND labels ${A_LABELS})
  list(REMOVE_DUPLICATES labels)
  set(tiers)
  foreach(label IN LISTS labels)
    if(label IN_LIST HARBOUR_TEST_TIERS)
      list(APPEND tiers ${label})
    endif()
  endforeach()
  list(LENGTH tiers tier_count)
  if(NOT tier_count EQUAL 1)
    list(JOIN HARBOUR_TEST_TIERS ", " known)
    list(JOIN tiers ", " got)
    message(FATAL_ERROR "${CMAKE_CURRENT_LIST_FILE}: harbour_add_test(${name}): needs exactly "
      "one tier label (${known}: its folder tests/<tier>/ or LABELS), got ${tier_count}: '${got}'")
  endif()

  # The properties are set after discovery, on the TEST_LIST the discovery script defines,
  # because gtest_discover_tests(PROPERTIES) splits a list value ("unit;waves") into separate
  # arguments. Bracket arguments keep each list whole. Before the executable is built, CTest
  # sees only the placeholder ${name}_NOT_BUILT, which gets the same labels.
  set(script ${CMAKE_CURRENT_BINARY_DIR}/${name}_properties.cmake)
  file(WRITE ${script}
    "# Written by harbour_add_test (cmake/HarbourHelpers.cmake); included after discovery.\n"
    "if(DEFINED ${name}_TESTS)\n"
    "  set(harbour_tests \${${name}_TESTS})\n"
    "else()\n"
    "  set(harbour_tests ${name}_NOT_BUILT)\n"
    "endif()\n"
    "if(harbour_tests)\n"
    "  set_tests_properties(\${harbour_tests} PROPERTIES\n"
    "    TIMEOUT ${A_TIMEOUT}\n"
    "    LABELS [==[${labels}]==]\n")
  if(A_ENVIRONMENT)
    file(APPEND ${script} "    ENVIRONMENT [==[${A_ENVIRONMENT}]==]\n")
  endif()
  file(APPEND ${script} "  )\nendif()\n")
  while(A_COSTS)
    list(POP_FRONT A_COSTS case seconds)
    file(APPEND ${script}
      "list(FIND harbour_tests [==[${case}]==] harbour_at)\n"
      "if(NOT harbour_at EQUAL -1)\n"
      "  set_tests_properties([==[${case}]==] PROPERTIES COST ${seconds})\n"
      "endif()\n")
  endwhile()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30 TEST_LIST ${name}_TESTS)
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${script})
endfunction()
