harbour_add_test(scenario_unit_tests
  SOURCES test_scenario.cpp
  DEPS harbour::scenario harbour::waves
  LABELS waves)
target_compile_definitions(scenario_unit_tests PRIVATE
  HARBOUR_DEPLOY_DIR="${PROJECT_SOURCE_DIR}/deploy")
