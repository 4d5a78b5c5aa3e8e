# The security directory made for real (the openssl tool), its documents and the per-role
# Cyclone fragment, without DDS.
harbour_add_test(security_test SOURCES security_test.cpp DEPS harbour::security)
