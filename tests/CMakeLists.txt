# Six tiers: unit (no DDS), dds (in-process, private domain), integration (real
# processes on loopback), browser (the dashboard page in chromium), fuzz (libFuzzer targets for a
# bounded time, built with clang), container (images under podman). Each tier folder holds one subfolder per suite with its own
# CMakeLists.
# harbour_add_test labels every case with its tier and its suite folder's name (ctest -L unit,
# ctest -L waves); a suite's LABELS add topics.
# One precompiled header for every test executable (harbour_add_test reuses it): GoogleTest and
# gMock take 2–3 s to parse in each of the ~120 test files, nlohmann/json another 2.5 s in many.
# It is compiled with the tests' own flags, as GCC needs for a .gch to be taken.
add_library(harbour_test_pch STATIC ${CMAKE_CURRENT_SOURCE_DIR}/pch.cpp)
target_link_libraries(harbour_test_pch PRIVATE GTest::gtest GTest::gmock nlohmann_json::nlohmann_json)
harbour_set_test_flags(harbour_test_pch)
target_precompile_headers(harbour_test_pch PRIVATE
  <gtest/gtest.h> <gmock/gmock.h> <nlohmann/json.hpp>
  <chrono> <filesystem> <map> <optional> <string> <thread> <vector>)

set(HARBOUR_TEST_DDS_CONFIG ${PROJECT_SOURCE_DIR}/deploy/dds/cyclonedds-loopback.xml)
harbour_add_subdirectories(unit)
harbour_add_subdirectories(dds)
harbour_add_subdirectories(integration)
# browser: the dashboard page in a real browser (node, playwright-core, Debian's chromium).
harbour_add_subdirectories(browser)
# container: the Debian package and the images, under podman.
harbour_add_subdirectories(container)
# Not inside a fuzz tree itself: tests/fuzz builds one.
if(NOT HARBOUR_BUILD_FUZZ)
  harbour_add_subdirectories(fuzz)
endif()
