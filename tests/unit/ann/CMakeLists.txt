harbour_add_test(test_ann
  SOURCES test_gradient.cpp test_training.cpp test_model.cpp test_features.cpp
  DEPS harbour::ann)
