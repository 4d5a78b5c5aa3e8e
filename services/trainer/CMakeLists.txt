# The ANN trainer: the training steps `harbour train` and `harbour improve` share (training,
# retrain: no DDS) and harbour-trainer's node, which retrains from the log as runs come in and
# publishes better models to running controllers. A library, so tests and the CLI use it
# in-process; main only wires flags to it.
harbour_add_library(trainer
  SOURCES src/training.cpp src/retrain.cpp src/trainer_node.cpp
  DEPS harbour::ann harbour::dataset harbour::logstore harbour::dds harbour::node
       harbour::protocol harbour::common nlohmann_json::nlohmann_json spdlog::spdlog fmt::fmt
       Threads::Threads)
harbour_add_executable(harbour-trainer SOURCES main.cpp DEPS harbour::trainer harbour::node)
