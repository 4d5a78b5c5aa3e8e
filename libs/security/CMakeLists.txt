# DDS-Security documents, the role table and the Cyclone configuration fragment per role
# (docs/security.md); certificates and signatures by the openssl tool. No DDS.
harbour_add_library(security SOURCES src/security.cpp DEPS harbour::common)
