# The one thin RAII layer over the Cyclone DDS C API (namespace harbour::dds). Everything that
# talks DDS goes through it; the generated C types of idl/ are named here once (messages.hpp).
harbour_add_library(dds
  SOURCES src/error.cpp src/entity.cpp src/qos.cpp src/waitset.cpp src/signals.cpp src/messages.cpp src/node.cpp
  DEPS harbour::idl harbour::common CycloneDDS::ddsc Threads::Threads)
