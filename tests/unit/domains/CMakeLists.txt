# No two test files share a DDS domain id: ctest runs them side by side, and two on one domain
# read each other's samples (a verdict that never comes, a run that is not one's own).
add_test(NAME domains_unique
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/domains_unique.py ${PROJECT_SOURCE_DIR})
set_tests_properties(domains_unique PROPERTIES LABELS "unit;domains" TIMEOUT 30)
