harbour_add_test(waves_unit_tests
  SOURCES test_froude_krylov.cpp test_table.cpp test_irregular.cpp test_params.cpp
  DEPS harbour::waves
  LABELS waves)
