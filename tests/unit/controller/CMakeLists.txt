# The ANN controller's logic without DDS: model validation, unit conversion, clamping, stale
# states, non-finite outputs, the hot swap and the parse worker.
harbour_add_test(test_controller SOURCES test_controller.cpp DEPS harbour::controller)
