# Six tiers: unit (no DDS), dds (in-process, private domain), integration (real
# processes on loopback), browser (the dashboard page in chromium), fuzz (libFuzzer targets for a
# bounded time, built with clang), container (images under podman). Each tier folder holds one subfolder per suite with its own
# CMakeLists.
# harbour_add_test labels every case with its tier and its suite folder's name (ctest -L unit,
# ctest -L waves); a suite's LABELS add topics.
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
