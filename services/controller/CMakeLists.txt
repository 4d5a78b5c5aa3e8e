# harbour-controller: the trained network as a commander (services/commander_common). The node
# and its policy are a library (tests can use them in-process); main only wires flags to it.
harbour_add_library(controller
  SOURCES src/controller_model.cpp src/ann_policy.cpp src/model_updates.cpp src/controller_node.cpp
  DEPS harbour::commander harbour::ann harbour::dds harbour::dynamics harbour::guidance
       harbour::common spdlog::spdlog fmt::fmt Threads::Threads)
harbour_add_executable(harbour-controller SOURCES main.cpp DEPS harbour::controller harbour::node)
