harbour_add_test(test_dataset
  SOURCES test_dataset.cpp
  DEPS harbour::dataset harbour::logstore)
