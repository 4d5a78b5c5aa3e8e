harbour_add_test(logstore_test SOURCES logstore_test.cpp DEPS harbour::logstore)
harbour_add_test(shadow_labels_test SOURCES shadow_labels_test.cpp DEPS harbour::logstore)
